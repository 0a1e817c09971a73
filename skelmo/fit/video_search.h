#pragma once
// The asset's root found in the driving video by search rather than by a model (search_root,
// through the protocol's front camera framed on the asset): per frame a pose turned and moved to
// match the video's silhouette. It moves the whole skeleton, hidden joints too. Searched from the
// rest pose (search_video, the spots' heading as its prior), it serves two ways:
//  - sample.searched_tracks: the clip tracks the model reads are that root motion's
//    (searched_tracks), not point_tracks' spots: those follow the spot under each joint's framed
//    rest place, and on a body seen end-on most joints lie behind its nearest end, so their
//    spots follow that end's surface or the backdrop, and a turn that swings the body side-on is
//    lost (a fish's turn: the tracks miss its joints by more than the joints move);
//  - model.representation = search_offset: the model's motion is an offset from it
//    (searched_roots).
// Searched from the model's motion (search_start_root), its articulation explained first, it is
// sample.choose_by_silhouette's candidate (sample/animate.h), in video_costs through the same
// cameras, widened to the video's framing (search_framing).
#include <torch/torch.h>

#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "skelmo/asset/asset.h"
#include "skelmo/core/config.h"
#include "skelmo/render/camera.h"

namespace skelmo::fit {

// Tracks of known joint positions, as point_tracks gives them: cameras [F] (any size),
// positions [F, J, 3], rest [J * 3] the rest joints (normalized space) -> [F, J, 3] (row, col,
// held) in the image_size px video: each track starts at its rest joint's framed place
// (joint_grid_place, where point_tracks start) and moves as the joint's projection moves
// from frame 0; held while inside the frame.
torch::Tensor projected_tracks(const std::vector<render::Camera>& cameras,
                               const JointPositions& positions, const std::vector<float>& rest,
                               int image_size);

// The cameras the searches see `frames` (RGB, one size) through: `camera` when it is known (a
// dataset sample's, of the frames' size), else the protocol's front camera framed on the asset,
// as `skelmo sample` takes a user's video to be; one per frame. nullopt when fewer than half of
// the frames have a plain backdrop (plain_backdrop): no silhouette to match.
std::optional<std::vector<render::Camera>> search_cameras(const Asset& asset,
                                                          const std::vector<cv::Mat>& frames,
                                                          const Config& config,
                                                          const render::Camera* camera = nullptr);

struct RootSearch {
  Motion motion;                        // [F] the rest pose, its root turned and moved per frame
  std::vector<render::Camera> cameras;  // [F] search_cameras'
};

// The root of the asset's rest pose (normalized space, rest joints `rest` [J * 3]) searched
// against `frames` through search_cameras (nullopt where they are). Frame 0 faces the camera
// at a cost (RootSearchOptions::first_heading), free with sample.start_heading = search.
std::optional<RootSearch> search_video(const Asset& asset, const std::vector<float>& rest,
                                       const std::vector<cv::Mat>& frames, const Config& config,
                                       const render::Camera* camera = nullptr);

// `start` [F] (the model's motion) with its root searched against `frames` through `cameras`
// (search_cameras'), no prior: its articulation explains the silhouette first, and its root
// turns and moves only where the silhouette needs it (RootSearchOptions' root motion costs).
Motion search_start_root(const std::vector<render::Camera>& cameras, const Asset& asset,
                         const std::vector<cv::Mat>& frames, const Motion& start,
                         const Config& config);

// `cameras` with their field of view widened `framing` times (tan of the half angle; the frame
// then spans that many times the extent it did, as eval --framing renders).
std::vector<render::Camera> widened(std::vector<render::Camera> cameras, float framing);

// The video's framing, which a user's camera leaves unknown (nearer or farther than the
// protocol's, another lens, a cut whose scale is off): `cameras` (search_cameras') widened by
// 1, then sqrt(2) times more as long as the video cost falls (up to 4), `start` (the model's
// motion) and the rest pose searched through each (search_start_root, on about six frames spread
// over the clip), the one of least video cost kept. A search
// through the wrong framing turns the scale into depth and travel: views-v2's sampler at framing 2
// was 1.38x the rest pose's MPJPE through the protocol's camera, 0.79x through the true framing's
// (experiments/framing).
struct FramedCameras {
  float framing = 1;                    // the widening chosen
  std::vector<render::Camera> cameras;  // [F] `cameras` widened so
};
FramedCameras search_framing(const std::vector<render::Camera>& cameras, const Asset& asset,
                             const std::vector<cv::Mat>& frames, const Motion& start,
                             const Config& config);

// projected_tracks of the search's motion, in the data.image_size px video.
torch::Tensor searched_tracks(const RootSearch& search, const Asset& asset,
                              const std::vector<float>& rest, const Config& config);

// The search's motion as the rest pose moved per frame: [F, 3, 4], the rigid transform
// (R | t, x -> R x + t, normalized space) of the root's global from the rest's to frame l's,
// which moves every joint alike (the search turns and moves the root alone). The `search_offset`
// representation's origin (data::Sample::roots).
torch::Tensor searched_roots(const RootSearch& search, const Asset& asset);

// How well each motion [F] explains `frames` (video_costs through `cameras`, the search's
// silhouette terms); lower is better.
std::vector<double> video_costs(const std::vector<render::Camera>& cameras, const Asset& asset,
                                const std::vector<cv::Mat>& frames,
                                const std::vector<Motion>& motions, const Config& config);

}  // namespace skelmo::fit
