#pragma once
// Periodic validation (DESIGN.md, "Training on 2 CPU cores"): on a fixed subset, the loss at
// fixed timesteps and noise, and the MPJPE of DDIM samples (train.val_steps steps) against two
// baselines: the rest pose held still, and the model's samples when each sample is driven by
// another sample's video. A model that does not beat the rest pose, or does not get worse with a
// swapped video, is not following its video, whatever its loss says. A model trained to read its
// point tracks alone (diffusion.patch_dropout) is also sampled with only its tracks of the video.
#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "skelmo/diffusion/gaussian.h"
#include "skelmo/model/denoiser.h"
#include "skelmo/train/distributed.h"
#include "skelmo/train/source.h"

namespace skelmo::train {

struct MpjpeGroup {
  double mpjpe = 0, rest = 0, swapped = 0;  // mean over samples, normalized units
  std::optional<double> tracks_alone;       // the video's patches dropped (patch_dropout > 0)
  std::optional<double> origin;  // the searched root's motion held (representation = search_offset)
  int64_t count = 0;
};

struct ValidationResult {
  double loss = 0;  // masked MSE over real entries, as in training
  MpjpeGroup all;
  std::map<std::string, MpjpeGroup> by_reason;  // by SampleInfo::split_reason
  double seconds = 0;
  // {"step", "val_loss", "mpjpe", "mpjpe_rest", "mpjpe_swapped", ["mpjpe_tracks_alone",]
  // ["mpjpe_origin",] "mpjpe_by", "seconds"}
  nlohmann::json to_json(int64_t step) const;
};

// Mean L2 distance over real joints and frames, per sample: prediction and truth [B, L, J, 3],
// mask [B, L, J] bool -> [B].
torch::Tensor mpjpe_per_sample(const torch::Tensor& prediction, const torch::Tensor& truth,
                               const torch::Tensor& mask);

// Runs `model` (eval mode, no autograd) on this rank's part of `set` and sums the figures over
// ranks (every rank gets the result). The model's train/eval mode is restored afterwards.
ValidationResult validate(model::SkelMoModelImpl& model,
                          const diffusion::GaussianDiffusion& diffusion, const ValidationSet& set,
                          const Config& config, Distributed& dist, c10::Device device);

}  // namespace skelmo::train
