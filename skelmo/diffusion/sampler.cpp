#include "skelmo/diffusion/sampler.h"

#include <cmath>

namespace skelmo::diffusion {
namespace {

// Every representation is in normalized units (the rest pose's bounding box side is 1): no
// joint, offset or parent-relative vector of a motion is this far.
constexpr double kMotionBound = 4.0;

// The network output with classifier-free guidance on the video.
torch::Tensor guided(const DenoiseFn& denoise, const torch::Tensor& x, const torch::Tensor& t,
                     double guidance) {
  if (guidance == 1.0) return denoise(x, t, {});
  const auto keep = torch::zeros({x.size(0)}, x.options().dtype(torch::kBool));
  const auto cond = denoise(x, t, keep);
  const auto uncond = denoise(x, t, keep.logical_not());
  return uncond + guidance * (cond - uncond);
}

torch::Tensor apply_mask(const torch::Tensor& x, const torch::Tensor& mask) {
  if (!mask.defined()) return x;
  auto m = mask.to(x.dtype());
  while (m.dim() < x.dim()) m = m.unsqueeze(-1);
  return x * m;
}

}  // namespace

std::vector<int64_t> respaced_timesteps(int64_t steps, int64_t count) {
  count = std::clamp<int64_t>(count, 1, steps);
  std::vector<int64_t> out;
  for (int64_t i = 0; i < count; ++i) {
    const double u = count == 1 ? 0.0 : double(i) / double(count - 1);
    const auto t = int64_t(std::llround(double(steps - 1) * (1.0 - u)));
    if (out.empty() || t < out.back()) out.push_back(t);
  }
  return out;
}

torch::Tensor sample(const GaussianDiffusion& diffusion, const DenoiseFn& denoise,
                     const torch::Tensor& x_T, const torch::Tensor& mask,
                     const SampleOptions& options, at::Generator generator) {
  const auto noise = [&](const torch::Tensor& like) {
    return generator.defined() ? torch::randn(like.sizes(), generator, like.options())
                               : torch::randn_like(like);
  };
  torch::NoGradGuard no_grad;
  const int64_t B = x_T.size(0);
  const auto long_options = torch::TensorOptions().dtype(torch::kLong).device(x_T.device());
  auto x = apply_mask(x_T, mask);
  if (diffusion.config().objective == Objective::regression) {
    const auto t = torch::full({B}, diffusion.steps() - 1, long_options);
    return apply_mask(guided(denoise, x, t, options.guidance), mask);
  }
  const auto timesteps = respaced_timesteps(diffusion.steps(), options.steps);
  const auto& alphas_cumprod = diffusion.alphas_cumprod();
  for (size_t i = 0; i < timesteps.size(); ++i) {
    const int64_t step = timesteps[i];
    const int64_t prev = i + 1 < timesteps.size() ? timesteps[i + 1] : -1;
    const double ab = alphas_cumprod[step].item<double>();
    const double ab_prev = prev >= 0 ? alphas_cumprod[prev].item<double>() : 1.0;
    const auto t = torch::full({B}, step, long_options);
    const auto output = guided(denoise, x, t, options.guidance);
    // x0 clipped to the motion's range (Ho et al.'s clip_denoised): with eps prediction the
    // first steps divide by sqrt(alpha_bar_T) ~ 1e-3, and an imperfect eps would blow up.
    const auto x0 = diffusion.predict_x0(x, t, output).clamp(-kMotionBound, kMotionBound);
    if (options.sampler == Sampler::ddim) {
      // Song et al. 2021, Eq. 12, with the eps that the clipped x0 implies.
      const auto eps = (x - std::sqrt(ab) * x0) / std::sqrt(1.0 - ab);
      const double sigma = options.eta * std::sqrt((1.0 - ab_prev) / (1.0 - ab)) *
                           std::sqrt(std::max(0.0, 1.0 - ab / ab_prev));
      x = std::sqrt(ab_prev) * x0 + std::sqrt(std::max(0.0, 1.0 - ab_prev - sigma * sigma)) * eps;
      if (sigma > 0.0) x = x + sigma * noise(x);
    } else {
      // Ancestral step of the respaced chain: the posterior q(x_prev | x_t, x0).
      const double beta = 1.0 - ab / ab_prev;
      const double mean_x0 = std::sqrt(ab_prev) * beta / (1.0 - ab);
      const double mean_xt = std::sqrt(1.0 - beta) * (1.0 - ab_prev) / (1.0 - ab);
      const double variance = beta * (1.0 - ab_prev) / (1.0 - ab);
      x = mean_x0 * x0 + mean_xt * x;
      if (prev >= 0 && variance > 0.0) x = x + std::sqrt(variance) * noise(x);
    }
    x = apply_mask(x, mask);
  }
  return x;
}

}  // namespace skelmo::diffusion
