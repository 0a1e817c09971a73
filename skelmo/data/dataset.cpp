#include "skelmo/data/dataset.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <type_traits>

#include "skelmo/core/error.h"
#include "skelmo/core/files.h"

namespace skelmo::data {
namespace {

namespace fs = std::filesystem;

std::string slot_name(int slot, const char* field) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d/%s", slot, field);
  return buf;
}

// Images as one byte tensor and their offsets [n + 1].
void put_images(std::map<std::string, RawTensor>& out, int slot, const char* field,
                const char* offsets_field, const std::vector<std::vector<uint8_t>>& images) {
  std::vector<uint8_t> bytes;
  std::vector<int64_t> offsets{0};
  for (const auto& image : images) {
    bytes.insert(bytes.end(), image.begin(), image.end());
    offsets.push_back(int64_t(bytes.size()));
  }
  out[slot_name(slot, field)] = RawTensor::of(DType::U8, {int64_t(bytes.size())}, bytes);
  out[slot_name(slot, offsets_field)] =
      RawTensor::of(DType::I64, {int64_t(offsets.size())}, offsets);
}

// Reads the sample's tensors, checking each shape against the sample's sizes.
class SlotReader {
 public:
  SlotReader(const TensorFileHeader& shard, int slot) : shard_(shard), slot_(slot) {}

  template <class T>
  std::vector<T> get(const char* field, DType dtype, const std::vector<int64_t>& shape) const {
    const std::string name = slot_name(slot_, field);
    const RawTensor t = read_tensor(shard_, name);
    if (t.dtype != dtype || t.shape != shape)
      throw InputError(shard_.path + ": tensor '" + name + "': expected " + to_string(dtype) +
                       " of shape " + nlohmann::json(shape).dump() + ", found " +
                       to_string(t.dtype) + " " + nlohmann::json(t.shape).dump());
    std::vector<T> values = t.values<T>();
    if constexpr (std::is_floating_point_v<T>)  // a NaN would train on or be scored silently
      for (const T v : values)
        if (!std::isfinite(v))
          throw InputError(shard_.path + ": tensor '" + name +
                           "' holds values that are not finite");
    return values;
  }
  bool has(const char* field) const { return shard_.entries.count(slot_name(slot_, field)) > 0; }
  // Dimension `d` of a field's shape; InputError when the field is missing or has fewer.
  int64_t dimension(const char* field, size_t d) const {
    const auto found = shard_.entries.find(slot_name(slot_, field));
    if (found == shard_.entries.end() || found->second.shape.size() <= d)
      throw InputError(shard_.path + ": tensor '" + slot_name(slot_, field) +
                       "' is missing or has fewer than " + std::to_string(d + 1) + " dimensions");
    return found->second.shape[d];
  }
  int64_t length(const char* field) const {
    const auto found = shard_.entries.find(slot_name(slot_, field));
    if (found == shard_.entries.end() || found->second.shape.size() != 1)
      throw InputError(shard_.path + ": tensor '" + slot_name(slot_, field) +
                       "' is missing or not 1-D");
    return found->second.shape[0];
  }
  std::vector<std::vector<uint8_t>> images(const char* field, const char* offsets_field,
                                           int64_t count) const {
    const auto offsets = get<int64_t>(offsets_field, DType::I64, {count + 1});
    const auto bytes = get<uint8_t>(field, DType::U8, {length(field)});
    std::vector<std::vector<uint8_t>> out;
    for (int64_t i = 0; i < count; ++i) {
      if (offsets[i] < 0 || offsets[i] > offsets[i + 1] || offsets[i + 1] > int64_t(bytes.size()))
        throw InputError(shard_.path + ": tensor '" + slot_name(slot_, offsets_field) +
                         "': offsets outside the image bytes");
      out.emplace_back(bytes.begin() + offsets[i], bytes.begin() + offsets[i + 1]);
    }
    return out;
  }

 private:
  const TensorFileHeader& shard_;
  int slot_;
};

nlohmann::json shard_records(const TensorFileHeader& shard) {
  const auto found = shard.metadata.find("samples");
  if (found == shard.metadata.end() || shard.metadata.count("format") == 0 ||
      shard.metadata.at("format") != "skelmo-shard")
    throw InputError(shard.path + ": not a SkelMo dataset shard (no sample records)");
  const auto version = shard.metadata.find("version");
  if (version == shard.metadata.end() || version->second != std::to_string(kFormatVersion))
    throw InputError(shard.path + ": shard format version " +
                     (version == shard.metadata.end() ? "missing" : version->second) +
                     ", this build reads version " + std::to_string(kFormatVersion));
  if (!shard.checksummed)
    throw InputError(shard.path + ": the shard carries no CRC-32 of its tensors");
  try {
    return nlohmann::json::parse(found->second);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(shard.path + ": sample records are not JSON: " + e.what());
  }
}

}  // namespace

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not JSON: " + e.what());
  }
}

std::string shard_path(const std::string& dir, int shard) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "shards/shard-%05d.safetensors", shard);
  return (fs::path(dir) / buf).string();
}

void write_shard(const std::string& path, const std::vector<Sample>& samples) {
  std::map<std::string, RawTensor> tensors;
  nlohmann::json records = nlohmann::json::array();
  for (size_t slot_index = 0; slot_index < samples.size(); ++slot_index) {
    const Sample& s = samples[slot_index];
    const int slot = int(slot_index);
    const int64_t J = s.num_joints(), L = int64_t(s.positions.size()) / std::max<int64_t>(1, 3 * J),
                  N = s.num_views(), V = s.num_vertices(), K = s.influences;
    std::vector<int32_t> parents(s.parents.begin(), s.parents.end());
    tensors[slot_name(slot, "parents")] = RawTensor::of(DType::I32, {J}, parents);
    tensors[slot_name(slot, "rest")] = RawTensor::of(DType::F32, {J, 3}, s.rest);
    tensors[slot_name(slot, "hops")] = RawTensor::of(DType::U8, {J, J}, s.hops);
    tensors[slot_name(slot, "relations")] = RawTensor::of(DType::U8, {J, J}, s.relations);
    tensors[slot_name(slot, "positions")] = RawTensor::of(DType::F32, {L, J, 3}, s.positions);
    tensors[slot_name(slot, "rotations")] = RawTensor::of(DType::F32, {L, J, 4}, s.rotations);
    tensors[slot_name(slot, "root_translations")] =
        RawTensor::of(DType::F32, {L, 3}, s.root_translations);
    put_images(tensors, slot, "video", "video_offsets", s.video);
    put_images(tensors, slot, "views", "view_offsets", s.views);
    tensors[slot_name(slot, "projections")] = RawTensor::of(DType::F32, {N, V, 2}, s.projections);
    tensors[slot_name(slot, "visible")] = RawTensor::of(DType::U8, {N, V}, s.visible);
    tensors[slot_name(slot, "vertex_ids")] = RawTensor::of(DType::I32, {V}, s.vertex_ids);
    tensors[slot_name(slot, "skin_joints")] = RawTensor::of(DType::I32, {V, K}, s.skin_joints);
    tensors[slot_name(slot, "skin_weights")] = RawTensor::of(DType::F32, {V, K}, s.skin_weights);
    if (!s.tracks.empty())
      tensors[slot_name(slot, "tracks")] =
          RawTensor::of(DType::F32, {int64_t(s.video.size()), J, 3}, s.tracks);
    if (!s.roots.empty())
      tensors[slot_name(slot, "roots")] =
          RawTensor::of(DType::F32, {int64_t(s.video.size()), 3, 4}, s.roots);
    records.push_back({{"info", to_json(s.info)},
                       {"fps", s.fps},
                       {"names", s.names},
                       {"camera", s.camera},
                       {"render", s.render}});
  }
  write_tensor_file(path, tensors,
                    {{"format", "skelmo-shard"},
                     {"version", std::to_string(kFormatVersion)},
                     {"samples", records.dump()}});
}

nlohmann::json write_manifest(const std::string& dir, const std::vector<SampleInfo>& infos) {
  nlohmann::json manifest = {{"format", "skelmo-manifest"}, {"version", kFormatVersion}};
  nlohmann::json counts = nlohmann::json::object();
  for (const SampleInfo& info : infos) {
    manifest["samples"].push_back(to_json(info));
    counts[to_string(info.split)] = counts.value(to_string(info.split), 0) + 1;
  }
  manifest["splits"] = counts;
  write_file_atomic((fs::path(dir) / "manifest.json").string(), manifest.dump(1) + "\n");
  return counts;
}

bool shard_lists(const std::string& path, const std::vector<std::string>& ids) {
  if (!fs::exists(path)) return false;
  try {
    const auto infos = read_shard_infos(read_tensor_header(path));
    if (infos.size() != ids.size()) return false;
    for (size_t i = 0; i < ids.size(); ++i)
      if (infos[i].id != ids[i]) return false;
    return true;
  } catch (const InputError&) {
    return false;
  }
}

std::vector<SampleInfo> read_shard_infos(const TensorFileHeader& shard) {
  std::vector<SampleInfo> infos;
  for (const auto& record : shard_records(shard)) {
    if (!record.contains("info")) throw InputError(shard.path + ": a sample record has no info");
    infos.push_back(sample_info_from_json(record["info"]));
  }
  return infos;
}

Sample read_sample(const TensorFileHeader& shard, int slot) {
  const nlohmann::json records = shard_records(shard);
  if (slot < 0 || slot >= int(records.size()))
    throw InputError(shard.path + ": no sample in slot " + std::to_string(slot));
  const nlohmann::json& record = records[size_t(slot)];
  Sample s;
  try {
    s.info = sample_info_from_json(record.at("info"));
    s.fps = record.at("fps").get<float>();
    s.names = record.at("names").get<std::vector<std::string>>();
    s.camera = record.at("camera");
    s.render = record.at("render");
    s.start_heading = float(s.render.value("heading_degrees", 0.0) * M_PI / 180.0);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(shard.path + ": sample " + std::to_string(slot) + ": " + e.what());
  }
  const SlotReader r(shard, slot);
  const int64_t J = r.length("parents");
  const auto parents = r.get<int32_t>("parents", DType::I32, {J});
  s.parents.assign(parents.begin(), parents.end());
  if (int64_t(s.names.size()) != J)
    throw InputError(shard.path + ": sample " + std::to_string(slot) + ": " +
                     std::to_string(s.names.size()) + " names for " + std::to_string(J) +
                     " joints");
  const int64_t L = r.length("video_offsets") - 1, N = r.length("view_offsets") - 1,
                V = r.length("vertex_ids");
  const int64_t K = r.dimension("skin_joints", 1);
  s.rest = r.get<float>("rest", DType::F32, {J, 3});
  s.hops = r.get<uint8_t>("hops", DType::U8, {J, J});
  s.relations = r.get<uint8_t>("relations", DType::U8, {J, J});
  const int64_t motion_frames = r.dimension("positions", 0);
  s.positions = r.get<float>("positions", DType::F32, {motion_frames, J, 3});
  s.rotations = r.get<float>("rotations", DType::F32, {motion_frames, J, 4});
  s.root_translations = r.get<float>("root_translations", DType::F32, {motion_frames, 3});
  if (motion_frames != 0 && motion_frames != L)
    throw InputError(shard.path + ": sample " + std::to_string(slot) + ": " +
                     std::to_string(motion_frames) + " motion frames for " + std::to_string(L) +
                     " video frames");
  s.video = r.images("video", "video_offsets", L);
  s.views = r.images("views", "view_offsets", N);
  s.projections = r.get<float>("projections", DType::F32, {N, V, 2});
  s.visible = r.get<uint8_t>("visible", DType::U8, {N, V});
  s.vertex_ids = r.get<int32_t>("vertex_ids", DType::I32, {V});
  s.influences = int(K);
  s.skin_joints = r.get<int32_t>("skin_joints", DType::I32, {V, K});
  s.skin_weights = r.get<float>("skin_weights", DType::F32, {V, K});
  if (r.has("tracks")) s.tracks = r.get<float>("tracks", DType::F32, {L, J, 3});
  if (r.has("roots")) s.roots = r.get<float>("roots", DType::F32, {L, 3, 4});
  for (int32_t j : s.skin_joints)
    if (j < -1 || j >= J)
      throw InputError(shard.path + ": sample " + std::to_string(slot) +
                       ": skin_joints holds joint " + std::to_string(j) + " of " +
                       std::to_string(J));
  for (int64_t j = 0; j < J; ++j)
    if (s.parents[size_t(j)] < -1 || s.parents[size_t(j)] >= j)
      throw InputError(shard.path + ": sample " + std::to_string(slot) +
                       ": parents are not in topological order at joint " + std::to_string(j));
  return s;
}

std::shared_ptr<const Dataset> Dataset::open(const std::string& dir) {
  const std::string info_path = (fs::path(dir) / "dataset.json").string();
  const std::string manifest_path = (fs::path(dir) / "manifest.json").string();
  if (!fs::exists(info_path))
    throw InputError(dir +
                     ": not a dataset (no dataset.json; build one with `skelmo dataset "
                     "build`)");
  auto dataset = std::shared_ptr<Dataset>(new Dataset());
  dataset->dir_ = dir;
  dataset->info_ = read_json_file(info_path);
  if (dataset->info_.value("format", "") != "skelmo-dataset")
    throw InputError(info_path + ": format: not a SkelMo dataset");
  if (dataset->info_.value("version", 0) != kFormatVersion)
    throw InputError(info_path +
                     ": version: " + dataset->info_.value("version", nlohmann::json()).dump() +
                     ", this build reads version " + std::to_string(kFormatVersion) +
                     " (rebuild it with `skelmo dataset build`)");
  if (!fs::exists(manifest_path))
    throw InputError(dir +
                     ": the build is unfinished (no manifest.json); run `skelmo dataset "
                     "build` again to resume it");
  const nlohmann::json manifest = read_json_file(manifest_path);
  if (!manifest.contains("samples") || !manifest["samples"].is_array())
    throw InputError(manifest_path + ": samples: missing or not a list");
  for (const auto& item : manifest["samples"]) {
    try {
      dataset->samples_.push_back(sample_info_from_json(item));
    } catch (const InputError& e) {
      throw InputError(manifest_path + ": " + e.what());
    }
  }
  return dataset;
}

std::vector<int64_t> Dataset::indices(Split split) const {
  std::vector<int64_t> out;
  for (size_t i = 0; i < samples_.size(); ++i)
    if (samples_[i].split == split) out.push_back(int64_t(i));
  return out;
}

Sample Dataset::read(int64_t index) const {
  if (index < 0 || index >= int64_t(samples_.size()))
    throw Error(dir_ + ": no sample " + std::to_string(index));
  const SampleInfo& info = samples_[size_t(index)];
  const TensorFileHeader* header = nullptr;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto found = headers_.find(info.shard);
    if (found == headers_.end())
      found = headers_.emplace(info.shard, read_tensor_header(shard_path(dir_, info.shard))).first;
    header = &found->second;  // std::map nodes stay put
  }
  return read_sample(*header, info.slot);
}

}  // namespace skelmo::data
