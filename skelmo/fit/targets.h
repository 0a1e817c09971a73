#pragma once
// What a video gives the fit (fit/optimize.h), precomputed once per video: the foreground's
// distance field, pixels and centroid, and the trusted optical flow; and the silhouette and
// coverage terms that score projected surface points against them.
#include <torch/torch.h>

#include <opencv2/core.hpp>
#include <vector>

#include "skelmo/fit/rig.h"

namespace skelmo::fit {

struct Targets {
  torch::Tensor outside;     // [L, 1, H, W] distance to the foreground, image units
  torch::Tensor pixels;      // [L, P, 2] foreground pixel centres, pixels
  torch::Tensor has_pixels;  // [L] 1 where the frame has foreground
  torch::Tensor centroid;    // [L, 2] the foreground's centroid (x, y), pixels; 0 without any
  torch::Tensor flow;        // [L-1, 2, H, W] Farneback flow t -> t+1, pixels
  // [L-1, 1, H, W] 1 where the flow is used: foreground at least flow_margin inside the outline
  // and passing the forward-backward check.
  torch::Tensor trusted;
};

// Throws InputError for a skeleton, mesh, cameras, frames, fps or masks that the fit cannot use.
void check_inputs(const Skeleton& skeleton, const SkinnedMesh& mesh,
                  const std::vector<render::Camera>& cameras, const std::vector<cv::Mat>& frames,
                  float fps, const std::vector<cv::Mat>& masks);

// `frames` [L] RGB, `given_masks` [L] CV_8U or empty (render's foreground_mask then); the flow
// only where o.flow > 0.
Targets make_targets(const std::vector<cv::Mat>& frames, const std::vector<cv::Mat>& given_masks,
                     const Rig& rig, const OptimizeOptions& o);

// The fit's silhouette and coverage terms per frame and hypothesis [L, N] of N point sets per
// frame, projected `px` [L, N, S, 2] pixels; 0 on frames without foreground.
torch::Tensor data_terms(const Rig& rig, const Targets& targets, const OptimizeOptions& o,
                         const torch::Tensor& px);

// Per frame and point set of projected points [L, N, S, 2], the image shift [L, N, 2] that moves
// the points' centroid onto the foreground's (0 on frames without foreground).
torch::Tensor centroid_shift(const Targets& targets, const torch::Tensor& px);

}  // namespace skelmo::fit
