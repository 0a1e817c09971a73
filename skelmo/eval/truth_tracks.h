#pragma once
// A diagnostic for the model's point-track cue (model.tracks with data.clip_tracks): clip tracks
// made from a case's true motion instead of tracking its video, so that the model's figures with
// them are what a perfect tracker would give it (`skelmo eval --truth-tracks MODE`). Not a
// method: the truth is not there for a user's video. torch-free header.
#include <vector>

#include "skelmo/render/video.h"

namespace skelmo::eval {

enum class TruthTracks {
  off,
  joints,  // each joint's true projection
  rigid,   // the rest pose turned by the truth's yaw and moved with its centroid, per frame
  turn,    // the same, the centroid held where it is at frame 0
  travel,  // the same, not turned
};

// "off", "joints", "rigid", "turn", "travel".
const char* to_string(TruthTracks mode);

// video: the case's rendered video (its cameras and true joints, normalized space), rest [J * 3]
// the rest joints (normalized space) -> [F, J, 3] as model::point_tracks gives them: each track
// starts where point_tracks start it, at its rest joint's place framed in the image_size px front
// view (model::joint_grid_place), and moves as the chosen positions' projection moves from frame
// 0; held (1) while inside the frame. The yaw of a frame is the rotation about +Y that best takes
// the centred rest joints to the centred true joints (least squares in the ground plane).
std::vector<float> truth_tracks(const render::Video& video, const std::vector<float>& rest,
                                int image_size, TruthTracks mode);

}  // namespace skelmo::eval
