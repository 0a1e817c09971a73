#pragma once
// Time of one training step (condition + forward + loss + backward + AdamW) on a synthetic batch,
// and of each part's forward + backward run alone, with the FLOPs of each (cost.h).
#include <cstdint>
#include <string>
#include <vector>

#include "skelmo/core/config.h"
#include "skelmo/model/cost.h"

namespace skelmo::model {

struct BenchmarkOptions {
  int64_t steps = 5, warmup = 2;
  CostDims dims;
};

struct PartTiming {
  std::string name;
  double seconds = 0;  // forward + backward, per training step (all blocks), fastest run
  double flops = 0;    // forward + backward (3 x forward)
};

struct ModelBenchmark {
  int64_t parameters = 0;
  double forward_seconds = 0, backward_seconds = 0, optimizer_seconds = 0;  // the fastest step
  double step_flops = 0;  // forward + backward of the whole step
  std::vector<PartTiming> parts;
  double step_seconds() const { return forward_seconds + backward_seconds + optimizer_seconds; }
};

// Runs config.model / config.diffusion at options.dims on the CPU threads already configured.
ModelBenchmark benchmark_model(const Config& config, const BenchmarkOptions& options);

}  // namespace skelmo::model
