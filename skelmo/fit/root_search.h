#pragma once
// The root alone searched against a video's silhouette, and the video costs that choose among
// motions; the silhouette and coverage terms are the optimization's (fit/optimize.h).
#include <opencv2/core.hpp>
#include <vector>

#include "skelmo/asset/motion.h"
#include "skelmo/fit/optimize.h"
#include "skelmo/render/camera.h"

namespace skelmo::fit {

// A global search for the root alone, where a gradient fit falls to either side of a turn (a
// body seen end-on looks alike turned left or right until the flow or the outline's taper
// decides, and which wins depends on rounding). Per frame, the pose of `start` (the rest pose
// for a search from nothing, the model's motion to explain its articulation first) is turned
// about the vertical through its joints' centroid by each of `headings` headings and moved along
// the camera's axis by each of `depths`, slid in the image until its points' centroid meets the
// foreground's, and scored with the fit's silhouette and coverage terms (OptimizeOptions'
// weights, radius, band and threshold; flow unused); then the sequence of (heading, depth) of the
// least total cost is found by dynamic programming (Viterbi). The costs besides the scores:
//  - a squared change between consecutive frames;
//  - root motion costs: every frame's turn and depth away from the start's (hold_*), so that
//    the search keeps the start's root where the silhouette does not clearly need another (a
//    rest pose turned side-on explains a bird's folded wings as well as the wings do);
//  - a squared pull toward `prior` headings [L] (radians about +Y, x' = x cos + z sin; empty:
//    none), which keeps what the silhouette leaves open (a spider looks alike from many
//    headings) where the prior puts it;
//  - frame 0 pulled to heading 0 and depth 0, as the protocol's camera frames the rest pose and
//    every zoo motion starts: a silhouette alone tells neither a body's front from its mirrored
//    back nor a nearer body from a wider one.
// The result: `start` with its root turned and moved per frame; a start for optimize_motion, or
// a root motion in itself. Throws what optimize_motion throws, and InputError for a start of
// another length or skeleton.
struct RootSearchOptions {
  int headings = 36;  // evenly over the full turn
  std::vector<float> depths = {-0.3f, -0.2f, -0.1f, 0, 0.1f, 0.2f, 0.3f};  // along the view
  int points = 512;         // surface points per hypothesis
  float turn = 0.1f;        // cost per squared radian of heading change between frames
  float depth = 0.5f;       // cost per squared unit of depth change between frames
  float hold_heading = 0;   // cost per squared radian of heading away from the start's, per frame
  float hold_depth = 0;     // cost per squared unit of depth away from the start's, per frame
  float prior = 2e-4f;      // cost per squared radian from the prior heading, per frame
  float first_heading = 1;  // cost per squared radian of frame 0's heading (facing as the start)
  float first_depth = 1;    // cost per squared unit of frame 0's depth (framed like the start)
};
Motion search_root(const Skeleton& skeleton, const SkinnedMesh& mesh, const Motion& start,
                   const std::vector<render::Camera>& cameras, const std::vector<cv::Mat>& frames,
                   const RootSearchOptions& search = {}, const OptimizeOptions& terms = {},
                   const std::vector<float>& prior = {}, const std::vector<cv::Mat>& masks = {});

// How well each motion [L frames] explains the video: the fit's silhouette and coverage terms of
// its skinned surface points (OptimizeOptions' points, weights, radius, band and threshold),
// averaged over the frames with foreground (image units; lower is better). For choosing among
// candidate motions by the video alone. Throws what optimize_motion throws, and InputError for a
// motion of another length or skeleton.
std::vector<double> video_costs(const Skeleton& skeleton, const SkinnedMesh& mesh,
                                const std::vector<render::Camera>& cameras,
                                const std::vector<cv::Mat>& frames,
                                const std::vector<Motion>& motions,
                                const OptimizeOptions& terms = {},
                                const std::vector<cv::Mat>& masks = {});

}  // namespace skelmo::fit
