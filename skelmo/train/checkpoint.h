#pragma once
// Checkpoints: one file per checkpoint in <run>/checkpoints/ (step-00000250.pt, and best.pt for
// the best validation MPJPE so far), each written to a temporary name and renamed. A file holds
// the model, its EMA, the optimizer, the resolved config (YAML), the training state (JSON: step,
// data position, best figure) and torch's CPU generator state, so that `skelmo train --resume`
// continues exactly, and the sampler and evaluator rebuild the model from the file alone.
#include <torch/torch.h>

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelmo/core/config.h"
#include "skelmo/model/denoiser.h"

namespace skelmo::train {

inline constexpr int kCheckpointVersion = 1;

struct TrainState {
  int64_t step = 0;     // optimizer steps done
  int64_t epoch = 0;    // of the data, for the log
  nlohmann::json data;  // BatchSource::state()
  double best_mpjpe = std::numeric_limits<double>::infinity();
  int64_t best_step = -1;
  double train_seconds = 0;  // spent in training steps over the whole run, resumes included
  int world_size = 1;        // the run that wrote it (informative: any world size resumes)
  nlohmann::json to_json() const;
  static TrainState from_json(const nlohmann::json& j);  // throws InputError
};

// What a checkpoint holds; `ema` and `optimizer` may be null (EMA off; an exported model).
struct CheckpointContents {
  const Config* config = nullptr;
  const TrainState* state = nullptr;
  torch::nn::Module* model = nullptr;
  torch::nn::Module* ema = nullptr;
  torch::optim::Optimizer* optimizer = nullptr;
};
void save_checkpoint(const std::string& path, const CheckpointContents& contents);

// An opened checkpoint: its config and state are read, its modules are read on demand.
class CheckpointFile {
 public:
  // Throws InputError naming the file when it is missing, damaged (an entry's CRC-32 fails), not
  // a checkpoint, or of another version.
  explicit CheckpointFile(const std::string& path);
  const std::string& path() const { return path_; }
  const Config& config() const { return config_; }
  const TrainState& state() const { return state_; }
  bool has_ema() const { return has_ema_; }
  bool has_optimizer() const { return has_optimizer_; }  // false for an exported model
  // Each throws InputError naming the file and the part when it does not fit.
  void load_model(torch::nn::Module& model, bool ema);
  // Copies the weights (EMA when present) into every same-named parameter and buffer of `model`
  // and returns the names of those the checkpoint lacks, which keep their values (a module the
  // new config adds). InputError naming the parameter when a shape differs.
  std::vector<std::string> load_matching(torch::nn::Module& model);
  void load_optimizer(torch::optim::Optimizer& optimizer);
  void restore_rng();

 private:
  std::string path_;
  Config config_;
  TrainState state_;
  bool has_ema_ = false, has_optimizer_ = false;
  torch::serialize::InputArchive archive_;
};

// <run>/checkpoints, <run>/checkpoints/step-%08d.pt, <run>/checkpoints/best.pt
std::string checkpoint_dir(const std::string& run_dir);
std::string step_checkpoint_path(const std::string& run_dir, int64_t step);
std::string best_checkpoint_path(const std::string& run_dir);
// The step checkpoints of a run, by step ascending: (step, path).
std::vector<std::pair<int64_t, std::string>> list_checkpoints(const std::string& run_dir);
// The highest step's path, or "" when there is none.
std::string latest_checkpoint(const std::string& run_dir);
// Removes all but the `keep` latest step checkpoints (best.pt stays) and stale temporary files.
void prune_checkpoints(const std::string& run_dir, int64_t keep);

// For the sampler and the evaluator: a checkpoint file, or a run directory (its best.pt, else
// its latest step checkpoint). `ema`: the EMA weights when the checkpoint has them. The model is
// in eval mode on the CPU. Throws InputError for a missing or corrupt file.
struct LoadedModel {
  Config config;
  model::SkelMoModel model;
  int64_t step;
  std::string path;  // the file read
};
LoadedModel load_model(const std::string& checkpoint_or_run_dir, bool ema = true);

// `loaded` (load_model's: the EMA weights or the raw ones) as a checkpoint for sampling and
// evaluation only: its config (the file's, or a sampling config layered over it), the state of
// the file it was read from and its weights; no optimizer, about a quarter of the size. Atomic.
void export_model(const LoadedModel& loaded, const std::string& out);

// Whether a config key fixes what a model's weights mean, so that a checkpoint's config and a
// config used with its model must agree on it: model.*, diffusion.* but cond_dropout and
// patch_dropout (how often training drops the video, not what the network computes), and the data
// sizes the model was built for (data.frames, image_size, views, view_size, vertex_samples).
bool fixes_the_model(const std::string& key);

// The first key that fixes_the_model() and that differs, as
// "model.dim: the checkpoint has 64, the config has 32", or "" when they agree.
std::string model_config_mismatch(const Config& checkpoint, const Config& config);

}  // namespace skelmo::train
