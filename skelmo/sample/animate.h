#pragma once
// The sampler's motions for one driving video, shared by `skelmo sample` and `skelmo eval`:
//   sample.searched_tracks       the clip tracks read off the root search (fit/video_search.h)
//   generate()                   K motions from the model
//   IK                           each made a rotation motion with exact bone lengths (Sec. 5.1)
//   sample.choose_by_silhouette  each motion k is one of three candidates, by their video costs
//                                (fit::video_costs, lower explains the silhouette better):
//                                - the model's motion;
//                                - the same with its root searched against the silhouette
//                                  (fit::search_start_root): its articulation explains the
//                                  outline first, its root turns and moves at a cost;
//                                - the root search's, the rest pose turned and moved, taken only
//                                  where it costs less than sample.rigid_advantage times the
//                                  better of the two (a whole body turning, which the model
//                                  misses; a rigidly turned rest pose fits any outline a little).
//                                Otherwise the cheaper of the first two, ties to the model.
//                                Their searches and costs see the video through the framing
//                                that explains it best (fit::search_framing).
// The rest pose's search runs once per video before the model (also for searched tracks and the
// search_offset representation's origin); a video without a plain backdrop skips every search
// (no silhouette): the tracks then follow spots, the outputs are the model's.
#include <array>
#include <string>
#include <vector>

#include "skelmo/ik/ik.h"
#include "skelmo/sample/generate.h"

namespace skelmo::sample {

// The video costs of one sample's candidates (image units, lower is better).
struct CandidateCosts {
  double model = 0, searched = 0, search = 0;
};

struct Animation {
  Generated generated;                // windows; positions [K] [F, J, 3] of each output, before IK
  std::vector<ik::IkResult> solved;   // [K] the output motions, exact bone lengths
  std::vector<std::string> sources;   // [K] "model", "model searched" or "root search"
  std::vector<CandidateCosts> costs;  // [K] with sample.choose_by_silhouette, else empty
  // [K] with costs: the three candidates' motions (model, searched, search), chosen or not
  std::vector<std::array<Motion, 3>> candidates;
  bool searched = false;  // the search ran (an option asked for it and the backdrop is plain)
  // Radians output 0's model took frame 0 to face (sample.start_heading = search: the search's
  // frame-0 heading, or 0 where the motion generated facing the camera explains the video better)
  float start_heading = 0;
  // With the candidates: how many times wider than the protocol's framing the candidates'
  // searches took the video to be (fit::search_framing)
  float framing = 1;
  double search_seconds = 0, ik_seconds = 0;
};

// `options` from GenerateOptions::from(config), given_tracks set by the caller or left to
// sample.searched_tracks.
Animation animate(model::SkelMoModelImpl& model, const diffusion::GaussianDiffusion& diffusion,
                  const Asset& asset, const data::Sample& rest, const std::vector<cv::Mat>& frames,
                  GenerateOptions options, const Config& config, c10::Device device);

}  // namespace skelmo::sample
