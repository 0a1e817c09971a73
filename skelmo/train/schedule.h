#pragma once
// What changes with the optimizer step alone: the learning rate and the EMA decay. Pure
// functions of the step, so a resumed run needs no scheduler state beyond the step. torch-free.
#include <cstdint>

#include "skelmo/core/config.h"

namespace skelmo::train {

// The learning rate of optimizer step `step` (0-based): the paper's step decay
// lr * lr_decay^floor(step / lr_decay_every) (Sec. 5.1: x0.99 every 10k steps), times a linear
// warmup (step + 1) / warmup_steps over the first warmup_steps.
double learning_rate(const TrainConfig& train, int64_t step);

// The EMA decay after optimizer step `step` (0-based): min(ema_decay, (1 + step) / (10 + step)),
// so that the average of a short run is not dominated by the initial weights. 0 when EMA is off.
double ema_decay(const TrainConfig& train, int64_t step);

}  // namespace skelmo::train
