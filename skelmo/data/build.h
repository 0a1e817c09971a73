#pragma once
// The dataset builder: zoo samples and windows of real assets' clips -> a dataset on disk
// (datasets/README.md), shard by shard, resumable. torch-free.
#include <cstdint>
#include <string>

#include "skelmo/core/config.h"

namespace skelmo::data {

struct BuildOptions {
  std::string out;     // dataset folder
  int64_t count = 0;   // zoo samples; 0 = data.zoo_count
  std::string assets;  // folder of .glb/.gltf files to add (every skinned clip), or empty
  int shard_index = 0, shard_count = 1;  // this process builds shards s with s % count == index
};

struct BuildReport {
  int64_t samples = 0;                           // in the whole dataset
  int64_t shards_built = 0, shards_skipped = 0;  // skipped: finished by an earlier run
  int64_t assets_skipped = 0;  // files without a usable rig or clip (each logged with the reason)
  bool complete = false;       // every shard exists and manifest.json was written
  double seconds = 0;
};

// Throws InputError when `out` holds a dataset built with other parameters (naming the key), or
// the assets folder cannot be read.
BuildReport build_dataset(const Config& config, const BuildOptions& options);

}  // namespace skelmo::data
