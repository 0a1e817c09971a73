#include "skelmo/train/ema.h"

namespace skelmo::train {
namespace {

// The tensors of both modules in one order: parameters, then buffers.
std::pair<std::vector<torch::Tensor>, std::vector<torch::Tensor>> pairs(
    torch::nn::Module& a, const torch::nn::Module& b) {
  auto xs = a.parameters(), ys = b.parameters();
  for (const auto& t : a.buffers()) xs.push_back(t);
  for (const auto& t : b.buffers()) ys.push_back(t);
  TORCH_CHECK(xs.size() == ys.size(), "ema: modules differ (", xs.size(), " vs ", ys.size(),
              " tensors)");
  return {xs, ys};
}

}  // namespace

void copy_weights(torch::nn::Module& to, const torch::nn::Module& from) {
  torch::NoGradGuard no_grad;
  auto [xs, ys] = pairs(to, from);
  for (size_t i = 0; i < xs.size(); ++i) xs[i].copy_(ys[i]);
}

void ema_update(torch::nn::Module& ema, const torch::nn::Module& model, double decay) {
  torch::NoGradGuard no_grad;
  auto [xs, ys] = pairs(ema, model);
  for (size_t i = 0; i < xs.size(); ++i) {
    if (xs[i].is_floating_point())
      xs[i].mul_(decay).add_(ys[i], 1.0 - decay);
    else
      xs[i].copy_(ys[i]);
  }
}

}  // namespace skelmo::train
