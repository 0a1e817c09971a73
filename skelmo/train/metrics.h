#pragma once
// Training numbers for plots (STYLE.md: numbers go to metrics.jsonl, not into log text), one JSON
// object per line:
//   every train.log_every steps: {"step", "lr", "loss", "grad_norm", "steps_per_s",
//     "data_wait_s", "epoch", "train_seconds"}; loss, grad_norm (before clipping) and the rates
//     are means over the steps since the previous line; train_seconds counts the whole run
//   at each validation: {"step", "val_loss", "mpjpe", "mpjpe_rest", "mpjpe_swapped",
//     "mpjpe_by": {split_reason: {"mpjpe", "rest", "swapped", "count"}}, "val_count",
//     "seconds" (the validation's own time)}
// and curves.png drawn from them: the train loss (log scale) and the validation MPJPE against
// the rest-pose and swapped-video baselines. torch-free.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace skelmo::train {

class MetricsLog {
 public:
  // Appends to `path`; on resume the lines after `resume_step` (written after the checkpoint the
  // run continues from) are dropped first, so the file never holds a step twice.
  explicit MetricsLog(std::string path, int64_t resume_step = -1);
  void append(const nlohmann::json& line);
  const std::vector<nlohmann::json>& lines() const { return lines_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::vector<nlohmann::json> lines_;
};

// Every line of a metrics.jsonl; InputError naming the file and line for one that is not JSON.
std::vector<nlohmann::json> read_metrics(const std::string& path);

// Two panels, 1000x400: train loss (log scale) and validation MPJPE / rest / swapped by step.
// Written atomically as PNG.
void draw_curves(const std::string& png_path, const std::vector<nlohmann::json>& lines);

}  // namespace skelmo::train
