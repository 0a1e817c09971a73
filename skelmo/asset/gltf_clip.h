#pragma once
// Sampling a glTF clip of an imported asset into a Motion at a chosen frame rate.
#include <string>

#include "skelmo/asset/asset.h"

namespace skelmo {

// The clip named `name_or_index` (an exact name first, then a number as an index).
int find_clip(const Asset& asset, const std::string& name_or_index);

// Resamples clip `clip` at `fps` from t = 0 to its last key: ClipInfo::frames(fps) frames.
// Node channels are evaluated on the whole node tree, so animated non-joint nodes between joints
// count too. `exact`, when given, receives the joint positions [L, J, 3] straight from the node
// tree (normalized space); they differ from FK of the motion only where the file animates a
// non-root joint's translation or scale, which a Motion does not carry.
Motion sample_clip(const Asset& asset, int clip, float fps, JointPositions* exact = nullptr);

}  // namespace skelmo
