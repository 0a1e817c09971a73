#include <catch2/catch.hpp>

#include <random>

#include "skelmo/core/error.h"
#include "skelmo/ik/ik.h"

using namespace skelmo;
using Catch::Matchers::Contains;

namespace {

// A random tree of J joints (each joint's parent is an earlier joint) with random rest offsets
// and rest rotations, and a motion of L frames of random local rotations.
struct RandomRig {
  Skeleton skeleton;
  Motion motion;
  RandomRig(int J, int L, uint64_t seed, float angle) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    auto random_vector = [&] {  // draws in a fixed order
      const float x = u(rng), y = u(rng), z = u(rng);
      return Eigen::Vector3f(x, y, z);
    };
    auto random_rotation = [&](float max_angle) {
      const float a = max_angle * u(rng);
      return Eigen::Quaternionf(Eigen::AngleAxisf(a, random_vector().normalized()));
    };
    for (int j = 0; j < J; ++j) {
      skeleton.names.push_back("j" + std::to_string(j));
      skeleton.parents.push_back(j == 0 ? -1 : int(rng() % j));
      Transform t;
      if (j > 0) t.translation = random_vector() * 0.2f;
      t.rotation = random_rotation(1.0f);
      skeleton.rest_local.push_back(t);
    }
    motion = Motion::rest(skeleton, L, 24);
    for (int l = 0; l < L; ++l) {
      motion.root_translations[l] = random_vector() * 0.1f;
      for (int j = 0; j < J; ++j)
        motion.rotation(l, j) = random_rotation(angle) * skeleton.rest_local[j].rotation;
    }
  }
};

float bone_length(const JointPositions& p, int frame, int j, int parent) {
  return (p.at(frame, j) - p.at(frame, parent)).norm();
}

}  // namespace

TEST_CASE("IK recovers the positions of random rotations through FK", "[ik]") {
  for (uint64_t seed : {1u, 2u, 3u}) {
    const RandomRig rig(16, 6, seed, 2.5f);
    const JointPositions targets = joint_positions(rig.skeleton, rig.motion);
    const ik::IkResult r = ik::solve(rig.skeleton, targets, 24);
    float worst = 0;
    for (int l = 0; l < targets.frames; ++l)
      for (int j = 0; j < targets.joints; ++j)
        worst = std::max(worst, (r.positions.at(l, j) - targets.at(l, j)).norm());
    INFO("seed " << seed << " worst " << worst << " iterations " << r.max_iterations);
    CHECK(worst < 1e-4f);
    CHECK(r.max_iterations < 150);  // stops early once the targets are reached
    // The returned positions are FK of the returned motion.
    const JointPositions fk = joint_positions(rig.skeleton, r.motion);
    for (size_t i = 0; i < fk.xyz.size(); ++i)
      REQUIRE(std::abs(fk.xyz[i] - r.positions.xyz[i]) < 1e-5f);
  }
}

TEST_CASE("IK restores the rest bone lengths of noisy targets", "[ik]") {
  const RandomRig rig(20, 8, 7, 1.0f);
  JointPositions targets = joint_positions(rig.skeleton, rig.motion);
  std::mt19937_64 rng(11);
  std::normal_distribution<float> noise(0.0f, 0.02f);
  double stretch = 0;
  for (float& x : targets.xyz) x += noise(rng);
  const auto rest = rig.skeleton.rest_positions();
  const ik::IkResult r = ik::solve(rig.skeleton, targets, 24);
  for (int l = 0; l < targets.frames; ++l)
    for (int j = 1; j < targets.joints; ++j) {
      const int p = rig.skeleton.parents[j];
      const float rest_length = (rest[j] - rest[p]).norm();
      REQUIRE(bone_length(r.positions, l, j, p) == Approx(rest_length).margin(1e-5));
      stretch += std::abs(bone_length(targets, l, j, p) - rest_length);
    }
  CHECK(stretch > 0.1);         // the targets were stretched...
  CHECK(r.mean_error < 0.05f);  // ...and IK still lands close to them
}

TEST_CASE("IK rotations stay continuous over a smooth motion", "[ik]") {
  Skeleton chain;
  for (int j = 0; j < 6; ++j) {
    chain.names.push_back("c" + std::to_string(j));
    chain.parents.push_back(j - 1);
    Transform t;
    t.translation = j == 0 ? Eigen::Vector3f::Zero() : Eigen::Vector3f(0, 0.2f, 0);
    chain.rest_local.push_back(t);
  }
  Motion m = Motion::rest(chain, 48, 24);
  for (int l = 0; l < 48; ++l)
    for (int j = 1; j < 6; ++j)  // a swing through +-170 degrees, where flips would show
      m.rotation(l, j) =
          Eigen::AngleAxisf(2.9f * std::sin(0.13f * l + j), Eigen::Vector3f::UnitZ());
  const ik::IkResult r = ik::solve(chain, joint_positions(chain, m), 24);
  float largest_step = 0;
  for (int l = 1; l < 48; ++l)
    for (int j = 0; j < 6; ++j)
      largest_step = std::max(largest_step,
                              r.motion.rotation(l, j).angularDistance(r.motion.rotation(l - 1, j)));
  CHECK(largest_step < 0.8f);
  CHECK(r.mean_error < 1e-4f);
}

TEST_CASE("IK refuses targets that do not fit the skeleton", "[ik]") {
  const RandomRig rig(4, 2, 1, 1.0f);
  JointPositions targets = joint_positions(rig.skeleton, rig.motion);
  JointPositions wrong = targets;
  wrong.joints = 3;
  CHECK_THROWS_WITH(ik::solve(rig.skeleton, wrong, 24),
                    Contains("targets have 3 joints, the skeleton 4"));
  targets.xyz[3 * 4 + 5] = std::nanf("");  // frame 1 (of 4 joints), joint 1, z
  CHECK_THROWS_WITH(ik::solve(rig.skeleton, targets, 24),
                    Contains("joint 1 in frame 1 is nan, not a finite position"));
}
