#include "skelmo/zoo/pose.h"

#include <algorithm>
#include <cmath>

namespace skelmo::zoo {
namespace {

// The rotation taking the orthonormal frame (a, b) to (c, d): both pairs need a != b's direction.
Eigen::Quaternionf frame_rotation(const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                  const Eigen::Vector3f& c, const Eigen::Vector3f& d) {
  auto frame = [](const Eigen::Vector3f& x, const Eigen::Vector3f& hint) {
    Eigen::Matrix3f m;
    const Eigen::Vector3f y = (hint - hint.dot(x) * x).normalized();
    m << x, y, x.cross(y);
    return m;
  };
  return Eigen::Quaternionf(frame(c, d) * frame(a, b).transpose()).normalized();
}

}  // namespace

Pose::Pose(const Character& character)
    : local(character.skeleton.num_joints(), Eigen::Quaternionf::Identity()),
      root(character.skeleton.rest_local[0].translation),
      c_(character),
      rotation_(local.size()),
      position_(local.size()) {
  update();
}

void Pose::update() {
  const Skeleton& s = c_.skeleton;
  for (int j = 0; j < s.num_joints(); ++j) {
    const int p = s.parents[j];
    if (p < 0) {
      rotation_[j] = local[j];
      position_[j] = root;
    } else {
      rotation_[j] = rotation_[p] * local[j];
      position_[j] = position_[p] + rotation_[p] * s.rest_local[j].translation;
    }
  }
}

Eigen::Vector3f Pose::placed(int j) const {
  const int p = c_.skeleton.parents[j];
  return p < 0
             ? root
             : Eigen::Vector3f(position_[p] + rotation_[p] * c_.skeleton.rest_local[j].translation);
}

void Pose::set_global_rotation(int j, const Eigen::Quaternionf& g) {
  const int p = c_.skeleton.parents[j];
  local[j] = p < 0 ? g : (rotation_[p].conjugate() * g).normalized();
  rotation_[j] = g;
  position_[j] = placed(j);
}

std::vector<LegRig> leg_rigs(const Character& c) {
  std::vector<LegRig> rigs;
  const auto rest = c.skeleton.rest_positions();
  for (const Limb& l : c.limbs) {
    if (l.part != Part::leg || l.contact < 2) continue;
    LegRig r;
    r.limb = &l;
    r.coxa = l.contact >= 3 ? l.joints[l.contact - 3] : -1;
    r.upper = l.joints[l.contact - 2];
    r.lower = l.joints[l.contact - 1];
    r.foot = l.joints[l.contact];
    const Eigen::Vector3f a = rest[r.upper], k = rest[r.lower], f = rest[r.foot];
    r.l1 = (k - a).norm();
    r.l2 = (f - k).norm();
    r.d1 = (k - a).normalized();
    r.d2 = (f - k).normalized();
    const Eigen::Vector3f u = (f - a).normalized();
    r.bend = ((k - a) - (k - a).dot(u) * u).normalized();
    r.home = f;
    r.hip = a;
    rigs.push_back(r);
  }
  return rigs;
}

void solve_leg(Pose& pose, const LegRig& leg, const Eigen::Vector3f& target,
               const Eigen::Quaternionf& foot_rotation) {
  const Skeleton& s = pose.character().skeleton;
  if (leg.coxa >= 0) {
    // Swing the coxa about its parent's vertical so that the leg's plane contains the target.
    const int p = s.parents[leg.coxa];
    const Eigen::Quaternionf& rp = pose.global_rotation(p);
    const Eigen::Vector3f to = rp.conjugate() * (target - pose.placed(leg.coxa));
    const Eigen::Vector3f rest = leg.home - (leg.hip - s.rest_local[leg.upper].translation);
    const float yaw = std::atan2(to.x(), to.z()) - std::atan2(rest.x(), rest.z());
    pose.set_global_rotation(leg.coxa, rp * Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitY()));
  }
  const int base = s.parents[leg.upper];
  const Eigen::Quaternionf rb = pose.global_rotation(base);
  const Eigen::Vector3f hip = pose.placed(leg.upper), bend = rb * leg.bend;
  Eigen::Vector3f to = target - hip;
  const float reach = std::max(1e-6f, to.norm());
  const Eigen::Vector3f u = to / reach;
  const float d = std::clamp(reach, std::abs(leg.l1 - leg.l2) + 1e-5f, 0.9999f * (leg.l1 + leg.l2));
  const float ca =
      std::clamp((leg.l1 * leg.l1 + d * d - leg.l2 * leg.l2) / (2 * leg.l1 * d), -1.0f, 1.0f);
  Eigen::Vector3f n = bend - bend.dot(u) * u;
  if (n.norm() < 1e-5f) n = rb * leg.d1 - (rb * leg.d1).dot(u) * u;
  n.normalize();
  const Eigen::Vector3f knee = hip + leg.l1 * (ca * u + std::sqrt(1 - ca * ca) * n);
  const Eigen::Vector3f foot = hip + d * u;
  const Eigen::Vector3f d1 = (knee - hip).normalized(), d2 = (foot - knee).normalized();
  pose.set_global_rotation(leg.upper, frame_rotation(leg.d1, leg.bend, d1, bend));
  pose.set_global_rotation(leg.lower, frame_rotation(leg.d2, leg.bend, d2, bend));
  pose.set_global_rotation(leg.foot, foot_rotation);
}

}  // namespace skelmo::zoo
