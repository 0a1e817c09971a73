#pragma once
// Point tracks of a driving video read by fitting rather than by following spots
// (sample.fit_tracks). model::point_tracks follows the spot under each joint's framed rest place;
// on a body seen end-on most joints lie behind its nearest end, so their spots follow that end's
// surface or the backdrop, and a turn that swings the body side-on is lost (a fish's turn: the
// tracks miss its joints by more than the joints move). Turning and moving the rest mesh's root,
// per frame, to match the video's silhouette (eval::search_root through the protocol's front
// camera, the spots' heading as its prior; then sample.fit_iterations steps of eval/optimize.h's
// gradient fit, if any) moves the whole skeleton, hidden joints too; the tracks of that root
// motion are what the model reads instead.
#include <torch/torch.h>

#include <opencv2/core.hpp>
#include <vector>

#include "skelmo/asset/asset.h"
#include "skelmo/core/config.h"
#include "skelmo/render/camera.h"

namespace skelmo::sample {

// Tracks of known joint positions, as model::point_tracks gives them: cameras [F] (any size),
// positions [F, J, 3], rest [J * 3] the rest joints (normalized space) -> [F, J, 3] (row, col,
// held) in the image_size px video: each track starts at its rest joint's framed place
// (model::joint_grid_place, where point_tracks start) and moves as the joint's projection moves
// from frame 0; held while inside the frame.
torch::Tensor projected_tracks(const std::vector<render::Camera>& cameras,
                               const JointPositions& positions, const std::vector<float>& rest,
                               int image_size);

// The clip tracks of `frames` (RGB, data.image_size) for the asset (normalized space) whose rest
// joints are `rest`: its root searched (and fitted, sample.fit_iterations) against the frames
// through the protocol's front camera framed on it (render/framing.h), then projected_tracks of
// that motion. Undefined (read the video with model::point_tracks instead) when fewer than half of
// the frames have a plain backdrop (render::plain_backdrop): no mask to fit to.
torch::Tensor fitted_tracks(const Asset& asset, const std::vector<float>& rest,
                            const std::vector<cv::Mat>& frames, const Config& config);

}  // namespace skelmo::sample
