#pragma once
// The model's part of sampling (paper Sec. 4.4): one data::Sample of the user's asset (rest pose,
// topology, N static views, vertex projections, skin subsample; no motion), then per window of the
// driving video: collate (as in training, without augmentation), condition (the texture features
// once, the video tokens per window, both reused by every denoising step), DDIM or DDPM with
// optional classifier-free guidance, decode to global joint positions; windows are cross-faded
// into one motion per sample (windows.h).
#include <torch/torch.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "skelmo/asset/asset.h"
#include "skelmo/core/config.h"
#include "skelmo/data/sample.h"
#include "skelmo/diffusion/sampler.h"
#include "skelmo/model/denoiser.h"
#include "skelmo/sample/windows.h"

namespace skelmo::sample {

// What generate() does, from config.sample, run.seed and data.frames.
struct GenerateOptions {
  diffusion::SampleOptions diffusion;     // sampler, steps, eta, guidance
  int samples = 1;                        // K
  uint64_t seed = 0;                      // run.seed
  int window = 40;                        // L = data.frames
  int image_size = 128, view_size = 128;  // data.image_size, data.view_size
  int overlap = 20;                       // frames shared by consecutive windows
  int jpeg_quality = 90;                  // data.jpeg_quality: frames pass JPEG as in the dataset
  bool tracks_alone = false;              // sample.tracks_alone: the video's patches dropped
  bool clip_tracks = false;               // data.clip_tracks: tracks from the video's first frame
  // [F, J, 3] clip tracks to use instead of tracking the video (eval --truth-tracks, with
  // clip_tracks); undefined: tracked.
  torch::Tensor given_tracks;
  // [F, 3, 4] the root searched against the video (searched_roots), the origin of
  // model.representation = search_offset; undefined: the rest pose.
  torch::Tensor given_roots;
  static GenerateOptions from(const Config& config);
};

// The asset as the model sees it, in normalized space: data::add_rest with the config's sizes
// (data.views, view_size, vertex_samples; the vertex subsample drawn from run.seed).
data::Sample rest_sample(const Asset& asset, const Config& config);

struct Generated {
  std::vector<Window> windows;
  std::vector<JointPositions> positions;  // [K] global joint positions [F, J, 3], normalized space
  double condition_seconds = 0;           // collate + texture features, injection mask, parents
  double sampling_seconds = 0;  // the windows (their video tokens and denoising loops), wall
};

// Samples K motions for `frames` (RGB, data.image_size, data.fps), each the mean of A draws
// (draws k * A .. k * A + A - 1). The initial noise of draw d is one tensor over the whole video
// [F, J, 3] drawn from (run.seed, d); each window takes its slice, so overlapping windows start
// from the same noise on the frames they share. Stochastic steps (DDPM, DDIM with eta > 0) draw
// from (run.seed, window). The same inputs and seed give the same motions. `model` must be on
// `device`, in eval mode.
Generated generate(model::SkelMoModelImpl& model, const diffusion::GaussianDiffusion& diffusion,
                   const data::Sample& rest, const std::vector<cv::Mat>& frames,
                   const GenerateOptions& options, c10::Device device);

}  // namespace skelmo::sample
