#include "skelmo/diffusion/gaussian.h"

#include <cmath>

namespace skelmo::diffusion {

torch::Tensor linear_betas(int64_t steps, double start, double end) {
  return torch::linspace(start, end, steps, torch::kDouble);
}

torch::Tensor cosine_betas(int64_t steps) {
  const double s = 0.008, pi = std::acos(-1.0);
  const auto f = [&](double u) {
    const double c = std::cos((u / double(steps) + s) / (1.0 + s) * pi / 2.0);
    return c * c;
  };
  auto betas = torch::empty({steps}, torch::kDouble);
  auto a = betas.accessor<double, 1>();
  for (int64_t i = 0; i < steps; ++i) a[i] = std::min(1.0 - f(double(i + 1)) / f(double(i)), 0.999);
  return betas;
}

GaussianDiffusion::GaussianDiffusion(const DiffusionConfig& config) : config_(config) {
  betas_ = config.schedule == Schedule::cosine
               ? cosine_betas(config.steps)
               : linear_betas(config.steps, config.beta_start, config.beta_end);
  alphas_cumprod_ = torch::cumprod(1.0 - betas_, 0);
}

torch::Tensor GaussianDiffusion::alpha_bar(const torch::Tensor& t,
                                           const torch::Tensor& like) const {
  TORCH_CHECK(t.dim() == 1 && t.size(0) == like.size(0), "diffusion: t ", t.sizes(),
              " must be [B] for a tensor ", like.sizes());
  std::vector<int64_t> shape(like.dim(), 1);
  shape[0] = t.size(0);
  return alphas_cumprod_.index_select(0, t.to(torch::kCPU, torch::kLong))
      .to(like.device(), like.scalar_type())
      .view(shape);
}

torch::Tensor GaussianDiffusion::q_sample(const torch::Tensor& x0, const torch::Tensor& t,
                                          const torch::Tensor& noise) const {
  const auto ab = alpha_bar(t, x0);
  return ab.sqrt() * x0 + (1.0 - ab).sqrt() * noise;
}

torch::Tensor GaussianDiffusion::target(const torch::Tensor& x0, const torch::Tensor& t,
                                        const torch::Tensor& noise) const {
  if (config_.objective == Objective::regression || config_.prediction == Prediction::x0) return x0;
  if (config_.prediction == Prediction::eps) return noise;
  const auto ab = alpha_bar(t, x0);  // v = sqrt(ab) eps - sqrt(1 - ab) x0
  return ab.sqrt() * noise - (1.0 - ab).sqrt() * x0;
}

torch::Tensor GaussianDiffusion::predict_x0(const torch::Tensor& x_t, const torch::Tensor& t,
                                            const torch::Tensor& output) const {
  if (config_.objective == Objective::regression || config_.prediction == Prediction::x0)
    return output;
  const auto ab = alpha_bar(t, x_t);
  if (config_.prediction == Prediction::eps) return (x_t - (1.0 - ab).sqrt() * output) / ab.sqrt();
  return ab.sqrt() * x_t - (1.0 - ab).sqrt() * output;  // v
}

torch::Tensor GaussianDiffusion::predict_eps(const torch::Tensor& x_t, const torch::Tensor& t,
                                             const torch::Tensor& output) const {
  if (config_.objective != Objective::regression && config_.prediction == Prediction::eps)
    return output;
  const auto ab = alpha_bar(t, x_t);
  if (config_.objective == Objective::regression || config_.prediction == Prediction::x0)
    return (x_t - ab.sqrt() * output) / (1.0 - ab).sqrt();
  return (1.0 - ab).sqrt() * x_t + ab.sqrt() * output;  // v
}

torch::Tensor GaussianDiffusion::masked_mse(const torch::Tensor& output,
                                            const torch::Tensor& target,
                                            const torch::Tensor& mask) {
  TORCH_CHECK(output.sizes() == target.sizes(), "diffusion: output ", output.sizes(),
              " and target ", target.sizes(), " differ");
  auto error = (output - target).square();
  if (!mask.defined()) return error.mean();
  auto m = mask.to(error.dtype());
  while (m.dim() < error.dim()) m = m.unsqueeze(-1);
  const auto weight = m.expand_as(error);
  return (error * weight).sum() / weight.sum().clamp_min(1.0);
}

torch::Tensor GaussianDiffusion::loss(const DenoiseFn& denoise, const torch::Tensor& x0,
                                      const torch::Tensor& mask) const {
  const int64_t B = x0.size(0);
  const auto long_options = torch::TensorOptions().dtype(torch::kLong).device(x0.device());
  const auto t = config_.objective == Objective::regression
                     ? torch::full({B}, config_.steps - 1, long_options)
                     : torch::randint(0, config_.steps, {B}, long_options);
  torch::Tensor drop;
  if (config_.cond_dropout > 0.0) drop = torch::rand({B}, x0.options()) < config_.cond_dropout;
  return loss(denoise, x0, mask, t, torch::randn_like(x0), drop);
}

torch::Tensor GaussianDiffusion::loss(const DenoiseFn& denoise, const torch::Tensor& x0,
                                      const torch::Tensor& mask, const torch::Tensor& t,
                                      const torch::Tensor& noise,
                                      const torch::Tensor& drop_video) const {
  const auto x_t = config_.objective == Objective::regression ? noise : q_sample(x0, t, noise);
  return masked_mse(denoise(x_t, t, drop_video), target(x0, t, noise), mask);
}

}  // namespace skelmo::diffusion
