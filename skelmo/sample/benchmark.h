#pragma once
// The sampler's wall time by stage (load, views + features, sampling, IK, export) for one asset
// and one driving video at several step counts (torch-free header; `skelmo bench sample`).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelmo/core/config.h"
#include "skelmo/sample/request.h"

namespace skelmo::sample {

struct SamplerBenchmarkOptions {
  int joints = 24;    // the zoo humanoid closest to this many joints (exactly, with triangles)
  int triangles = 0;  // > 0: the procedural worm of `joints` joints and about this many triangles
  bool optimize = false;                  // also time the optimization baseline on the same case
  int frames = 40;                        // driving-video frames
  int video_size = 256;                   // driving-video side before the sampler's normalization
  std::vector<int64_t> steps = {10, 50};  // DDIM steps per run
};

struct SamplerBenchmarkRow {
  int64_t steps = 0;
  StageSeconds seconds;
};

struct SamplerBenchmark {
  int joints = 0, vertices = 0, frames = 0, windows = 0, threads = 0;
  double optimize_seconds = 0;      // the per-case optimization baseline (optimize = true), whole
  double ik_plausible_seconds = 0;  // IK on the video's true joints + 1 cm noise
  int ik_plausible_iterations = 0;
  std::string asset, video, checkpoint;
  std::vector<SamplerBenchmarkRow> rows;
  nlohmann::json to_json() const;
  std::string table() const;  // Markdown: one row per stage, one column per step count
};

// In `dir`: model.pt (a model of `config`, randomly initialized from run.seed: timing only),
// asset.glb (a zoo humanoid), video.mp4 (it walking, rendered at video_size), and out-<steps>/
// (the sampler's outputs). One untimed warm-up run with 1 step comes first. IK is also timed on
// the video's true joints with noise, since a random model's joints stop IK early.
SamplerBenchmark benchmark_sampler(const Config& config, const SamplerBenchmarkOptions& options,
                                   const std::string& dir);

}  // namespace skelmo::sample
