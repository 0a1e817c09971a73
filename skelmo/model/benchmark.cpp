#include "skelmo/model/benchmark.h"

#include <torch/torch.h>

#include <chrono>
#include <functional>

#include "skelmo/core/stopwatch.h"
#include "skelmo/diffusion/gaussian.h"
#include "skelmo/model/denoiser.h"
#include "skelmo/model/synthetic.h"

namespace skelmo::model {
namespace {

// One forward + backward of `part` (a fresh graph each time), in seconds.
double run_once(const std::function<torch::Tensor()>& part) {
  const auto start = Clock::now();
  const auto y = part();
  if (y.requires_grad()) y.backward(torch::ones_like(y));  // a frozen backbone: forward only
  return seconds_since(start);
}

torch::Tensor leaf(torch::IntArrayRef shape) {
  return torch::randn(shape).requires_grad_(true);
}

}  // namespace

ModelBenchmark benchmark_model(const Config& config, const BenchmarkOptions& options) {
  torch::manual_seed(config.run.seed);
  const CostDims& d = options.dims;
  SkelMoModel model(config.model);
  model->train();
  const diffusion::GaussianDiffusion diffusion(config.diffusion);
  SyntheticSizes sizes;
  sizes.batch = d.batch;
  sizes.frames = d.frames;
  sizes.joints = d.joints;
  sizes.image = d.image;
  sizes.views = d.views;
  sizes.view_size = d.view_size;
  sizes.vertices = d.vertices;
  const auto batch = synthetic_batch(sizes);
  const auto& in = batch.inputs;
  const auto mask = SkelMoModelImpl::motion_mask(in);
  torch::optim::AdamW optimizer(model->parameters(), torch::optim::AdamWOptions(1e-4));

  ModelBenchmark result;
  result.parameters = count_parameters(*model).total;
  const ModelCost cost = forward_flops(*model, d);
  result.step_flops = 3.0 * cost.total();

  // The whole step.
  for (int64_t i = 0; i < options.warmup + options.steps; ++i) {
    const auto t0 = Clock::now();
    const auto cond = model->condition(in);
    const diffusion::DenoiseFn denoise = [&](const torch::Tensor& x, const torch::Tensor& t,
                                             const torch::Tensor& drop) {
      return model->forward(x, t, in, cond, drop);
    };
    const auto loss = diffusion.loss(denoise, model->encode_motion(batch.motion, cond), mask);
    const double forward = seconds_since(t0);
    const auto t1 = Clock::now();
    loss.backward();
    const double backward = seconds_since(t1);
    const auto t2 = Clock::now();
    optimizer.step();
    optimizer.zero_grad();
    const double step = seconds_since(t2);
    if (i >= options.warmup &&
        (result.forward_seconds == 0 || forward + backward + step < result.step_seconds())) {
      result.forward_seconds = forward;  // the fastest step, as for the parts
      result.backward_seconds = backward;
      result.optimizer_seconds = step;
    }
  }

  // Each part alone, on inputs of the shapes it sees inside the step.
  const int64_t B = d.batch, L = d.frames, J = d.joints, C = config.model.dim;
  BlockContext ctx;
  Condition cond;
  torch::Tensor video_tokens;
  {
    torch::NoGradGuard no_grad;
    cond = model->condition(in);
    ctx = model->context(in, cond, L);
    video_tokens = cond.video;
  }
  const int64_t P = video_tokens.size(2);
  const auto h = leaf({B, L + 1, J, C});
  const auto frames = leaf({B, L, J, C});
  const auto video = leaf({B, L, P, C});
  const auto x_t = torch::randn({B, L, J, 3});
  const auto t = torch::randint(0, config.diffusion.steps, {B}, torch::kLong);
  std::vector<std::function<torch::Tensor()>> runs;
  const auto add = [&](const std::string& name, const std::function<torch::Tensor()>& part) {
    result.parts.push_back({name, 0.0, 3.0 * cost.part(name)});
    runs.push_back(part);
  };
  const auto blocks = [&](const std::function<torch::Tensor(DenoiserBlockImpl&)>& part) {
    return [&, part] {
      torch::Tensor sum;
      for (const auto& block : *model->blocks) {
        const auto y = part(*block->as<DenoiserBlockImpl>()).sum();
        sum = sum.defined() ? sum + y : y;
      }
      return sum;
    };
  };
  add("embed_out", [&] {
    const auto e = model->embed(x_t, t, in, cond);
    return model->out->forward(model->norm_out->forward(e.slice(1, 1)));
  });
  add("video_backbone", [&] { return model->backbone_features(in.video.flatten(0, 1)); });
  add("video_encoder",
      [&] { return model->video_encoder->forward(leaf(video_tokens.sizes()), in.frame_mask); });
  if (config.model.injection.enabled)
    add("injection_features", [&] { return model->texture_condition(in).joint_features; });
  add("skeletal_attention", blocks([&](DenoiserBlockImpl& b) {
        const auto fresh = model->context(in, cond, L);  // the topology terms are learned
        return b.skeletal_update(h, fresh);
      }));
  add("temporal_attention",
      blocks([&](DenoiserBlockImpl& b) { return b.temporal_update(h, ctx); }));
  if (config.model.fusion.mode == FusionMode::none) {
    add("s_from_x",
        blocks([&](DenoiserBlockImpl& b) { return b.video_pool->forward(video.mean(2, true)); }));
  } else {
    add("s_from_x",
        blocks([&](DenoiserBlockImpl& b) { return b.s_from_x->cross(frames, video, 2); }));
    if (config.model.fusion.mode == FusionMode::bidirectional)
      add("x_from_s", blocks([&](DenoiserBlockImpl& b) {
            return b.x_from_s->cross(video, frames, 2, ctx.joint_keys);
          }));
  }
  if (config.model.injection.enabled)
    add("injection_attention",
        blocks([&](DenoiserBlockImpl& b) { return b.injection_update(h, ctx); }));
  add("mlp", blocks([&](DenoiserBlockImpl& b) {
        auto y = b.mlp_update(h).sum();
        if (!b.video_mlp.is_empty()) y = y + b.video_mlp->forward(video).sum();
        return y;
      }));
  // Round-robin over the parts, keeping each part's fastest run: other processes on these shared
  // cores only ever add time, and spreading the runs keeps one busy moment from hitting one part.
  for (auto& run : runs) run_once(run);  // warmup
  for (int64_t round = 0; round < options.steps; ++round)
    for (size_t i = 0; i < runs.size(); ++i) {
      const double seconds = run_once(runs[i]);
      auto& best = result.parts[i].seconds;
      best = (round == 0) ? seconds : std::min(best, seconds);
    }
  return result;
}

}  // namespace skelmo::model
