#include "skelmo/train/schedule.h"

#include <algorithm>
#include <cmath>

namespace skelmo::train {

double learning_rate(const TrainConfig& train, int64_t step) {
  double lr = train.lr * std::pow(train.lr_decay, double(step / train.lr_decay_every));
  if (step < train.warmup_steps) lr *= double(step + 1) / double(train.warmup_steps);
  return lr;
}

double ema_decay(const TrainConfig& train, int64_t step) {
  return std::min(train.ema_decay, double(1 + step) / double(10 + step));
}

}  // namespace skelmo::train
