#pragma once
// Inside the motion library: a motion as functions of time (root offset, heading, tilt, the
// locals of non-leg joints, leg targets), the character's body as motions see it, and the
// planners for legged gaits (gait.cpp) and for everything else (actions.cpp).
#include <algorithm>
#include <functional>
#include <vector>

#include "skelmo/zoo/motion.h"
#include "skelmo/zoo/pose.h"
#include "skelmo/zoo/random.h"

namespace skelmo::zoo::detail {

using V3 = Eigen::Vector3f;
using Q = Eigen::Quaternionf;
constexpr float kTau = 6.2831853f;

inline Q turn(float angle, const V3& axis) {
  return Q(Eigen::AngleAxisf(angle, axis));
}
inline Q yaw_q(float a) {
  return turn(a, V3::UnitY());
}
inline float smooth(float x) {
  x = std::clamp(x, 0.0f, 1.0f);
  return x * x * (3 - 2 * x);
}
// 0 outside [a, d], rising smoothly over [a, b], 1 over [b, c], falling over [c, d].
inline float window(float x, float a, float b, float c, float d) {
  return smooth((x - a) / (b - a)) * (1.0f - smooth((x - c) / (d - c)));
}

struct Foot {
  V3 position;
  float yaw = 0;
};

// What a motion does as functions of time t (seconds): the root's offset from its rest position,
// its heading and tilt, the locals of joints other than legs, and leg targets.
struct Plan {
  std::function<V3(float)> offset = [](float) { return V3::Zero(); };
  std::function<float(float)> yaw = [](float) { return 0.0f; };
  std::function<Q(float)> tilt = [](float) { return Q::Identity(); };
  std::function<void(Pose&, float)> overlay = [](Pose&, float) {};
  std::function<Foot(size_t, float)> foot;  // empty: legs keep their locals
};

// Gait timing: cycle (s), duty factor (stance share), swing height, phase offset per leg.
struct Gait {
  float cycle = 1, duty = 0.6f, lift = 0.03f;
  std::vector<float> phase;
};

// Turns each joint of `joints` by angle(k) about `axis` (in its parent's frame) on top of its
// current local rotation; k is the index in the chain.
inline void bend_chain(Pose& pose, const std::vector<int>& joints, const V3& axis,
                       const std::function<float(int)>& angle) {
  for (size_t k = 0; k < joints.size(); ++k)
    pose.local[joints[k]] = turn(angle(int(k)), axis) * pose.local[joints[k]];
}

// The character as motions see it: legs, limbs by part, the spine below the root, the neck
// (ending with the head), and style drawn once per motion (how much the secondary parts move).
struct Body {
  Body(const Character& character, MotionKind kind, Rng& rng, int frames, float fps);
  const Character& c;
  MotionKind kind;
  Family fam;
  float D;  // clip duration in seconds
  V3 rest_root;
  std::vector<LegRig> rigs;
  float leg_len = 0;  // mean leg length (upper + lower bone)
  bool bug = false;   // insect or spider
  std::vector<const Limb*> spine_l, neck_l, head_l, arm_l, wing_l, tail_l, fin_l, tent_l;
  std::vector<int> spine, neck;
  int head = -1;
  float sway, tail_amp, breath, phase0, fold;
  // Tails sway (a wave travelling down, `rate` per second) and wings fold along the body.
  void secondary(Pose& p, float t, float rate) const;
};

// Walk, trot, gallop, crawl and turn on legs (feet planted by IK).
Plan gait_plan(const Body& b, Rng& r);
// Jump, turn without legs, slither, swim, flap and the actions on the spot.
Plan action_plan(const Body& b, Rng& r);

}  // namespace skelmo::zoo::detail
