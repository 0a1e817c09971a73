#pragma once
// The random numbers of the diffusion loss and of validation, drawn per sample from a seed made
// of (run seed, step, sample id): a sample gets the same timestep, noise and video dropout
// whatever batch it sits in, whatever its padding and whichever rank holds it. This is what makes
// N processes train exactly like one process with the whole batch, and a resumed run exactly
// like an uninterrupted one, without any generator state to carry.
#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "skelmo/core/config.h"
#include "skelmo/data/sample.h"

namespace skelmo::train {

// splitmix64 of a combined with b: well-spread seeds from small integers.
uint64_t mix_seed(uint64_t a, uint64_t b);
// FNV-1a of a text (sample ids).
uint64_t hash_text(const std::string& text);

struct SampleDraws {
  torch::Tensor t;      // [B] int64 in [0, T); T - 1 for the regression objective
  torch::Tensor noise;  // [B, L, J, 3] float
  // [B] int64 what each video loses (model::kKeepVideo, kDropVideo by diffusion.cond_dropout,
  // kDropPatches by diffusion.patch_dropout); undefined when both are 0
  torch::Tensor drop;
};

// Draws for `infos` (the batch's samples) at `step` of stream `seed`. Each sample's noise is drawn
// as [J_real, L, 3] for its real joints alone (joint_mask [B, J] bool, real joints first) and
// zero on padding, so it does not depend on how far its batch is padded. `dropout`: draw video
// and patch dropout.
SampleDraws draw_per_sample(const std::vector<data::SampleInfo>& infos, uint64_t seed, int64_t step,
                            int64_t frames, const torch::Tensor& joint_mask,
                            const DiffusionConfig& diffusion, bool dropout);

}  // namespace skelmo::train
