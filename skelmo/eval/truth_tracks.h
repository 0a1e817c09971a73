#pragma once
// A diagnostic for the model's point-track cue (model.tracks with data.clip_tracks): clip tracks
// made from a case's true motion instead of reading its video, so that the model's figures with
// them are what a perfect tracker would give it (`skelmo eval --truth-tracks MODE`). Not a
// method: the truth is not there for a user's video. torch-free header.
#include <vector>

#include "skelmo/asset/skeleton.h"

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

// The positions truth tracks follow (fit::projected_tracks makes the tracks): truth [F, J, 3]
// the case's true joints, rest [J * 3] its rest joints (both normalized space) -> [F, J, 3]. The
// yaw of a frame is the rotation about +Y that best takes the centred rest joints to the centred
// true joints (least squares in the ground plane); `off` is not a mode here.
JointPositions truth_positions(const JointPositions& truth, const std::vector<float>& rest,
                               TruthTracks mode);

}  // namespace skelmo::eval
