#pragma once
// The training loop (paper Sec. 4.4 and 5.1): AdamW with the paper's step decay and an optional
// warmup, gradient clipping, EMA weights, video dropout for guidance, data-parallel gradients
// over ranks, periodic validation (validation.h), metrics.jsonl and curves.png, checkpoints.
//
// Exactness: every random draw of a step is a function of (run.seed, step, sample id, rank)
// (draws.h), gradients are the whole global batch's (each rank's loss is weighted by its share
// of the real entries, then gradients are summed over ranks), and validation draws from its own
// seeds. So a run resumed from a checkpoint ends with the weights of an uninterrupted one, and N
// processes end with the weights of one process with the whole batch (up to float rounding).
#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "skelmo/core/config.h"
#include "skelmo/model/denoiser.h"
#include "skelmo/train/distributed.h"
#include "skelmo/train/source.h"
#include "skelmo/train/validation.h"

namespace skelmo::train {

struct TrainResult {
  int64_t step = 0;          // optimizer steps done
  bool interrupted = false;  // stopped early (Ctrl-C or the stop function)
  std::string checkpoint;    // the last checkpoint written ("" on ranks > 0)
  double best_mpjpe = 0;
  int64_t best_step = -1;
  std::optional<ValidationResult> last_validation;
  double train_seconds = 0, validation_seconds = 0;
};

// Asked once per step with the step just taken (1-based); true stops the run after that step
// with a checkpoint, as Ctrl-C does. Over ranks, one rank asking stops all of them.
using StopFn = std::function<bool(int64_t step)>;

class Trainer {
 public:
  // run_dir: where rank 0 writes metrics.jsonl, curves.png and checkpoints/ ("" on the other
  // ranks). The model runs on dist.device(); it is initialized from run.seed and broadcast from
  // rank 0.
  Trainer(const Config& config, std::unique_ptr<BatchSource> source, ValidationSet validation,
          Distributed& dist, std::string run_dir);
  ~Trainer();

  // Continues from a checkpoint: weights, EMA, optimizer, step, data position, RNG. The
  // checkpoint's model must be this config's (see model_config_mismatch).
  void resume(const std::string& checkpoint);
  // A new run that starts from another run's checkpoint (`skelmo train --from`): as resume, but
  // its best validation starts anew, so this run's best.pt is its own.
  void start_from(const std::string& checkpoint);
  // A new run at step 0 whose model and EMA start as the checkpoint's weights (its EMA when it
  // has one; `skelmo train --weights`): the parameters it lacks keep their initialization, the
  // optimizer, schedule and data start fresh.
  void start_from_weights(const std::string& checkpoint);
  // Trains up to train.steps; `stop` defaults to interrupt_requested() (Ctrl-C). Throws Error for
  // a NaN/Inf loss or gradient, naming the step and the last good checkpoint.
  TrainResult run(const StopFn& stop = {});

  int64_t step() const;
  model::SkelMoModel& model();
  // The EMA model (the model itself when train.ema_decay is 0).
  model::SkelMoModel& ema_model();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skelmo::train
