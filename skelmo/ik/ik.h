#pragma once
// Inverse kinematics post-processing (paper Sec. 5.1, after AnyTop's basic IK): fits per-frame
// local rotations and the root translation so that the rest-pose skeleton reaches generated
// global joint positions. Bone lengths are the rest pose's by construction (only rotations and
// the root translation change), so generated bone stretching is removed.
#include "skelmo/asset/motion.h"

namespace skelmo::ik {

struct IkOptions {
  int iterations = 150;     // sample.ik_iterations (paper: 150)
  float tolerance = 1e-5f;  // sample.ik_tolerance: stop when the mean joint error changes less
};

struct IkResult {
  Motion motion;
  JointPositions positions;  // FK of `motion` [L, J, 3]
  float mean_error = 0;      // mean distance to the targets over frames and joints
  int max_iterations = 0;    // the most iterations any frame used
};

// targets [L, J, 3] global positions of `skeleton`'s joints. Each frame starts from the previous
// frame's solution (the first from the rest pose) and every rotation update is the smallest one
// that aims the bones, so rotations stay continuous over time (no flips).
IkResult solve(const Skeleton& skeleton, const JointPositions& targets, float fps,
               const IkOptions& options = {});

}  // namespace skelmo::ik
