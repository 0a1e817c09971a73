#include "skelmo/sample/generate.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

#include "skelmo/core/error.h"
#include "skelmo/core/progress.h"
#include "skelmo/core/stopwatch.h"
#include "skelmo/data/batch.h"
#include "skelmo/train/draws.h"
#include "skelmo/train/source.h"

namespace skelmo::sample {
namespace {

// [1, ...] -> [K, ...] (a copy, so every later op sees an ordinary tensor); undefined stays so.
torch::Tensor repeat_batch(const torch::Tensor& x, int64_t K) {
  if (!x.defined() || K == 1) return x;
  std::vector<int64_t> repeats(size_t(x.dim()), 1);
  repeats[0] = K;
  return x.repeat(repeats);
}

}  // namespace

GenerateOptions GenerateOptions::from(const Config& config) {
  GenerateOptions o;
  o.diffusion.sampler = config.sample.sampler;
  o.diffusion.steps = config.sample.steps;
  o.diffusion.eta = config.sample.eta;
  o.diffusion.guidance = config.sample.guidance;
  o.samples = int(config.sample.samples);
  o.seed = uint64_t(config.run.seed);
  o.window = int(config.data.frames);
  o.image_size = int(config.data.image_size);
  o.view_size = int(config.data.view_size);
  o.overlap = overlap_frames(o.window, config.sample.window_overlap);
  o.jpeg_quality = int(config.data.jpeg_quality);
  o.tracks_alone = config.sample.tracks_alone;
  o.clip_tracks = config.data.clip_tracks;
  return o;
}

data::Sample rest_sample(const Asset& asset, const Config& config) {
  data::Sample sample;
  sample.info.id = asset.path;
  sample.info.category = "asset";
  sample.info.source = asset.path;
  sample.info.joints = asset.skeleton.num_joints();
  sample.fps = float(config.data.fps);
  data::RestOptions rest;
  rest.views = int(config.data.views);
  rest.view_size = int(config.data.view_size);
  rest.vertex_samples = int(config.data.vertex_samples);
  rest.jpeg_quality = int(config.data.jpeg_quality);
  data::add_rest(sample, asset.skeleton, asset.mesh, rest,
                 train::mix_seed(uint64_t(config.run.seed), train::hash_text("vertices")));
  return sample;
}

namespace {

// Noise over the whole video per sample [K, max(F, L), J, 3], seeded per sample; padded to L when
// the video is shorter.
torch::Tensor video_noise(const GenerateOptions& options, int64_t K, int64_t timeline, int J) {
  auto noise = torch::empty({K, timeline, J, 3});
  for (int64_t k = 0; k < K; ++k) {
    auto gen = at::detail::createCPUGenerator(
        train::mix_seed(options.seed, train::hash_text("noise") + uint64_t(k)));
    noise[k].copy_(torch::randn({timeline, J, 3}, gen, torch::kFloat));
  }
  return noise;
}

// The rest sample with the whole video (and the given roots), and the video's clip tracks
// [F, J, 3] (given, or tracked once; undefined without data.clip_tracks): each window takes its
// rows, as collate would give them.
struct WholeVideo {
  data::Sample sample;
  torch::Tensor tracks;
};

WholeVideo whole_video(const data::Sample& rest, const std::vector<cv::Mat>& frames,
                       const GenerateOptions& options) {
  const int F = int(frames.size()), J = rest.num_joints();
  WholeVideo v{rest, {}};
  data::add_video(v.sample, frames, options.jpeg_quality);
  v.tracks = !options.clip_tracks             ? torch::Tensor()
             : options.given_tracks.defined() ? options.given_tracks
                                              : data::video_tracks(v.sample, options.image_size);
  TORCH_CHECK(
      !v.tracks.defined() || v.tracks.sizes() == torch::IntArrayRef({int64_t(F), int64_t(J), 3}),
      "generate: clip tracks ", v.tracks.sizes(), " must be [", F, ", ", J, ", 3]");
  TORCH_CHECK(!options.given_roots.defined() ||
                  options.given_roots.sizes() == torch::IntArrayRef({int64_t(F), 3, 4}),
              "generate: roots ", options.given_roots.sizes(), " must be [", F, ", 3, 4]");
  if (options.given_roots.defined()) {
    const auto roots = options.given_roots.to(torch::kFloat).contiguous();
    v.sample.roots.assign(roots.data_ptr<float>(), roots.data_ptr<float>() + roots.numel());
  }
  return v;
}

// Window w's inputs, repeated for the K samples on `device`: collated from the frames up to the
// window's end, as the trainer's windows are from their clips.
data::ModelInputs window_inputs(const WholeVideo& video, const Window& win, size_t w, int64_t K,
                                const GenerateOptions& options, c10::Device device) {
  const int J = video.sample.num_joints(), L = options.window;
  data::BatchOptions batch_options;  // as BatchOptions::from(config.data): no augmentation
  batch_options.frames = L;
  batch_options.image_size = options.image_size;
  batch_options.view_size = options.view_size;
  batch_options.window_start = win.start;
  data::Sample s = video.sample;
  s.info.id += " window " + std::to_string(w);
  s.video.resize(size_t(win.start + win.frames));
  s.positions.assign(s.video.size() * J * 3, 0.0f);  // no motion: collate wants the shape
  if (!s.roots.empty()) s.roots.resize(s.video.size() * 12);
  data::Batch batch = data::collate({std::move(s)}, batch_options, {options.seed + w});
  if (video.tracks.defined()) {
    batch.inputs.tracks = torch::zeros({1, L, J, 3});
    batch.inputs.tracks[0]
        .slice(0, 0, win.frames)
        .copy_(video.tracks.slice(0, win.start, win.start + win.frames));
  }
  return train::map_inputs(batch.inputs,
                           [&](const torch::Tensor& x) { return repeat_batch(x, K).to(device); });
}

// Window w denoised: its K motions [window frames, J, 3] each, global positions. `condition`
// holds the texture features (and is the window's afterwards).
std::vector<JointPositions> sample_window(model::SkelMoModelImpl& model,
                                          const diffusion::GaussianDiffusion& diffusion,
                                          const WholeVideo& video, const torch::Tensor& noise,
                                          const Window& win, size_t w, model::Condition& condition,
                                          const GenerateOptions& options, c10::Device device) {
  const int J = video.sample.num_joints(), L = options.window;
  const int64_t K = options.samples;
  const data::ModelInputs in = window_inputs(video, win, w, K, options, device);
  model.window_condition(in, condition);
  const diffusion::DenoiseFn denoise = [&](const torch::Tensor& x, const torch::Tensor& t,
                                           const torch::Tensor& drop) {
    if (!options.tracks_alone) return model.forward(x, t, in, condition, drop);
    // sample.tracks_alone: the patches go wherever guidance keeps the video.
    const auto kept = drop.defined() ? drop.to(torch::kBool).logical_not()
                                     : torch::ones({x.size(0)}, t.options().dtype(torch::kBool));
    const auto code =
        kept.to(torch::kLong) * (model::kDropPatches - model::kDropVideo) + model::kDropVideo;
    return model.forward(x, t, in, condition, code);
  };
  torch::Tensor x_T = torch::zeros({K, L, J, 3});
  x_T.slice(1, 0, win.frames).copy_(noise.slice(1, win.start, win.start + win.frames));
  const uint64_t seed = train::mix_seed(options.seed, train::hash_text("window") + w);
  at::Generator generator;
  if (device.is_cpu()) {
    generator = at::detail::createCPUGenerator(seed);
  } else {
    torch::manual_seed(seed);
  }
  const auto x0 =
      diffusion::sample(diffusion, denoise, x_T.to(device), model::SkelMoModelImpl::motion_mask(in),
                        options.diffusion, generator);
  const auto global = model.decode_motion(x0, condition).to(torch::kCPU).contiguous();
  std::vector<JointPositions> out;
  for (int64_t k = 0; k < K; ++k) {
    JointPositions p;
    p.frames = win.frames;
    p.joints = J;
    const auto part = global[k].slice(0, 0, win.frames).contiguous();
    p.xyz.assign(part.data_ptr<float>(), part.data_ptr<float>() + part.numel());
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace

Generated generate(model::SkelMoModelImpl& model, const diffusion::GaussianDiffusion& diffusion,
                   const data::Sample& rest, const std::vector<cv::Mat>& frames,
                   const GenerateOptions& options, c10::Device device) {
  if (frames.empty()) throw InputError("sample: the driving video has no frames");
  torch::NoGradGuard no_grad;
  const int F = int(frames.size()), J = rest.num_joints(), L = options.window;
  const int64_t K = options.samples;
  Generated out;
  out.windows = plan_windows(F, L, options.overlap);
  const size_t W = out.windows.size();
  const torch::Tensor noise = video_noise(options, K, std::max(F, L), J);
  const WholeVideo video = whole_video(rest, frames, options);
  // The texture features, injection mask and parents hold for every window.
  auto start = Clock::now();
  const model::Condition texture =
      model.character_condition(window_inputs(video, out.windows[0], 0, K, options, device));
  out.condition_seconds = seconds_since(start);

  // Windows are independent given the video: on the CPU each worker thread denoises whole
  // windows on one core, which uses the cores better than one window at a time on all of them
  // (the denoiser's ops are too small to split well: on the demo clip 1.29 s of sampling with 2
  // workers against 2.49-2.53 s with 2 threads, experiments/benchmark-speed/LOG.md). Each
  // window's noise and generator are its own, so the motions do not depend on the workers.
  const int threads = at::get_num_threads();
  const size_t workers = device.is_cpu() ? std::clamp<size_t>(size_t(threads), 1, W) : 1;
  std::vector<std::vector<JointPositions>> windows(W);
  std::atomic<size_t> next{0};
  std::mutex progress_lock;
  Progress progress("sample", int64_t(W));
  std::exception_ptr failed;  // the first worker's error, under progress_lock
  std::atomic<bool> stop{false};
  const auto work = [&](bool own_thread) {
    torch::NoGradGuard worker_no_grad;       // grad mode is per thread
    if (own_thread) at::set_num_threads(1);  // this thread's ops: one core each
    model::Condition condition = texture;
    try {
      for (size_t w = next++; w < W && !stop; w = next++) {
        windows[w] = sample_window(model, diffusion, video, noise, out.windows[w], w, condition,
                                   options, device);
        const std::lock_guard<std::mutex> lock(progress_lock);
        progress.advance();
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(progress_lock);
      if (!failed) failed = std::current_exception();
      stop = true;
    }
  };
  start = Clock::now();
  if (workers == 1) {
    work(false);
  } else {
    std::vector<std::thread> pool;
    for (size_t i = 0; i < workers; ++i) pool.emplace_back(work, true);
    for (std::thread& t : pool) t.join();
    at::set_num_threads(threads);  // also torch's thread pool, which the workers set to one
  }
  if (failed) std::rethrow_exception(failed);
  out.sampling_seconds = seconds_since(start);
  progress.finish();
  std::vector<std::vector<JointPositions>> parts(static_cast<size_t>(K));
  for (size_t w = 0; w < W; ++w)
    for (int64_t k = 0; k < K; ++k) parts[size_t(k)].push_back(std::move(windows[w][size_t(k)]));
  for (int64_t k = 0; k < K; ++k)
    out.positions.push_back(blend_windows(out.windows, parts[size_t(k)], F));
  return out;
}

}  // namespace skelmo::sample
