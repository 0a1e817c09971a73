#pragma once
// The per-case optimization baseline, in the spirit of Puppeteer's animation module (paper
// Sec. 5.1, "Baselines"): per-frame local rotations and the root translation are fitted by
// gradient descent so that the skinned mesh, projected through the known video camera, follows
// the video. No learning: everything comes from the one video.
//
// Data terms, all in image units (pixels / the image's larger side):
// The mesh is represented by a fixed set of surface points drawn by area (metrics.h
// sample_surface), each skinned with its face's interpolated bind position and weights.
//  - silhouette: every projected point should land inside the video's foreground mask; the
//    distance transform of the mask's outside, sampled bilinearly at the projected points;
//  - coverage: every foreground pixel should have a projected point near it; the mean distance
//    from a fixed subsample of foreground pixels to their nearest projected point (one-way 2D
//    Chamfer), less a radius of about the points' spacing (otherwise the fit would rather spread
//    its points evenly over the silhouette than pose the mesh right);
//  - flow: OpenCV's dense Farneback optical flow between consecutive frames. For each point seen
//    at frame t (not occluded in a z-buffer of the current fit, refreshed every few iterations,
//    and projecting at least flow_margin pixels inside the frame-t mask, where the flow passes a
//    forward-backward consistency check), the change of its projection from t to t+1 should
//    equal the flow at its frame-t projection (robust Charbonnier penalty, gradients reach both
//    frames). Sparse tracked points are not used: the dense flow sampled at the points already
//    gives one correspondence per visible point.
// Regularizers: squared second differences over frames (accelerations) of the rotation offsets
// and root translations, and a squared pull of the offsets toward the rest pose. The pull decides
// what a silhouette leaves open, mostly depth: at 1e-3 a chain bending in the image plane was
// fitted tilted away from the camera by up to 0.13 of its 1 m length.
// The foreground mask, when the caller gives none, is render::foreground_mask: right for the
// flat or graded backdrops of rendered videos, not for cluttered real footage (give masks
// there). The header is torch-free; the fit runs in LibTorch on CPU.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "skelmo/asset/motion.h"
#include "skelmo/render/camera.h"

namespace skelmo::eval {

struct OptimizeOptions {
  int iterations = 300;              // Adam steps (a fixed budget)
  float root_only_fraction = 0.25f;  // share of the steps, first, that move the root only
  float learning_rate = 0.02f;       // Adam, rotation offsets (radians); cosine decay to a tenth
  float translation_learning_rate = 0.005f;  // Adam, root translation (units), same decay
  int points = 1024;                         // surface points (area-weighted) skinned in every step
  int pixels = 256;                          // foreground pixels per frame of the coverage term
  int visibility_every = 50;                 // steps between z-buffer visibility refreshes
  float silhouette = 1.0f;                   // weight of the silhouette term
  float coverage = 1.0f;                     // weight of the coverage term
  float coverage_radius = 1.0f;  // pixels: a foreground pixel this near a point costs nothing
  float coverage_band = 2.0f;    // pixels: coverage samples the rim this deep (0: all foreground)
  float flow = 1.0f;             // weight of the optical-flow term
  float flow_margin = 2.0f;      // pixels: the flow term uses points at least this far inside
  float smooth_rotation =
      0.1f;  // squared second differences over frames of the rotation offsets (radians), per joint
  float smooth_translation = 1.0f;  // the same for the root translation (units)
  float rest = 1e-2f;               // squared rotation offsets from the rest pose, per joint
  int background_threshold = 24;    // render::foreground_mask's threshold (0-255)
  uint64_t seed = 0;                // vertex and pixel subsamples
};

struct OptimizeResult {
  Motion motion;             // [L, J] rotations and [L] root translations
  JointPositions positions;  // FK of `motion` [L, J, 3]
  double seconds = 0;        // wall time of the whole fit, flow and masks included
  // The data terms after the last step (image units), for diagnostics.
  double silhouette = 0, coverage = 0, flow = 0;
};

// Fits a motion of `frames.size()` frames at `fps` to the video. `frames` [L] CV_8UC3 RGB of one
// size; `cameras` [L] or one for all, of the frames' size; `masks` [L] CV_8U (nonzero =
// foreground) or empty to estimate them. `start`: the motion the fit starts from (a model's
// output to refine), or null for the rest pose. Throws InputError for sizes that disagree, an empty
// video or a mesh without skin data.
OptimizeResult optimize_motion(const Skeleton& skeleton, const SkinnedMesh& mesh,
                               const std::vector<render::Camera>& cameras,
                               const std::vector<cv::Mat>& frames, float fps,
                               const OptimizeOptions& options = {},
                               const std::vector<cv::Mat>& masks = {},
                               const Motion* start = nullptr);

// A global search for the root alone, where a gradient fit from the rest pose falls to either
// side of a turn (a body seen end-on looks alike turned left or right until the flow or the
// outline's taper decides, and which wins depends on rounding). Per frame, the rest pose is
// turned about the vertical through its joints' centroid by each of `headings` headings and moved
// along the camera's axis by each of `depths`, slid in the image until its points' centroid meets
// the foreground's, and scored with the fit's silhouette and coverage terms (OptimizeOptions'
// weights, radius, band and threshold; flow unused); then the sequence of (heading, depth) of the
// least total cost, the scores plus a squared change between consecutive frames and a squared
// pull toward `prior` headings [L] (radians about +Y, x' = x cos + z sin; empty: none), is found
// by dynamic programming (Viterbi). The pull keeps what the silhouette leaves open (a spider
// looks alike from many headings) where the prior puts it. Frame 0 is pulled to heading 0 and
// depth 0, as the protocol's camera frames the rest pose and every zoo motion starts: a
// silhouette alone tells neither a body's front from its mirrored back nor a nearer body from a
// wider one.
// The result: the rest pose's rotations but the root's, turned and moved per frame; a start for
// optimize_motion, or a root motion in itself. Throws what optimize_motion throws.
struct RootSearchOptions {
  int headings = 36;  // evenly over the full turn
  std::vector<float> depths = {-0.3f, -0.2f, -0.1f, 0, 0.1f, 0.2f, 0.3f};  // along the view
  int points = 512;         // surface points per hypothesis
  float turn = 0.1f;        // cost per squared radian of heading change between frames
  float depth = 0.5f;       // cost per squared unit of depth change between frames
  float prior = 2e-4f;      // cost per squared radian from the prior heading, per frame
  float first_heading = 1;  // cost per squared radian of frame 0's heading (facing as the rest)
  float first_depth = 1;    // cost per squared unit of frame 0's depth (framed like the rest)
};
Motion search_root(const Skeleton& skeleton, const SkinnedMesh& mesh,
                   const std::vector<render::Camera>& cameras, const std::vector<cv::Mat>& frames,
                   float fps, const RootSearchOptions& search = {},
                   const OptimizeOptions& terms = {}, const std::vector<float>& prior = {},
                   const std::vector<cv::Mat>& masks = {});

// How well each motion [L frames] explains the video: the fit's silhouette and coverage terms of
// its skinned surface points (OptimizeOptions' points, weights, radius, band and threshold),
// averaged over the frames with foreground (image units; lower is better). `slid`: each frame's
// points first slid in the image so that their centroid meets the foreground's, as search_root
// slides its hypotheses (a cost of the shape alone, not of where it is). For choosing among
// candidate motions by the video alone. Throws what optimize_motion throws, and InputError for a
// motion of another length or skeleton.
std::vector<double> video_costs(const Skeleton& skeleton, const SkinnedMesh& mesh,
                                const std::vector<render::Camera>& cameras,
                                const std::vector<cv::Mat>& frames,
                                const std::vector<Motion>& motions,
                                const OptimizeOptions& terms = {},
                                const std::vector<cv::Mat>& masks = {}, bool slid = false);

// `motion` with its root moved per frame, parallel to the image at its surface points' mean
// depth, so that their projected centroid meets the foreground's (the slide of video_costs'
// `slid`, made a motion). Throws what video_costs throws.
Motion slide_to_silhouette(const Skeleton& skeleton, const SkinnedMesh& mesh,
                           const std::vector<render::Camera>& cameras,
                           const std::vector<cv::Mat>& frames, const Motion& motion,
                           const OptimizeOptions& terms = {},
                           const std::vector<cv::Mat>& masks = {});

}  // namespace skelmo::eval
