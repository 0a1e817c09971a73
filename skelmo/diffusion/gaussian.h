#pragma once
// Gaussian diffusion over motion tensors (paper Sec. 4.4): noise schedules, forward noising
// q(x_t | x_0), conversions between the network's target (eps, x0 or v) and the estimates the
// samplers need, and the simple masked loss. Tensors are [B, ...] with one timestep per sample;
// motion is [B, L, J, 3].
#include <torch/torch.h>

#include <cstdint>
#include <functional>

#include "skelmo/core/config.h"

namespace skelmo::diffusion {

// The denoiser as the diffusion code sees it: x_t [B, ...], t [B] int64 in [0, T), drop_video [B]
// (true or the model's code of what a sample's video loses; undefined: keep every video) ->
// network output with x_t's shape.
using DenoiseFn = std::function<torch::Tensor(const torch::Tensor& x_t, const torch::Tensor& t,
                                              const torch::Tensor& drop_video)>;

// Linear betas from `start` to `end`: [T] float64.
torch::Tensor linear_betas(int64_t steps, double start, double end);
// Nichol & Dhariwal's cosine schedule, alpha_bar(s) = cos^2((s / T + 0.008) / 1.008 * pi / 2)
// normalized by alpha_bar(0), betas clipped at 0.999: [T] float64.
torch::Tensor cosine_betas(int64_t steps);

class GaussianDiffusion {
 public:
  explicit GaussianDiffusion(const DiffusionConfig& config);

  int64_t steps() const { return config_.steps; }
  const DiffusionConfig& config() const { return config_; }
  const torch::Tensor& betas() const { return betas_; }                    // [T] float64
  const torch::Tensor& alphas_cumprod() const { return alphas_cumprod_; }  // [T] float64

  // alpha_bar_t for t [B] int64, shaped to broadcast over like [B, ...] (like's dtype, device).
  torch::Tensor alpha_bar(const torch::Tensor& t, const torch::Tensor& like) const;

  // x_t = sqrt(alpha_bar_t) x0 + sqrt(1 - alpha_bar_t) noise. x0, noise [B, ...], t [B].
  torch::Tensor q_sample(const torch::Tensor& x0, const torch::Tensor& t,
                         const torch::Tensor& noise) const;

  // What the network is trained to output (diffusion.prediction; x0 for the regression objective).
  torch::Tensor target(const torch::Tensor& x0, const torch::Tensor& t,
                       const torch::Tensor& noise) const;
  // Network output -> estimates of x0 and of eps. All [B, ...].
  torch::Tensor predict_x0(const torch::Tensor& x_t, const torch::Tensor& t,
                           const torch::Tensor& output) const;
  torch::Tensor predict_eps(const torch::Tensor& x_t, const torch::Tensor& t,
                            const torch::Tensor& output) const;

  // The simple loss (paper Sec. 4.4): mean squared error between output and target over the real
  // entries. output, target [B, ...]; mask (bool) broadcasts to output with its last dims dropped
  // or kept (e.g. [B, L, J] for [B, L, J, 3]).
  static torch::Tensor masked_mse(const torch::Tensor& output, const torch::Tensor& target,
                                  const torch::Tensor& mask);

  // One training loss with random timesteps, noise and video dropout (diffusion.cond_dropout);
  // the regression objective uses t = T - 1 and x_t = pure noise. x0 [B, ...], mask as above.
  torch::Tensor loss(const DenoiseFn& denoise, const torch::Tensor& x0,
                     const torch::Tensor& mask) const;
  // The same with everything given: t [B], noise like x0, drop_video as DenoiseFn's.
  torch::Tensor loss(const DenoiseFn& denoise, const torch::Tensor& x0, const torch::Tensor& mask,
                     const torch::Tensor& t, const torch::Tensor& noise,
                     const torch::Tensor& drop_video) const;

 private:
  DiffusionConfig config_;
  torch::Tensor betas_, alphas_cumprod_;
};

}  // namespace skelmo::diffusion
