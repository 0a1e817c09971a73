#pragma once
// Synthetic batches in the loader's layout (random trees, videos, views, skin), for the tests,
// the benchmark and quick checks before a dataset exists.
#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "skelmo/model/denoiser.h"

namespace skelmo::model {

struct SyntheticSizes {
  int64_t batch = 2, frames = 4, joints = 5, image = 16, views = 2, view_size = 16, vertices = 32;
};

struct SyntheticBatch {
  data::ModelInputs inputs;
  torch::Tensor motion;  // [B, L, J, 3] global positions near the rest pose
};

// Hop distances and relation types of one tree: parents [J] (-1 = root) -> ([J, J], [J, J]) int64.
std::pair<torch::Tensor, torch::Tensor> tree_topology(const std::vector<int64_t>& parents);

// Every joint and frame real; uses (and advances) torch's global generator.
SyntheticBatch synthetic_batch(const SyntheticSizes& sizes);

}  // namespace skelmo::model
