#include "skelmo/train/validation.h"

#include <algorithm>
#include <chrono>

#include "skelmo/diffusion/sampler.h"
#include "skelmo/train/draws.h"

namespace skelmo::train {

nlohmann::json ValidationResult::to_json(int64_t step) const {
  nlohmann::json by = nlohmann::json::object();
  for (const auto& [reason, g] : by_reason) {
    by[reason] = {{"mpjpe", g.mpjpe}, {"rest", g.rest}, {"swapped", g.swapped}, {"count", g.count}};
    if (g.tracks_alone) by[reason]["tracks_alone"] = *g.tracks_alone;
    if (g.origin) by[reason]["origin"] = *g.origin;
  }
  nlohmann::json line = {{"step", step},
                         {"val_loss", loss},
                         {"mpjpe", all.mpjpe},
                         {"mpjpe_rest", all.rest},
                         {"mpjpe_swapped", all.swapped},
                         {"mpjpe_by", by},
                         {"val_count", all.count},
                         {"seconds", seconds}};
  if (all.tracks_alone) line["mpjpe_tracks_alone"] = *all.tracks_alone;
  if (all.origin) line["mpjpe_origin"] = *all.origin;
  return line;
}

torch::Tensor mpjpe_per_sample(const torch::Tensor& prediction, const torch::Tensor& truth,
                               const torch::Tensor& mask) {
  TORCH_CHECK(prediction.sizes() == truth.sizes() && truth.dim() == 4, "mpjpe: prediction ",
              prediction.sizes(), " and truth ", truth.sizes(), " must both be [B, L, J, 3]");
  const auto m = mask.to(torch::kDouble);
  const auto error = (prediction - truth).to(torch::kDouble).norm(2, -1);  // [B, L, J]
  return (error * m).sum({1, 2}) / m.sum({1, 2}).clamp_min(1.0);
}

namespace {

// Sums per split reason in validate(): mpjpe, rest, swapped, tracks alone, origin, samples.
constexpr int64_t kFigures = 6;

bool tracks_alone(const Config& config) {
  return config.diffusion.patch_dropout > 0.0;
}

bool searched(const Config& config) {
  return config.model.representation == Representation::search_offset;
}

// Adds the figures of `batch` (a chunk of the subset) to `s`, laid out as in validate(). The
// swapped videos are the chunk's partners' [B, L, 3, H, W] (and features, roots and start
// headings, when defined).
void add_chunk(model::SkelMoModelImpl& model, const diffusion::GaussianDiffusion& diffusion,
               const data::Batch& batch, const torch::Tensor& swapped_video,
               const torch::Tensor& swapped_features, const torch::Tensor& swapped_roots,
               const torch::Tensor& swapped_start_heading, const std::vector<std::string>& reasons,
               const Config& config, c10::Device device, double* s) {
  const auto to_device = [&](const torch::Tensor& x) { return x.to(device); };
  const auto in = map_inputs(batch.inputs, to_device);
  const auto truth = batch.motion.to(device);
  const auto mask = model::SkelMoModelImpl::motion_mask(in);
  const auto cond = model.condition(in);
  const diffusion::DenoiseFn denoise = [&](const torch::Tensor& x, const torch::Tensor& t,
                                           const torch::Tensor& drop) {
    return model.forward(x, t, in, cond, drop);
  };
  // The same timesteps and noise at every validation, so that the figures compare over time.
  const auto draws =
      draw_per_sample(batch.infos, mix_seed(uint64_t(config.run.seed), hash_text("validation")), 0,
                      truth.size(1), batch.inputs.joint_mask, config.diffusion, false);
  const auto noise = draws.noise.to(device), t = draws.t.to(device);
  const auto x0 = model.encode_motion(truth, cond);
  const double count = mask.sum().item<double>() * double(x0.size(-1));
  s[0] += diffusion.loss(denoise, x0, mask, t, noise, {}).item<double>() * count;
  s[1] += count;

  diffusion::SampleOptions options;
  options.sampler = Sampler::ddim;
  options.steps = config.train.val_steps;
  const auto predicted =
      model.decode_motion(diffusion::sample(diffusion, denoise, noise, mask, options), cond);

  // The same characters, driven by their partners' videos: tokens, tracks, heading and searched
  // root all from the partner's window (its frames tracked from their first, the clip before it
  // not at hand).
  auto swapped_in = in;
  swapped_in.video = to_device(swapped_video);
  if (swapped_features.defined()) swapped_in.video_features = to_device(swapped_features);
  swapped_in.tracks = torch::Tensor();
  swapped_in.roots = swapped_roots.defined() ? to_device(swapped_roots) : torch::Tensor();
  swapped_in.start_heading =
      swapped_start_heading.defined() ? to_device(swapped_start_heading) : torch::Tensor();
  auto swapped_cond = cond;
  model.window_condition(swapped_in, swapped_cond);
  const diffusion::DenoiseFn swapped_denoise =
      [&](const torch::Tensor& x, const torch::Tensor& step, const torch::Tensor& drop) {
        return model.forward(x, step, swapped_in, swapped_cond, drop);
      };
  const auto swapped = model.decode_motion(
      diffusion::sample(diffusion, swapped_denoise, noise, mask, options), swapped_cond);
  const auto rest = in.rest.unsqueeze(1).expand_as(truth);

  const auto e_model = mpjpe_per_sample(predicted, truth, mask).cpu();
  const auto e_rest = mpjpe_per_sample(rest, truth, mask).cpu();
  const auto e_swapped = mpjpe_per_sample(swapped, truth, mask).cpu();
  const auto e_origin =
      cond.origin.defined() ? mpjpe_per_sample(cond.origin, truth, mask).cpu() : e_rest;
  auto e_tracks = torch::zeros_like(e_model);
  if (tracks_alone(config)) {
    const auto patches = torch::full({batch.size()}, model::kDropPatches,
                                     torch::TensorOptions().dtype(torch::kLong).device(device));
    const diffusion::DenoiseFn tracks_denoise =
        [&](const torch::Tensor& x, const torch::Tensor& step, const torch::Tensor&) {
          return model.forward(x, step, in, cond, patches);
        };
    const auto tracked = model.decode_motion(
        diffusion::sample(diffusion, tracks_denoise, noise, mask, options), cond);
    e_tracks = mpjpe_per_sample(tracked, truth, mask).cpu();
  }
  for (int64_t b = 0; b < batch.size(); ++b) {
    const auto& reason = batch.infos[size_t(b)].split_reason;
    const auto r = std::lower_bound(reasons.begin(), reasons.end(), reason) - reasons.begin();
    TORCH_CHECK(size_t(r) < reasons.size() && reasons[size_t(r)] == reason,
                "validation: split_reason ", reason, " is not in the subset's list");
    double* g = s + 2 + kFigures * r;
    g[0] += e_model[b].item<double>();
    g[1] += e_rest[b].item<double>();
    g[2] += e_swapped[b].item<double>();
    g[3] += e_tracks[b].item<double>();
    g[4] += e_origin[b].item<double>();
    g[5] += 1.0;
  }
}

}  // namespace

ValidationResult validate(model::SkelMoModelImpl& model,
                          const diffusion::GaussianDiffusion& diffusion, const ValidationSet& set,
                          const Config& config, Distributed& dist, c10::Device device) {
  const auto start = std::chrono::steady_clock::now();
  torch::NoGradGuard no_grad;
  const bool was_training = model.is_training();
  model.eval();
  const auto R = int64_t(set.reasons.size());
  // [loss sum, loss count, then kFigures per reason]
  auto sums = torch::zeros({2 + kFigures * R}, torch::kDouble);
  // In chunks of the training batch, so that memory stays what training needs.
  const int64_t B = set.batch.size(), chunk = std::max<int64_t>(1, config.train.batch_size);
  for (int64_t begin = 0; begin < B; begin += chunk) {
    const int64_t end = std::min(B, begin + chunk);
    const auto part = [&](const torch::Tensor& x) {
      return x.defined() ? x.slice(0, begin, end) : torch::Tensor();
    };
    add_chunk(model, diffusion, slice_batch(set.batch, begin, end), part(set.swapped_video),
              part(set.swapped_video_features), part(set.swapped_roots),
              part(set.swapped_start_heading), set.reasons, config, device,
              sums.data_ptr<double>());
  }
  dist.all_reduce_sum(sums, "validation figures");
  if (was_training) model.train();

  ValidationResult result;
  auto s = sums.accessor<double, 1>();
  result.loss = s[0] / std::max(s[1], 1.0);
  double tracks_sum = 0, origin_sum = 0;
  for (int64_t r = 0; r < R; ++r) {
    const auto g = [&](int64_t k) { return s[2 + kFigures * r + k]; };
    MpjpeGroup group;
    group.count = int64_t(g(5));
    const double n = std::max(g(5), 1.0);
    group.mpjpe = g(0) / n, group.rest = g(1) / n, group.swapped = g(2) / n;
    if (tracks_alone(config)) group.tracks_alone = g(3) / n;
    if (searched(config)) group.origin = g(4) / n;
    result.by_reason[set.reasons[size_t(r)]] = group;
    result.all.mpjpe += g(0), result.all.rest += g(1), result.all.swapped += g(2);
    tracks_sum += g(3), origin_sum += g(4), result.all.count += group.count;
  }
  const double n = std::max<double>(double(result.all.count), 1.0);
  result.all.mpjpe /= n, result.all.rest /= n, result.all.swapped /= n;
  if (tracks_alone(config)) result.all.tracks_alone = tracks_sum / n;
  if (searched(config)) result.all.origin = origin_sum / n;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace skelmo::train
