#pragma once
// Posing a zoo character frame by frame: local rotations plus the root position, forward
// kinematics, and analytic leg IK (two bones in the plane of the knee's rest bend, after an
// optional coxa that swings about the vertical) that puts a foot exactly on a target, which is
// what keeps stance feet planted in gaits.
#include <vector>

#include "skelmo/zoo/character.h"

namespace skelmo::zoo {

class Pose {
 public:
  explicit Pose(const Character& character);
  std::vector<Eigen::Quaternionf> local;  // [J] absolute local rotations (rest: identity)
  Eigen::Vector3f root;                   // the root's translation

  // Global rotations and positions from `local` and `root`.
  void update();
  const Eigen::Quaternionf& global_rotation(int j) const { return rotation_[j]; }
  const Eigen::Vector3f& global_position(int j) const { return position_[j]; }
  // Sets joint j's local rotation so that its global rotation is `g`, and j's globals; needs
  // j's parent's globals current (descendants are not updated).
  void set_global_rotation(int j, const Eigen::Quaternionf& g);
  // Where joint j would be with its parent's current globals.
  Eigen::Vector3f placed(int j) const;
  const Character& character() const { return c_; }

 private:
  const Character& c_;
  std::vector<Eigen::Quaternionf> rotation_;  // [J]
  std::vector<Eigen::Vector3f> position_;     // [J]
};

// A leg as the IK sees it, with its rest-pose geometry (rest frames are world-aligned).
struct LegRig {
  const Limb* limb = nullptr;
  int coxa = -1, upper = -1, lower = -1, foot = -1;
  float l1 = 0, l2 = 0;    // upper and lower bone lengths
  Eigen::Vector3f d1, d2;  // rest bone directions
  Eigen::Vector3f bend;    // rest knee bend direction (perpendicular to hip-foot)
  Eigen::Vector3f home;    // rest world position of the foot
  Eigen::Vector3f hip;     // rest world position of the upper joint
};

std::vector<LegRig> leg_rigs(const Character& character);

// Rotates the coxa (if any) towards `target` about its parent's vertical, then the upper and
// lower bones so the foot lands on `target` (as close as the leg reaches), and gives the foot the
// global rotation `foot_rotation`. The leg's parent must have current globals.
void solve_leg(Pose& pose, const LegRig& leg, const Eigen::Vector3f& target,
               const Eigen::Quaternionf& foot_rotation);

}  // namespace skelmo::zoo
