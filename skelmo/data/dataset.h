#pragma once
// A dataset on disk (format: datasets/README.md): dataset.json (version and build parameters),
// shards/shard-NNNNN.safetensors (samples, each field a tensor named "<slot>/<field>", the
// sample records in the metadata) and manifest.json (every sample's SampleInfo), written
// last. torch-free; reads are thread-safe.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelmo/core/tensor_file.h"
#include "skelmo/data/sample.h"

namespace skelmo::data {

// 4: shards carry each tensor's CRC-32 (core/tensor_file.h), checked as samples are read.
// 3: front videos framed on the rest joints' distance from the vertical axis (render/framing.h),
// so that a long body stays in frame when it turns; 2 framed their |x| and |y| only (a fish's or
// a snake's turn left the frame); 1 had a fixed 50 degree view.
inline constexpr int kFormatVersion = 4;

// Writes a shard atomically; each sample's info.shard/slot must already say where it goes.
void write_shard(const std::string& path, const std::vector<Sample>& samples);
// Reads slot `slot` of a shard whose header was read already.
Sample read_sample(const TensorFileHeader& shard, int slot);
// Writes manifest.json (every sample's record, the split counts) atomically, the last step of a
// build; returns the split counts.
nlohmann::json write_manifest(const std::string& dir, const std::vector<SampleInfo>& infos);
// True when the shard at `path` exists, its header reads and it lists exactly `ids` in order:
// a finished shard of a build that planned them (an interrupted write leaves no file).
bool shard_lists(const std::string& path, const std::vector<std::string>& ids);
// Every sample record in a shard's metadata (no tensor data is read).
std::vector<SampleInfo> read_shard_infos(const TensorFileHeader& shard);

class Dataset {
 public:
  // Reads dataset.json and manifest.json; throws InputError naming the file and the problem
  // (missing, another format version, an unfinished build).
  static std::shared_ptr<const Dataset> open(const std::string& dir);

  const std::string& dir() const { return dir_; }
  // dataset.json: {"format": "skelmo-dataset", "version", "fps", "frames", "image_size", "views",
  // "view_size", "vertex_samples", "count", "shard_size", "splits", "config"}.
  const nlohmann::json& info() const { return info_; }
  const std::vector<SampleInfo>& samples() const { return samples_; }
  // Indices into samples() of one split, in manifest order.
  std::vector<int64_t> indices(Split split) const;
  // The full sample `index` (reads its shard's tensors).
  Sample read(int64_t index) const;

 private:
  std::string dir_;
  nlohmann::json info_;
  std::vector<SampleInfo> samples_;
  mutable std::mutex mutex_;
  mutable std::map<int, TensorFileHeader> headers_;  // shard -> header, read on first use
};

std::string shard_path(const std::string& dir, int shard);
// A JSON file (dataset.json, manifest.json); InputError naming it when unreadable or not JSON.
nlohmann::json read_json_file(const std::string& path);

}  // namespace skelmo::data
