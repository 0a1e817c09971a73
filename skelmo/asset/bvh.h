#pragma once
// BVH export of a skeleton motion (Blender, MotionBuilder and most DCC tools import BVH), and a
// reader for the same subset (used by the tests and to check files by FK).
// BVH joints have no rest rotation: offsets are the rest-pose bone vectors in world axes, and a
// joint's channels rotate it relative to its rest orientation. Euler order ZXY, degrees.
#include <string>

#include "skelmo/asset/motion.h"

namespace skelmo {

struct BvhOptions {
  float scale = 1;  // BVH units per normalized unit (e.g. 100 for centimetres)
};

std::string bvh_text(const Skeleton& skeleton, const Motion& motion,
                     const BvhOptions& options = {});
void write_bvh(const std::string& path, const Skeleton& skeleton, const Motion& motion,
               const BvhOptions& options = {});

// Reads BVH text: joint names and parents (End Sites dropped) and global joint positions
// [L, J, 3] by forward kinematics of the channels.
struct BvhClip {
  std::vector<std::string> names;
  std::vector<int> parents;
  float fps = 0;
  JointPositions positions;
};
BvhClip read_bvh_text(const std::string& text, const std::string& where);

}  // namespace skelmo
