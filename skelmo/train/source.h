#pragma once
// Where training and validation batches come from: the dataset (data::Loader, data::load_batch),
// or synthetic batches (the tests, and quick checks before a dataset exists). A source is a
// deterministic function of its state, and the state goes into the checkpoint.
#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelmo/core/config.h"
#include "skelmo/data/loader.h"
#include "skelmo/model/synthetic.h"

namespace skelmo::train {

// Every defined tensor of `in` passed through `f` (slicing, moving to a device).
data::ModelInputs map_inputs(const data::ModelInputs& in,
                             const std::function<torch::Tensor(const torch::Tensor&)>& f);

// Samples [begin, end) of a batch.
data::Batch slice_batch(const data::Batch& batch, int64_t begin, int64_t end);

class BatchSource {
 public:
  virtual ~BatchSource() = default;
  // This rank's part of the next global batch.
  virtual data::Batch next() = 0;
  virtual nlohmann::json state() const = 0;
  // The next call to next() delivers what it would have after state() was taken.
  // Throws InputError for a state of another kind of source.
  virtual void restore(const nlohmann::json& state) = 0;
  virtual int64_t batches_per_epoch() const = 0;
};

// The training loader of a dataset: random windows, topology and image augmentation.
std::unique_ptr<BatchSource> loader_source(std::shared_ptr<const data::Dataset> dataset,
                                           const data::LoaderOptions& options);
// LoaderOptions of the training split from the config (batch_size is the global one).
data::LoaderOptions train_loader_options(const Config& config, int rank, int world_size);

struct SyntheticOptions {
  model::SyntheticSizes sizes;  // sizes.batch: the global batch
  uint64_t seed = 0;
  int rank = 0, world_size = 1;
  // Ragged batches, as the loader makes: sample g keeps L - g % 3 real frames, and every odd
  // sample's last joint (a leaf) is padding.
  bool ragged = true;
};
// Global batch `index` of a synthetic stream, this rank's slice; samples are named
// "synthetic-<index>-<position>". torch's global generator is left as it was.
data::Batch synthetic_batch(const SyntheticOptions& options, int64_t index);
std::unique_ptr<BatchSource> synthetic_source(const SyntheticOptions& options);

// The fixed validation subset, this rank's part of it.
struct ValidationSet {
  data::Batch batch;
  // Each sample's partner's video (the next sample of the whole subset, cyclically), for the
  // swapped-video MPJPE: [B, L, 3, H, W], and the partner's video_features when defined.
  torch::Tensor swapped_video, swapped_video_features;
  // The partner's searched roots [B, L, 3, 4] (undefined when it has none): its video's root
  // motion, moving this sample's rest pose (model.representation = search_offset).
  torch::Tensor swapped_roots;
  torch::Tensor swapped_start_heading;  // [B] the partner's (data::ModelInputs::start_heading)
  std::vector<std::string> reasons;     // split_reason of the whole subset, sorted, unique
  int64_t total = 0;                    // samples in the whole subset
};

// `train.val_samples` samples of the val split drawn once from run.seed, each a data.frames
// window whose start is drawn once from its index; InputError when the dataset has no val split.
ValidationSet validation_set(const data::Dataset& dataset, const Config& config, int rank,
                             int world_size);
// A synthetic subset of options.sizes.batch samples (never the training stream's samples).
ValidationSet synthetic_validation_set(const SyntheticOptions& options);

}  // namespace skelmo::train
