#pragma once
// Samplers (paper Sec. 4.4 and DESIGN.md): ancestral DDPM and DDIM over any number of steps
// respaced from the training schedule, and classifier-free guidance on the video condition.
#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "skelmo/diffusion/gaussian.h"

namespace skelmo::diffusion {

struct SampleOptions {
  Sampler sampler = Sampler::ddim;
  int64_t steps = 50;     // denoising steps (at most T)
  double eta = 0.0;       // DDIM stochasticity; 0 = deterministic
  double guidance = 1.0;  // output = uncond + guidance * (cond - uncond); 1 = one call, no guidance
};

// The respaced timesteps, descending from T - 1 to 0: `count` values (count clamped to [1, T]).
std::vector<int64_t> respaced_timesteps(int64_t steps, int64_t count);

// Runs the reverse process from x_T [B, ...] (the caller's noise: the same x_T gives the same
// sample with DDIM eta = 0). mask (bool, broadcastable like GaussianDiffusion::masked_mse's)
// zeroes padding after every step; undefined = all real. The regression objective makes one call.
// Stochastic steps (DDPM, DDIM with eta > 0) draw from `generator` (undefined: torch's default).
// Returns the x0 sample [B, ...] in the model's representation.
torch::Tensor sample(const GaussianDiffusion& diffusion, const DenoiseFn& denoise,
                     const torch::Tensor& x_T, const torch::Tensor& mask,
                     const SampleOptions& options, at::Generator generator = {});

}  // namespace skelmo::diffusion
