#include "skelmo/train/draws.h"

#include <ATen/CPUGeneratorImpl.h>

#include "skelmo/model/denoiser.h"

namespace skelmo::train {

uint64_t mix_seed(uint64_t a, uint64_t b) {
  uint64_t z = a + 0x9e3779b97f4a7c15ULL * (b + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

uint64_t hash_text(const std::string& text) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

SampleDraws draw_per_sample(const std::vector<data::SampleInfo>& infos, uint64_t seed, int64_t step,
                            int64_t frames, const torch::Tensor& joint_mask,
                            const DiffusionConfig& diffusion, bool dropout) {
  const auto B = int64_t(infos.size());
  TORCH_CHECK(joint_mask.dim() == 2 && joint_mask.size(0) == B, "draws: joint_mask ",
              joint_mask.sizes(), " must be [B, J] for ", B, " samples");
  const int64_t T = diffusion.steps, J = joint_mask.size(1);
  const auto real = joint_mask.to(torch::kCPU, torch::kLong).sum(1);
  auto t = torch::empty({B}, torch::kLong);
  auto drop = torch::full({B}, model::kKeepVideo, torch::kLong);
  auto noise = torch::zeros({B, frames, J, 3});
  for (int64_t b = 0; b < B; ++b) {
    auto gen = at::detail::createCPUGenerator(
        mix_seed(mix_seed(seed, uint64_t(step)), hash_text(infos[size_t(b)].id)));
    // Always drawn in this order, so that a switch does not shift the other draws.
    const auto u = torch::rand({2}, gen, torch::kDouble);
    const auto sample_t = std::min<int64_t>(int64_t(u[0].item<double>() * double(T)), T - 1);
    t[b] = diffusion.objective == Objective::regression ? T - 1 : sample_t;
    const int64_t Jb = real[b].item<int64_t>();
    noise[b].slice(1, 0, Jb).copy_(
        torch::randn({Jb, frames, 3}, gen, torch::kFloat).transpose(0, 1));
    // Drawn after the noise, so that runs without patch dropout keep the draws they had.
    const double patches = torch::rand({1}, gen, torch::kDouble).item<double>();
    if (u[1].item<double>() < diffusion.cond_dropout)
      drop[b] = model::kDropVideo;
    else if (patches < diffusion.patch_dropout)
      drop[b] = model::kDropPatches;
  }
  SampleDraws draws{t, noise, {}};
  if (dropout && (diffusion.cond_dropout > 0.0 || diffusion.patch_dropout > 0.0)) draws.drop = drop;
  return draws;
}

}  // namespace skelmo::train
