#pragma once
// `skelmo train`: the run directory, the launcher's environment, the dataset, then the Trainer.
//   skelmo train -c CONFIG [-c OVERLAY ...] [--set k=v ...] --run-dir DIR
//                [--resume | --from CKPT | --weights CKPT]
// Without --resume, DIR must not exist or be empty. With --resume, training continues from DIR's
// latest checkpoint; the config is DIR/config.yaml unless -c is given, and may differ from the
// checkpoint's only in train.steps (raised, or lowered to no less than the checkpoint's step) and
// in run.* other than run.seed (machine settings). With --from, a new run in DIR starts from
// another run's checkpoint, its whole training state (weights, EMA, optimizer, step, RNG, loader
// position) but not its best validation: a branch, e.g. to try another augmentation from step N
// without training the first N steps again. Its config may differ in anything but the keys that
// fix what the weights mean (train::fixes_the_model: model.*, diffusion.* but the dropouts, and
// the data sizes). With --weights, a new run at step 0 starts from a checkpoint's weights only
// (Trainer::start_from_weights): its config may change anything that keeps the shapes of the
// parameters both models have, e.g. add a module (model.tracks), which starts at its
// initialization.
// torch-free.
#include <string>
#include <vector>

#include "skelmo/core/config.h"

namespace skelmo::train {

struct TrainCommand {
  std::vector<std::string> files, overrides;
  std::string run_dir;
  bool resume = false;
  std::string from;               // a checkpoint to branch from (--from)
  std::string weights;            // a checkpoint whose weights start a new run (--weights)
  std::vector<std::string> argv;  // recorded in the run directory
};

// Trains. Throws Interrupted after Ctrl-C (the checkpoint is written), InputError for bad input
// (config, run directory, dataset), Error for failures (NaN loss, a dead peer).
void run_training(const TrainCommand& command);

// The first key where `given` may not differ from the config `run` of a checkpoint at step
// `step` when resuming, as a sentence naming the key and both values, or "" when resuming is
// allowed: train.steps may change to any value >= step, run.* but run.seed may change.
std::string resume_config_mismatch(const Config& run, int64_t step, const Config& given);

// The same for a new run branching from that checkpoint (--from): the keys that fix the model's
// meaning (fixes_the_model) may not differ, train.steps must be >= step, anything else may.
std::string branch_config_mismatch(const Config& run, int64_t step, const Config& given);

}  // namespace skelmo::train
