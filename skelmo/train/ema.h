#pragma once
// The exponential moving average of the weights, kept in a second model of the same
// architecture. Validation, sampling and evaluation use it (train.ema_decay > 0).
#include <torch/torch.h>

namespace skelmo::train {

// to <- from, parameters and buffers (modules of one architecture).
void copy_weights(torch::nn::Module& to, const torch::nn::Module& from);

// ema <- decay * ema + (1 - decay) * model for parameters and floating-point buffers; other
// buffers are copied.
void ema_update(torch::nn::Module& ema, const torch::nn::Module& model, double decay);

}  // namespace skelmo::train
