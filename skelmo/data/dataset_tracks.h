#pragma once
// `skelmo dataset tracks`: a dataset whose samples carry the clip tracks the sampler reads with
// sample.searched_tracks (root_search.h: the rest mesh turned and moved per frame to match the
// video's silhouette, its joints projected), so that a model trains on the tracks it is given
// when sampling rather than on the spots collate follows (fit::point_tracks), which a body
// seen end-on turns away from; and the searched root itself (searched_roots), the origin of
// model.representation = search_offset.
#include <cstdint>
#include <string>

#include "skelmo/core/config.h"
#include "skelmo/data/dataset.h"

namespace skelmo::data {

struct TrackedDatasetOptions {
  std::string out;             // the new dataset's folder
  int64_t train = 0, val = 0;  // samples of each split, the first in manifest order; -1: all
  int shard_index = 0, shard_count = 1;  // this process writes shards s with s % count == index
};

struct TrackedDatasetReport {
  int64_t samples = 0;    // in the new dataset
  int64_t searched = 0;   // of those this process wrote, with searched tracks
  int64_t untracked = 0;  // of those, left to collate's spots: not a zoo sample, or no plain
                          // backdrop (the sampler tracks those videos the same way)
  int64_t shards_built = 0, shards_skipped = 0;
  bool complete = false;  // every shard exists and manifest.json was written
  double seconds = 0;
};

// Copies the chosen samples of `source` to options.out (same format and parameters, dataset.json
// gains "tracks"), each with its searched clip tracks (data::Sample::tracks). The zoo character
// is drawn again from the sample's record (data::draw_zoo), the search runs on the stored frames
// with `config`'s sample.* settings. Resumable by shard like `skelmo dataset build`. Throws
// InputError when a split has fewer samples than asked or options.out holds another dataset.
TrackedDatasetReport write_tracked_dataset(const data::Dataset& source, const Config& config,
                                           const TrackedDatasetOptions& options);

}  // namespace skelmo::data
