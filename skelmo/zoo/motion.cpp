#include "skelmo/zoo/motion.h"

#include <algorithm>
#include <cmath>

#include "skelmo/core/error.h"
#include "skelmo/zoo/plan.h"

namespace skelmo::zoo {

using namespace detail;

const std::vector<MotionKind>& motions_for(Family family) {
  using M = MotionKind;
  static const std::vector<M> biped{M::walk, M::trot,        M::jump, M::turn,
                                    M::wave, M::look_around, M::idle, M::strike};
  static const std::vector<M> fantastical{M::walk, M::trot,        M::flap, M::jump,  M::turn,
                                          M::wave, M::look_around, M::idle, M::strike};
  static const std::vector<M> quadruped{M::walk, M::trot,        M::gallop, M::jump,
                                        M::turn, M::look_around, M::idle,   M::strike};
  static const std::vector<M> bird{M::walk,        M::flap, M::jump,  M::turn,
                                   M::look_around, M::idle, M::strike};
  static const std::vector<M> bug{M::walk, M::crawl, M::turn, M::look_around, M::idle, M::strike};
  static const std::vector<M> snake{M::slither, M::turn, M::look_around, M::idle, M::strike};
  static const std::vector<M> fish{M::swim, M::turn, M::idle, M::strike};
  static const std::vector<M> tentacled{M::swim, M::wave, M::turn, M::idle, M::strike};
  switch (family) {
    case Family::humanoid:
    case Family::stylized:
      return biped;
    case Family::fantastical:
      return fantastical;
    case Family::quadruped:
      return quadruped;
    case Family::bird:
      return bird;
    case Family::insect:
    case Family::spider:
      return bug;
    case Family::snake:
      return snake;
    case Family::fish:
      return fish;
    case Family::tentacled:
      return tentacled;
  }
  return snake;
}

bool is_legged_gait(MotionKind kind) {
  return kind == MotionKind::walk || kind == MotionKind::trot || kind == MotionKind::gallop ||
         kind == MotionKind::crawl || kind == MotionKind::turn;
}
Motion make_motion(const Character& c, MotionKind kind, uint64_t seed, int frames, float fps) {
  const auto& kinds = motions_for(c.family);
  if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
    throw InputError("zoo: motion '" + to_string(kind) + "' is not in the library of family '" +
                     to_string(c.family) + "'");
  if (frames < 1 || !(fps > 0))
    throw InputError("zoo: motion needs frames >= 1 and fps > 0 (got " + std::to_string(frames) +
                     ", " + std::to_string(fps) + ")");
  Rng r(mix_seed(seed, 1000 + uint64_t(kind)));
  const Body b(c, kind, r, frames, fps);
  const Plan plan = is_legged_gait(kind) && !b.rigs.empty() ? gait_plan(b, r) : action_plan(b, r);

  // Frames: root, overlay, then the legs by IK.
  Motion m = Motion::rest(c.skeleton, frames, fps);
  for (int l = 0; l < frames; ++l) {
    const float t = float(l) / fps;
    Pose pose(c);
    pose.root = b.rest_root + plan.offset(t);
    pose.local[0] = yaw_q(plan.yaw(t)) * plan.tilt(t);
    plan.overlay(pose, t);
    pose.update();
    if (plan.foot)
      for (size_t i = 0; i < b.rigs.size(); ++i) {
        const Foot f = plan.foot(i, t);
        solve_leg(pose, b.rigs[i], f.position, yaw_q(f.yaw));
      }
    for (int j = 0; j < c.skeleton.num_joints(); ++j) m.rotation(l, j) = pose.local[j].normalized();
    m.root_translations[l] = pose.root;
  }
  return m;
}

std::vector<uint8_t> foot_contacts(const Character& c, const JointPositions& positions,
                                   float tolerance) {
  const auto feet = c.contacts();
  std::vector<uint8_t> out;
  for (int l = 0; l < positions.frames; ++l)
    for (int f : feet) out.push_back(std::abs(positions.at(l, f).y() - c.ground) <= tolerance);
  return out;
}

}  // namespace skelmo::zoo
