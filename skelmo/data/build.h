#pragma once
// The dataset builder: zoo samples and windows of real assets' clips -> a dataset on disk
// (datasets/README.md), shard by shard, resumable. torch-free.
#include <cstdint>
#include <string>

#include "skelmo/core/config.h"
#include "skelmo/data/sample.h"
#include "skelmo/zoo/character.h"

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

// The zoo part of a dataset: the records of samples 0..count-1 (sample i: family i mod 10, the
// motion and every seed from mix(run.seed, i), the split by the data.* rules). The evaluator
// draws its test cases from the same list, so they are the dataset's test samples.
std::vector<SampleInfo> zoo_plan(const Config& config, int64_t count);

// Zoo sample `info`'s character and its motion of `frames` frames at `fps`.
struct ZooDraw {
  zoo::Character character;
  Motion motion;
};
ZooDraw draw_zoo(const SampleInfo& info, int frames, float fps);

// Frames [start, start + count) of a motion (an asset clip's window).
Motion window(const Motion& motion, int start, int count);

// Throws InputError when `out` holds a dataset built with other parameters (naming the key), or
// the assets folder cannot be read.
BuildReport build_dataset(const Config& config, const BuildOptions& options);

}  // namespace skelmo::data
