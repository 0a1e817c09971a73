#pragma once
// Batches of one split in a deterministic order: each epoch's order is a function of (seed,
// epoch); samples are bucketed by joint count (less padding); background workers read and
// collate ahead. The position (epoch, batch) is the whole state, so a run resumes mid-epoch.
// With world_size > 1 every rank walks the same global batches and takes its slice of each.
#include <cstdint>
#include <memory>

#include "skelmo/data/batch.h"
#include "skelmo/data/dataset.h"

namespace skelmo::data {

struct LoaderOptions {
  Split split = Split::train;
  int64_t batch_size = 16;  // global, over all ranks
  BatchOptions batch;
  bool shuffle = true;
  int workers = 1;   // background threads; 0 = collate in next()
  int prefetch = 4;  // batches read ahead
  uint64_t seed = 0;
  int rank = 0, world_size = 1;
};

struct LoaderState {
  int64_t epoch = 0, batch = 0;  // the next batch to deliver
};

class Loader {
 public:
  // Throws InputError when the split is empty or smaller than one batch.
  Loader(std::shared_ptr<const Dataset> dataset, LoaderOptions options);
  ~Loader();
  Loader(const Loader&) = delete;
  Loader& operator=(const Loader&) = delete;

  Batch next();  // this rank's part of the next global batch; epochs roll over
  LoaderState state() const;
  void restore(const LoaderState& state);  // the next call to next() delivers batch `state`
  int64_t batches_per_epoch() const;
  const Dataset& dataset() const { return *dataset_; }

 private:
  struct Impl;
  std::shared_ptr<const Dataset> dataset_;
  std::unique_ptr<Impl> impl_;
};

// A fixed batch of samples `indices` (validation), collated with `options`; sample i's random
// choices (its window start, with options.random_crop) come from seeds[i], all 0 when empty.
Batch load_batch(const Dataset& dataset, const std::vector<int64_t>& indices,
                 const BatchOptions& options, std::vector<uint64_t> seeds = {});

}  // namespace skelmo::data
