#pragma once
// What a model costs: parameters (counted from the module) and FLOPs per forward (counted
// analytically here, the one place that mirrors the implementation's matmuls and convolutions).
// A backward pass costs about twice its forward.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelmo/core/config.h"

namespace skelmo::model {

class SkelMoModelImpl;

// The sizes one forward runs at.
struct CostDims {
  int64_t batch = 16, frames = 24, joints = 24, image = 64, views = 4, view_size = 64,
          vertices = 512;
};
// data.* and train.batch_size of a config; joints = min(data.max_joints, 24).
CostDims cost_dims(const Config& config);
// {"batch", "frames", "joints", "image", "views", "view_size", "vertices"} (results files).
nlohmann::json to_json(const CostDims& dims);

struct PartCost {
  std::string
      name;  // embed_out, video_backbone, video_encoder, injection_features, skeletal_attention,
             // temporal_attention, s_from_x, x_from_s, injection_attention, mlp
  double flops = 0;  // multiply-adds count 2
};

struct ModelCost {
  std::vector<PartCost> parts;
  double total() const;
  double part(const std::string& name) const;  // 0 when absent
};

ModelCost forward_flops(const SkelMoModelImpl& model, const CostDims& dims);

struct ModelSummary {
  int64_t parameters = 0, trainable = 0;
  CostDims dims;
  ModelCost cost;
};
// Builds config.model and counts it (for `skelmo info --model`).
ModelSummary describe_model(const Config& config);

}  // namespace skelmo::model
