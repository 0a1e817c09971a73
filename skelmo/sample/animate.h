#pragma once
// The sampler's motions for one driving video, shared by `skelmo sample` and `skelmo eval`:
//   sample.fit_tracks        the clip tracks read off the root search (root_search.h)
//   generate()               K motions from the model
//   IK                       each made a rotation motion with exact bone lengths (paper Sec. 5.1)
//   sample.search_candidate  each motion k is the one of three candidates that explains the
//                            video's silhouette best (the lowest root_search.h video_costs):
//                            the model's; the model's slid per frame, parallel to the image,
//                            onto the silhouette (fit::slide_to_silhouette); the root search's,
//                            the rest pose turned and moved to the silhouette. On families the
//                            model never saw, its pose is worse than the rest pose and its root
//                            misses what the search finds; on the families it knows, its pose is
//                            what explains the silhouette.
// The search runs once per video for both options; a video without a plain backdrop skips both
// (no silhouette): the tracks then follow spots, the outputs are the model's.
#include <string>
#include <vector>

#include "skelmo/ik/ik.h"
#include "skelmo/sample/generate.h"

namespace skelmo::sample {

// The video costs of one sample's candidates (image units, lower is better).
struct CandidateCosts {
  double model = 0, slid = 0, search = 0;
};

struct Animation {
  Generated generated;                // windows; positions [K] [F, J, 3] of each output, before IK
  std::vector<ik::IkResult> solved;   // [K] the output motions, exact bone lengths
  std::vector<std::string> sources;   // [K] "model", "model slid" or "root search"
  std::vector<CandidateCosts> costs;  // [K] with sample.search_candidate, else empty
  bool searched = false;  // the search ran (an option asked for it and the backdrop is plain)
  double search_seconds = 0, ik_seconds = 0;
};

// `options` from GenerateOptions::from(config), given_tracks set by the caller or left to
// sample.fit_tracks.
Animation animate(model::SkelMoModelImpl& model, const diffusion::GaussianDiffusion& diffusion,
                  const Asset& asset, const data::Sample& rest, const std::vector<cv::Mat>& frames,
                  GenerateOptions options, const Config& config, c10::Device device);

}  // namespace skelmo::sample
