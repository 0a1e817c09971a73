#pragma once
// The sampler's motions for one driving video, shared by `skelmo sample` and `skelmo eval`:
//   sample.searched_tracks       the clip tracks read off the root search (fit/video_search.h)
//   generate()                   K motions from the model
//   IK                           each made a rotation motion with exact bone lengths (Sec. 5.1)
//   sample.choose_by_silhouette  each motion k is the one of three candidates that explains the
//                                video's silhouette best (the lowest fit::video_costs): the
//                                model's; the model's slid per frame, parallel to the image, onto
//                                the silhouette (fit::slide_to_silhouette); the root search's,
//                                the rest pose turned and moved to the silhouette.
// The search runs once per video for every option that needs it (and for the search_offset
// representation's origin); a video without a plain backdrop skips it (no silhouette): the
// tracks then follow spots, the outputs are the model's.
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
  std::vector<CandidateCosts> costs;  // [K] with sample.choose_by_silhouette, else empty
  bool searched = false;  // the search ran (an option asked for it and the backdrop is plain)
  double search_seconds = 0, ik_seconds = 0;
};

// `options` from GenerateOptions::from(config), given_tracks set by the caller or left to
// sample.searched_tracks.
Animation animate(model::SkelMoModelImpl& model, const diffusion::GaussianDiffusion& diffusion,
                  const Asset& asset, const data::Sample& rest, const std::vector<cv::Mat>& frames,
                  GenerateOptions options, const Config& config, c10::Device device);

}  // namespace skelmo::sample
