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

SyntheticSizes synthetic_sizes(const CostDims& d) {
  SyntheticSizes sizes;
  sizes.batch = d.batch;
  sizes.frames = d.frames;
  sizes.joints = d.joints;
  sizes.image = d.image;
  sizes.views = d.views;
  sizes.view_size = d.view_size;
  sizes.vertices = d.vertices;
  return sizes;
}

// The whole training step, warmup + steps times: result's forward, backward and optimizer
// seconds are those of the fastest step after warmup, as for the parts.
void time_steps(SkelMoModel& model, const diffusion::GaussianDiffusion& diffusion,
                const SyntheticBatch& batch, const BenchmarkOptions& options,
                ModelBenchmark& result) {
  const auto& in = batch.inputs;
  const auto mask = SkelMoModelImpl::motion_mask(in);
  torch::optim::AdamW optimizer(model->parameters(), torch::optim::AdamWOptions(1e-4));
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
      result.forward_seconds = forward;
      result.backward_seconds = backward;
      result.optimizer_seconds = step;
    }
  }
}

// What the parts run alone are fed: the step's own condition and block context (made without
// gradients, as fixed inputs), and fresh leaves of the shapes each part sees inside the step.
struct PartInputs {
  Condition cond;
  BlockContext ctx;
  torch::Tensor video_tokens;  // [B, L, P, C] the video encoder's input
  torch::Tensor h;             // [B, L+1, J, C] the joint stream with the rest token
  torch::Tensor frames;        // [B, L, J, C] the joint stream's frames
  torch::Tensor video;         // [B, L, P, C] the video stream
  torch::Tensor x_t;           // [B, L, J, 3] noisy motion
  torch::Tensor t;             // [B] int64 diffusion steps
};

PartInputs part_inputs(SkelMoModel& model, const Config& config, const CostDims& d,
                       const data::ModelInputs& in) {
  const int64_t B = d.batch, L = d.frames, J = d.joints, C = config.model.dim;
  PartInputs p;
  {
    torch::NoGradGuard no_grad;
    p.cond = model->condition(in);
    p.ctx = model->context(in, p.cond, L);
    p.video_tokens = p.cond.video;
  }
  const int64_t P = p.video_tokens.size(2);
  p.h = leaf({B, L + 1, J, C});
  p.frames = leaf({B, L, J, C});
  p.video = leaf({B, L, P, C});
  p.x_t = torch::randn({B, L, J, 3});
  p.t = torch::randint(0, config.diffusion.steps, {B}, torch::kLong);
  return p;
}

using PartRun = std::function<torch::Tensor()>;

struct Part {
  std::string name;  // as cost.h names it
  PartRun run;
};

// `part` over every block, summed to one scalar so that one backward covers them all.
PartRun over_blocks(SkelMoModel& model,
                    const std::function<torch::Tensor(DenoiserBlockImpl&)>& part) {
  return [&model, part] {
    torch::Tensor sum;
    for (const auto& block : *model->blocks) {
      const auto y = part(*block->as<DenoiserBlockImpl>()).sum();
      sum = sum.defined() ? sum + y : y;
    }
    return sum;
  };
}

// The parts of cost.h that config.model has, in its order; each reads `in` and `p`, which must
// outlive the runs.
std::vector<Part> model_parts(SkelMoModel& model, const ModelConfig& config,
                              const data::ModelInputs& in, const PartInputs& p) {
  const int64_t L = p.frames.size(1);  // frames
  std::vector<Part> parts;
  parts.push_back({"embed_out", [&model, &in, &p] {
                     const auto e = model->embed(p.x_t, p.t, in, p.cond);
                     return model->out->forward(model->norm_out->forward(e.slice(1, 1)));
                   }});
  parts.push_back({"video_backbone",
                   [&model, &in] { return model->backbone_features(in.video.flatten(0, 1)); }});
  parts.push_back({"video_encoder", [&model, &in, &p] {
                     return model->video_encoder->forward(leaf(p.video_tokens.sizes()),
                                                          in.frame_mask);
                   }});
  if (config.injection.enabled)
    parts.push_back({"injection_features",
                     [&model, &in] { return model->texture_condition(in).joint_features; }});
  parts.push_back(
      {"skeletal_attention", over_blocks(model, [&model, &in, &p, L](DenoiserBlockImpl& b) {
         // A fresh context: the topology terms are learned, so they take part.
         return b.skeletal_update(p.h, model->context(in, p.cond, L));
       })});
  parts.push_back({"temporal_attention", over_blocks(model, [&p](DenoiserBlockImpl& b) {
                     return b.temporal_update(p.h, p.ctx);
                   })});
  if (config.fusion.mode == FusionMode::none) {
    parts.push_back({"s_from_x", over_blocks(model, [&p](DenoiserBlockImpl& b) {
                       return b.video_pool->forward(p.video.mean(2, true));
                     })});
  } else {
    parts.push_back({"s_from_x", over_blocks(model, [&p](DenoiserBlockImpl& b) {
                       return b.s_from_x->cross(p.frames, p.video, 2);
                     })});
    if (config.fusion.mode == FusionMode::bidirectional)
      parts.push_back({"x_from_s", over_blocks(model, [&p](DenoiserBlockImpl& b) {
                         return b.x_from_s->cross(p.video, p.frames, 2, p.ctx.joint_keys);
                       })});
  }
  if (config.injection.enabled)
    parts.push_back({"injection_attention", over_blocks(model, [&p](DenoiserBlockImpl& b) {
                       return b.injection_update(p.h, p.ctx);
                     })});
  parts.push_back({"mlp", over_blocks(model, [&p](DenoiserBlockImpl& b) {
                     auto y = b.mlp_update(p.h).sum();
                     if (!b.video_mlp.is_empty()) y = y + b.video_mlp->forward(p.video).sum();
                     return y;
                   })});
  return parts;
}

// Round-robin over the parts, keeping each part's fastest run in timings[i].seconds: other
// processes on these shared cores only ever add time, and spreading the runs keeps one busy
// moment from hitting one part.
void time_parts(const std::vector<Part>& parts, int64_t rounds, std::vector<PartTiming>& timings) {
  for (const auto& part : parts) run_once(part.run);  // warmup
  for (int64_t round = 0; round < rounds; ++round)
    for (size_t i = 0; i < parts.size(); ++i) {
      const double seconds = run_once(parts[i].run);
      auto& best = timings[i].seconds;
      best = (round == 0) ? seconds : std::min(best, seconds);
    }
}

}  // namespace

ModelBenchmark benchmark_model(const Config& config, const BenchmarkOptions& options) {
  torch::manual_seed(config.run.seed);
  SkelMoModel model(config.model);
  model->train();
  const diffusion::GaussianDiffusion diffusion(config.diffusion);
  const SyntheticBatch batch = synthetic_batch(synthetic_sizes(options.dims));

  ModelBenchmark result;
  result.parameters = count_parameters(*model).total;
  const ModelCost cost = forward_flops(*model, options.dims);
  result.step_flops = 3.0 * cost.total();
  time_steps(model, diffusion, batch, options, result);

  // Each part alone, on inputs of the shapes it sees inside the step.
  const PartInputs inputs = part_inputs(model, config, options.dims, batch.inputs);
  const std::vector<Part> parts = model_parts(model, config.model, batch.inputs, inputs);
  for (const auto& part : parts)
    result.parts.push_back({part.name, 0.0, 3.0 * cost.part(part.name)});
  time_parts(parts, options.steps, result.parts);
  return result;
}

}  // namespace skelmo::model
