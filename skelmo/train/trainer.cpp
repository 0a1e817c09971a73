#include "skelmo/train/trainer.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"
#include "skelmo/core/progress.h"
#include "skelmo/core/stopwatch.h"
#include "skelmo/diffusion/gaussian.h"
#include "skelmo/train/checkpoint.h"
#include "skelmo/train/draws.h"
#include "skelmo/train/ema.h"
#include "skelmo/train/interrupt.h"
#include "skelmo/train/metrics.h"
#include "skelmo/train/schedule.h"

namespace skelmo::train {
namespace {

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

// What one step reports.
struct StepFigures {
  double loss = 0, grad_norm = 0;
  bool stop = false;
};

// Figures averaged over the steps since the last metrics line.
struct Window {
  double loss = 0, grad_norm = 0, seconds = 0, data_seconds = 0;
  int64_t steps = 0;
};

}  // namespace

struct Trainer::Impl {
  Config config;
  Distributed& dist;
  std::string run_dir;
  c10::Device device;
  std::unique_ptr<BatchSource> source;
  ValidationSet validation;
  diffusion::GaussianDiffusion diffusion;
  model::SkelMoModel model{nullptr}, ema{nullptr};
  std::vector<torch::Tensor> trainable;
  std::unique_ptr<torch::optim::AdamW> optimizer;
  TrainState state;
  std::unique_ptr<MetricsLog> metrics;
  std::string last_checkpoint;
  int64_t last_checkpoint_step = -1;
  std::shared_ptr<spdlog::logger> logger = log::get("train");

  Impl(const Config& c, std::unique_ptr<BatchSource> s, ValidationSet v, Distributed& d,
       std::string dir)
      : config(c),
        dist(d),
        run_dir(std::move(dir)),
        device(d.device()),
        source(std::move(s)),
        validation(std::move(v)),
        diffusion(c.diffusion) {
    torch::manual_seed(uint64_t(config.run.seed));  // the same initial weights on every rank
    model = model::SkelMoModel(config.model);
    model->to(device);
    model->train();
    broadcast_weights();
    if (config.train.ema_decay > 0.0) {
      ema = model::SkelMoModel(config.model);
      ema->to(device);
      copy_weights(*ema, *model);
      ema->eval();
    }
    for (const auto& p : model->parameters())
      if (p.requires_grad()) trainable.push_back(p);
    optimizer = std::make_unique<torch::optim::AdamW>(
        trainable, torch::optim::AdamWOptions(config.train.lr)
                       .betas({config.train.beta1, config.train.beta2})
                       .weight_decay(config.train.weight_decay));
    state.world_size = dist.world_size();
    state.data = source->state();
    if (writes()) {
      create_directories_or_throw(checkpoint_dir(run_dir), "checkpoint folder");
      metrics = std::make_unique<MetricsLog>(run_dir + "/metrics.jsonl");
    }
  }

  bool writes() const { return dist.is_main() && !run_dir.empty(); }
  model::SkelMoModel& eval_model() { return ema ? ema : model; }

  // One flat tensor of all parameters and buffers, broadcast from rank 0 and copied back.
  void broadcast_weights() {
    if (dist.world_size() == 1) return;
    torch::NoGradGuard no_grad;
    std::vector<torch::Tensor> tensors = model->parameters();
    for (const auto& b : model->buffers())
      if (b.is_floating_point()) tensors.push_back(b);
    std::vector<torch::Tensor> flat_parts;
    for (const auto& t : tensors) flat_parts.push_back(t.reshape(-1).to(torch::kFloat));
    auto flat = torch::cat(flat_parts);
    dist.broadcast(flat, 0, "the initial weights");
    int64_t offset = 0;
    for (auto& t : tensors) {
      t.copy_(flat.slice(0, offset, offset + t.numel()).view_as(t));
      offset += t.numel();
    }
  }

  StepFigures train_step(const data::Batch& batch, int64_t step, bool stop_here) {
    const int64_t s = step + 1;  // the step being taken, 1-based, in messages
    for (auto& p : trainable) p.mutable_grad() = torch::Tensor();
    const auto in = map_inputs(batch.inputs, [&](const torch::Tensor& x) { return x.to(device); });
    const auto motion = batch.motion.to(device);
    // Dropout draws from torch's generator: seeded per step and rank, so resuming repeats them.
    torch::manual_seed(
        mix_seed(mix_seed(uint64_t(config.run.seed), uint64_t(step)), uint64_t(dist.rank()) + 1));
    const auto draws = draw_per_sample(batch.infos, uint64_t(config.run.seed), step, motion.size(1),
                                       batch.inputs.joint_mask, config.diffusion, true);
    const auto cond = model->condition(in);
    const diffusion::DenoiseFn denoise = [&](const torch::Tensor& x, const torch::Tensor& t,
                                             const torch::Tensor& drop) {
      return model->forward(x, t, in, cond, drop);
    };
    const auto mask = model::SkelMoModelImpl::motion_mask(in);
    const auto x0 = model->encode_motion(motion, cond);
    const auto loss = diffusion.loss(denoise, x0, mask, draws.t.to(device), draws.noise.to(device),
                                     draws.drop.defined() ? draws.drop.to(device) : draws.drop);
    // masked_mse averages over this rank's real entries; the global batch's loss averages over
    // all of them: weight by this rank's share and sum the gradients over ranks.
    const double count = mask.sum().item<double>() * double(x0.size(-1));
    auto shared =
        torch::tensor({count, loss.item<double>() * count, stop_here ? 1.0 : 0.0}, torch::kDouble);
    dist.all_reduce_sum(shared, "the loss at step " + std::to_string(s));
    const double total = shared[0].item<double>();
    StepFigures figures;
    figures.loss = shared[1].item<double>() / std::max(total, 1.0);
    figures.stop = shared[2].item<double>() > 0;
    if (!std::isfinite(figures.loss)) fail("the training loss", figures.loss, s);
    (loss * (count / std::max(total, 1.0))).backward();

    std::vector<torch::Tensor> grads;
    for (auto& p : trainable) {
      if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
      grads.push_back(p.grad().reshape(-1));
    }
    auto flat = torch::cat(grads);
    dist.all_reduce_sum(flat, "the gradients at step " + std::to_string(s));
    figures.grad_norm = flat.norm().item<double>();
    if (!std::isfinite(figures.grad_norm)) fail("the gradient norm", figures.grad_norm, s);
    if (config.train.grad_clip > 0.0 && figures.grad_norm > config.train.grad_clip)
      flat.mul_(config.train.grad_clip / (figures.grad_norm + 1e-6));
    int64_t offset = 0;
    for (auto& p : trainable) {
      p.mutable_grad().copy_(flat.slice(0, offset, offset + p.numel()).view_as(p));
      offset += p.numel();
    }

    const double lr = learning_rate(config.train, step);
    for (auto& group : optimizer->param_groups())
      static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
    optimizer->step();
    if (ema) ema_update(*ema, *model, ema_decay(config.train, step));
    return figures;
  }

  // The whole training state of a checkpoint: weights, EMA, optimizer, RNG, step, data position.
  void load(const std::string& path) {
    CheckpointFile file(path);
    file.load_model(*model, false);
    model->to(device);
    if (ema) {
      if (file.has_ema())
        file.load_model(*ema, true);
      else
        copy_weights(*ema, *model);
      ema->to(device);
    }
    file.load_optimizer(*optimizer);
    file.restore_rng();
    const int world = state.world_size;
    state = file.state();
    state.world_size = world;
    source->restore(state.data);
    last_checkpoint = path;
    last_checkpoint_step = state.step;
    if (writes()) metrics = std::make_unique<MetricsLog>(run_dir + "/metrics.jsonl", state.step);
  }

  [[noreturn]] void fail(const std::string& what, double value, int64_t step) {
    std::string message = "train: " + what + " (" + to_string(config.diffusion.objective) + ", " +
                          to_string(config.diffusion.prediction) + " prediction) is " +
                          number(value) + " at step " + std::to_string(step) + "; stopped";
    if (writes())
      message += last_checkpoint.empty()
                     ? " before any checkpoint was written"
                     : "; the last good checkpoint is " + last_checkpoint + " (step " +
                           std::to_string(last_checkpoint_step) + ", kept as it was)";
    message += ". Lower train.lr or raise train.warmup_steps, or check the data";
    throw Error(message);
  }

  void save(const std::string& path) {
    const CheckpointContents contents{&config, &state, model.get(), ema ? ema.get() : nullptr,
                                      optimizer.get()};
    save_checkpoint(path, contents);
  }

  void checkpoint() {
    if (!writes()) return;
    last_checkpoint = step_checkpoint_path(run_dir, state.step);
    last_checkpoint_step = state.step;
    save(last_checkpoint);
    prune_checkpoints(run_dir, config.train.keep_checkpoints);
  }

  ValidationResult validate_now() {
    auto result = validate(*eval_model(), diffusion, validation, config, dist, device);
    if (!std::isfinite(result.loss)) fail("the validation loss", result.loss, state.step);
    if (writes()) {
      metrics->append(result.to_json(state.step));
      draw_curves(run_dir + "/curves.png", metrics->lines());
    }
    std::string by;
    for (const auto& [reason, g] : result.by_reason) {
      by += " " + reason + " " + number(g.mpjpe) + "/" + number(g.rest);
      if (g.tracks_alone) by += "/" + number(*g.tracks_alone);
      if (g.origin) by += "/" + number(*g.origin);
    }
    logger->info(
        "step {} val loss {} MPJPE {} (rest pose {}, swapped video {}); by split "
        "(model/rest{}{}):{}",
        state.step, number(result.loss), number(result.all.mpjpe), number(result.all.rest),
        number(result.all.swapped), result.all.tracks_alone ? "/tracks alone" : "",
        result.all.origin ? "/searched root" : "", by);
    return result;
  }
};

Trainer::Trainer(const Config& config, std::unique_ptr<BatchSource> source,
                 ValidationSet validation, Distributed& dist, std::string run_dir)
    : impl_(std::make_unique<Impl>(config, std::move(source), std::move(validation), dist,
                                   std::move(run_dir))) {}

Trainer::~Trainer() = default;

int64_t Trainer::step() const {
  return impl_->state.step;
}

model::SkelMoModel& Trainer::model() {
  return impl_->model;
}

model::SkelMoModel& Trainer::ema_model() {
  return impl_->eval_model();
}

void Trainer::resume(const std::string& path) {
  impl_->load(path);
  impl_->logger->info("resumed from {} at step {}", path, impl_->state.step);
}

void Trainer::start_from(const std::string& path) {
  auto& m = *impl_;
  m.load(path);
  m.state.best_mpjpe = std::numeric_limits<double>::infinity();
  m.state.best_step = -1;
  m.logger->info("a new run from {} at step {}", path, m.state.step);
}

void Trainer::start_from_weights(const std::string& path) {
  auto& m = *impl_;
  CheckpointFile file(path);
  const auto missing = file.load_matching(*m.model);
  m.model->to(m.device);
  if (m.ema) {
    copy_weights(*m.ema, *m.model);
    m.ema->to(m.device);
  }
  std::string names;
  for (const auto& name : missing) names += (names.empty() ? ": " : ", ") + name;
  m.logger->info(
      "weights from {} (step {}); {} parameter(s) it lacks start at their "
      "initialization{}",
      path, file.state().step, missing.size(), names);
}

TrainResult Trainer::run(const StopFn& stop) {
  auto& m = *impl_;
  const auto& train = m.config.train;
  const StopFn should_stop = stop ? stop : [](int64_t) { return interrupt_requested(); };
  TrainResult result;
  const int64_t start = m.state.step;
  if (start >= train.steps) {
    m.logger->info("already at step {} of train.steps {}: nothing to train", start, train.steps);
    result.step = start;
    result.checkpoint = m.last_checkpoint;
    result.best_mpjpe = m.state.best_mpjpe;
    result.best_step = m.state.best_step;
    return result;
  }
  const auto [b0, b1] = rank_slice(train.batch_size, m.dist.rank(), m.dist.world_size());
  m.logger->info("training steps {}..{} on {}: {} parameters, batch {} ({} on this rank of {})",
                 start + 1, train.steps, m.device.str(), model::count_parameters(*m.model).total,
                 train.batch_size, b1 - b0, m.dist.world_size());
  std::unique_ptr<Progress> progress;
  if (m.dist.is_main()) progress = std::make_unique<Progress>("train", train.steps - start);
  Window window;
  double since_validation = 0;
  while (m.state.step < train.steps) {
    const int64_t step = m.state.step;
    const auto t0 = Clock::now();
    const data::Batch batch = m.source->next();
    const double data_seconds = seconds_since(t0);
    const StepFigures f = m.train_step(batch, step, should_stop(step + 1));
    m.state.step = step + 1;
    m.state.data = m.source->state();
    if (m.state.data.contains("epoch")) m.state.epoch = m.state.data["epoch"].get<int64_t>();
    const double seconds = seconds_since(t0);
    result.train_seconds += seconds;
    m.state.train_seconds += seconds;
    since_validation += seconds;
    window.loss += f.loss, window.grad_norm += f.grad_norm, window.seconds += seconds;
    window.data_seconds += data_seconds;
    window.steps += 1;
    const int64_t s = m.state.step;
    if (m.writes() && (s % train.log_every == 0 || s == train.steps || f.stop)) {
      const double n = double(window.steps);
      m.metrics->append({{"step", s},
                         {"lr", learning_rate(train, step)},
                         {"loss", window.loss / n},
                         {"grad_norm", window.grad_norm / n},
                         {"steps_per_s", n / std::max(window.seconds, 1e-9)},
                         {"data_wait_s", window.data_seconds / n},
                         {"epoch", m.state.epoch},
                         {"train_seconds", m.state.train_seconds}});
      window = Window();
    }
    if (progress) progress->advance();
    if (f.stop) {
      m.checkpoint();
      result.interrupted = true;
      m.logger->warn("stopped at step {}{}", s,
                     m.writes() ? "; checkpoint " + m.last_checkpoint : std::string());
      break;
    }
    bool improved = false;
    if (s % train.val_every == 0 || s == train.steps) {
      auto v = m.validate_now();
      result.validation_seconds += v.seconds;
      // Seconds-long validations only: a tiny run's 0.05 s are not worth a warning.
      if (v.seconds > 2.0 && v.seconds > 0.1 * since_validation && s < train.steps)
        m.logger->warn(
            "validation took {:.1f} s, {:.0f}% of the {:.1f} s trained since the last one; "
            "lower train.val_samples or train.val_steps, or raise train.val_every",
            v.seconds, 100.0 * v.seconds / std::max(since_validation, 1e-9), since_validation);
      since_validation = 0;
      if (v.all.mpjpe < m.state.best_mpjpe) {
        m.state.best_mpjpe = v.all.mpjpe;
        m.state.best_step = s;
        improved = true;
      }
      result.last_validation = v;
    }
    if (s % train.checkpoint_every == 0 || s == train.steps) m.checkpoint();
    if (improved && m.writes()) m.save(best_checkpoint_path(m.run_dir));
  }
  if (progress) progress->finish();
  result.step = m.state.step;
  result.checkpoint = m.last_checkpoint;
  result.best_mpjpe = m.state.best_mpjpe;
  result.best_step = m.state.best_step;
  return result;
}

}  // namespace skelmo::train
