#pragma once
// The per-case optimization baseline, in the spirit of Puppeteer's animation module (paper
// Sec. 5.1, "Baselines"): per-frame local rotations and the root translation are fitted by
// gradient descent so that the skinned mesh, projected through the known video camera, follows
// the video. No learning: everything comes from the one video.
//
// Data terms, all in image units (pixels / the image's larger side):
// The mesh is represented by a fixed set of surface points drawn by area (metrics.h
// asset/surface.h), each skinned with its face's interpolated bind position and weights.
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
// The foreground mask, when the caller gives none, is foreground_mask: right for the
// flat or graded backdrops of rendered videos, not for cluttered real footage (give masks
// there). The header is torch-free; the fit runs in LibTorch on CPU.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "skelmo/asset/motion.h"
#include "skelmo/render/camera.h"

namespace skelmo::fit {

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
  int background_threshold = 24;    // foreground_mask's threshold (0-255)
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

}  // namespace skelmo::fit
