#pragma once
// Imported real characters (`skelmo import`: index.json and one GLB per character) as a dataset
// source beside the zoo: windows of their clips, split by species and by held-out characters
// (data.real_*). Reserved species (zeroad::reserved_species) are never read, even if imported.
// torch-free.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "skelmo/asset/asset.h"
#include "skelmo/core/config.h"
#include "skelmo/data/sample.h"

namespace skelmo::data {

// Whether `name` is in one of the split lists of data.* (families, motions, species).
inline bool listed(const Names& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// One sample to build: a zoo draw (asset -1), or the window of an asset's clip info.clip from
// info.start_frame.
struct PlanItem {
  SampleInfo info;
  int asset = -1;  // into the plan's assets
};

struct RealSource {
  std::vector<Asset> assets;
  std::vector<PlanItem> windows;
  int64_t skipped = 0;  // characters not used (each logged with the reason)
};

// The windows of the characters imported into `root` ({} when it is empty; data.real_root for a
// dataset, eval.real_root for the benchmark): every window of every clip, or data.real_count
// species-balanced draws. InputError when index.json cannot be read.
RealSource plan_real(const Config& config, const std::string& root);

}  // namespace skelmo::data
