#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "skelmo/core/error.h"
#include "skelmo/zoo/character.h"
#include "skelmo/zoo/motion.h"

using namespace skelmo;
using namespace skelmo::zoo;
using Catch::Matchers::Contains;

namespace {

std::vector<Family> all_families() {
  std::vector<Family> out;
  for (size_t f = 0; f < enum_names(Family{}).size(); ++f) out.push_back(Family(f));
  return out;
}

bool has_joint(const Character& c, const std::string& name) {
  const auto& n = c.skeleton.names;
  return std::find(n.begin(), n.end(), name) != n.end();
}

// Largest |p[l+1] - 2 p[l] + p[l-1]| over frames and joints (units per frame squared).
float max_acceleration(const JointPositions& p) {
  float most = 0;
  for (int l = 1; l + 1 < p.frames; ++l)
    for (int j = 0; j < p.joints; ++j)
      most = std::max(most, (p.at(l + 1, j) - 2 * p.at(l, j) + p.at(l - 1, j)).norm());
  return most;
}

// Legs the family stands on.
size_t expected_legs(Family f) {
  switch (f) {
    case Family::humanoid:
    case Family::stylized:
    case Family::fantastical:
    case Family::bird:
      return 2;
    case Family::quadruped:
      return 4;
    case Family::insect:
      return 6;
    case Family::spider:
      return 8;
    default:
      return 0;
  }
}

}  // namespace

TEST_CASE("every zoo family builds a valid skeleton with unique names and parts", "[zoo]") {
  for (Family f : all_families())
    for (uint64_t seed : {1u, 2u, 3u}) {
      INFO(to_string(f) << " seed " << seed);
      const Character c = make_character(f, seed);
      const Skeleton& s = c.skeleton;
      REQUIRE_NOTHROW(s.check("zoo"));
      CHECK(c.family == f);
      CHECK(s.parents[0] == -1);
      CHECK(s.num_joints() >= 8);
      CHECK(s.num_joints() <= 64);
      CHECK(std::set<std::string>(s.names.begin(), s.names.end()).size() == s.names.size());
      REQUIRE(int(c.parts.size()) == s.num_joints());
      for (const Transform& t : s.rest_local)
        CHECK(t.rotation.angularDistance(Eigen::Quaternionf::Identity()) < 1e-6f);
      for (const Limb& l : c.limbs)
        for (size_t k = 1; k < l.joints.size(); ++k)
          CHECK(s.parents[l.joints[k]] == l.joints[k - 1]);
      // Feet: one per leg, standing on the ground plane at rest.
      const auto feet = c.contacts();
      CHECK(feet.size() == expected_legs(f));
      const auto rest = s.rest_positions();
      for (int foot : feet) CHECK(rest[foot].y() == Approx(c.ground).margin(1e-5));
    }
}

TEST_CASE("zoo joint names and parts say what the joints are", "[zoo]") {
  const Character h = make_character(Family::humanoid, 5);
  for (const char* n : {"pelvis", "head", "left_upper_arm", "right_hand", "left_upper_leg",
                        "right_foot", "spine_1", "neck_1"})
    CHECK(has_joint(h, n));
  const Character q = make_character(Family::quadruped, 5);
  for (const char* n : {"left_front_upper_leg", "right_hind_foot", "tail_1", "tail_2", "head"})
    CHECK(has_joint(q, n));
  const Character sp = make_character(Family::spider, 5);
  for (const char* n : {"left_leg_1_coxa", "right_leg_4_tarsus", "abdomen_1"})
    CHECK(has_joint(sp, n));
  CHECK(sp.limbs_of(Part::leg).size() == 8);
  const Character fish = make_character(Family::fish, 5);
  CHECK(has_joint(fish, "tail_fin_1"));
  CHECK(!fish.limbs_of(Part::fin).empty());
  const Character o = make_character(Family::tentacled, 5);
  CHECK(o.limbs_of(Part::tentacle).size() >= 4);
  for (size_t j = 0; j < h.parts.size(); ++j)
    if (h.skeleton.names[j] == "head") CHECK(h.parts[j] == Part::head);
}

TEST_CASE("zoo meshes are normalized, fully skinned, outward facing and textured", "[zoo]") {
  for (Family f : all_families())
    for (uint64_t seed : {1u, 2u}) {
      INFO(to_string(f) << " seed " << seed);
      const Character c = make_character(f, seed);
      const SkinnedMesh& m = c.mesh;
      const int V = m.num_vertices(), J = c.skeleton.num_joints();
      REQUIRE(V > 100);
      CHECK(m.faces.size() < 8000);  // modest, so renders stay fast
      REQUIRE(int(m.influence_offsets.size()) == V + 1);
      int unskinned = 0, bad_sum = 0;
      for (int v = 0; v < V; ++v) {
        const int a = m.influence_offsets[v], b = m.influence_offsets[v + 1];
        if (b <= a) ++unskinned;
        float sum = 0;
        for (int i = a; i < b; ++i) {
          CHECK(m.influence_joints[i] >= 0);
          CHECK(m.influence_joints[i] < J);
          sum += m.influence_weights[i];
        }
        if (std::abs(sum - 1.0f) > 1e-5f) ++bad_sum;
      }
      CHECK(unskinned == 0);
      CHECK(bad_sum == 0);
      Eigen::Vector3f lo = m.vertices[0], hi = m.vertices[0];
      for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
      CHECK((0.5f * (lo + hi)).norm() < 1e-4f);
      CHECK((hi - lo).maxCoeff() == Approx(1.0f).margin(1e-4));
      // Counter-clockwise faces seen from outside: the face normal agrees with the vertices'.
      int outward = 0;
      for (const auto& face : m.faces) {
        for (int k = 0; k < 3; ++k) REQUIRE(face[k] < V);
        const Eigen::Vector3f n = (m.vertices[face[1]] - m.vertices[face[0]])
                                      .cross(m.vertices[face[2]] - m.vertices[face[0]]);
        if (n.dot(m.normals[face[0]] + m.normals[face[1]] + m.normals[face[2]]) > 0) ++outward;
      }
      CHECK(outward > 0.95 * m.faces.size());  // sharp knees fold a few faces
      REQUIRE(m.uvs.size() == size_t(V));
      for (const auto& uv : m.uvs) CHECK((uv.minCoeff() >= 0 && uv.maxCoeff() <= 1));
      REQUIRE(m.materials.size() == 1);
      CHECK(m.materials[0].texture.type() == CV_8UC3);
      CHECK(m.face_materials.size() == m.faces.size());
      CHECK(int(m.inverse_bind.size()) == J);
      CHECK(m.bind_vertices.size() == size_t(V));
    }
}

TEST_CASE("zoo textures give body parts different colours", "[zoo]") {
  int differ = 0, total = 0;
  for (Family f : all_families()) {
    const cv::Mat t = make_character(f, 9).mesh.materials[0].texture;
    const int band = t.rows / int(enum_names(Part{}).size());
    const cv::Scalar torso = cv::mean(t(cv::Rect(0, int(Part::torso) * band, t.cols, band)));
    for (Part p : {Part::head, Part::leg, Part::tail}) {
      const cv::Scalar other = cv::mean(t(cv::Rect(0, int(p) * band, t.cols, band)));
      ++total;
      if (cv::norm(torso - other) > 20) ++differ;
    }
  }
  CHECK(differ >= total * 3 / 4);
}

TEST_CASE("zoo characters and motions are deterministic from their seed", "[zoo]") {
  for (Family f : all_families()) {
    INFO(to_string(f));
    const Character a = make_character(f, 42), b = make_character(f, 42), c = make_character(f, 43);
    REQUIRE(a.skeleton.names == b.skeleton.names);
    REQUIRE(a.mesh.vertices.size() == b.mesh.vertices.size());
    bool same = true;
    for (size_t v = 0; v < a.mesh.vertices.size(); ++v)
      same = same && a.mesh.vertices[v] == b.mesh.vertices[v];
    CHECK(same);
    CHECK(cv::norm(a.mesh.materials[0].texture, b.mesh.materials[0].texture, cv::NORM_INF) == 0);
    bool differs = a.skeleton.num_joints() != c.skeleton.num_joints() ||
                   a.mesh.vertices.size() != c.mesh.vertices.size();
    if (!differs)
      for (size_t v = 0; v < a.mesh.vertices.size(); ++v)
        differs = differs || a.mesh.vertices[v] != c.mesh.vertices[v];
    CHECK(differs);

    const MotionKind kind = motions_for(f).front();
    const Motion m1 = make_motion(a, kind, 7, 20), m2 = make_motion(a, kind, 7, 20);
    const Motion m3 = make_motion(a, kind, 8, 20);
    bool equal = true, other = false;
    for (size_t i = 0; i < m1.rotations.size(); ++i) {
      equal = equal && m1.rotations[i].coeffs() == m2.rotations[i].coeffs();
      other = other || m1.rotations[i].coeffs() != m3.rotations[i].coeffs();
    }
    for (int l = 0; l < m1.frames; ++l)
      equal = equal && m1.root_translations[l] == m2.root_translations[l];
    CHECK(equal);
    CHECK(other);
  }
}

TEST_CASE("zoo motions keep bone lengths, stay smooth and stay in view", "[zoo]") {
  for (Family f : all_families()) {
    const Character c = make_character(f, 11);
    const auto rest = c.skeleton.rest_positions();
    for (MotionKind kind : motions_for(f)) {
      INFO(to_string(f) << " " << to_string(kind));
      const Motion m = make_motion(c, kind, 3, 40, 24);
      REQUIRE(m.frames == 40);
      REQUIRE(m.joints == c.skeleton.num_joints());
      const JointPositions p = joint_positions(c.skeleton, m);
      float bone = 0, reach = 0;
      for (int l = 0; l < p.frames; ++l)
        for (int j = 1; j < p.joints; ++j) {
          const int q = c.skeleton.parents[j];
          bone = std::max(bone,
                          std::abs((p.at(l, j) - p.at(l, q)).norm() - (rest[j] - rest[q]).norm()));
          reach = std::max(reach, p.at(l, j).norm());
        }
      CHECK(bone < 1e-4f);
      CHECK(reach < 1.0f);
      CHECK(max_acceleration(p) <
            (kind == MotionKind::walk || kind == MotionKind::turn ? 0.15f : 0.45f));
      CHECK((m.root_translations.back() - m.root_translations.front()).norm() < 0.6f);
      // Something moves.
      float moved = 0;
      for (int j = 0; j < p.joints; ++j) moved = std::max(moved, (p.at(20, j) - p.at(0, j)).norm());
      CHECK(moved > 0.005f);
    }
  }
}

TEST_CASE("zoo gaits keep planted feet still and lift every foot", "[zoo]") {
  for (Family f : all_families())
    for (uint64_t seed : {4u, 5u}) {
      const Character c = make_character(f, seed);
      const auto feet = c.contacts();
      for (MotionKind kind : motions_for(f)) {
        if (!is_legged_gait(kind) || expected_legs(f) == 0) continue;
        INFO(to_string(f) << " " << to_string(kind) << " seed " << seed);
        REQUIRE(!feet.empty());
        const JointPositions p = joint_positions(c.skeleton, make_motion(c, kind, seed, 40, 24));
        const auto on = foot_contacts(c, p, 1e-3f);
        const size_t C = feet.size();
        float slide = 0;
        for (size_t i = 0; i < C; ++i) {
          int stance = 0;
          float lift = 0;
          for (int l = 0; l < p.frames; ++l) {
            lift = std::max(lift, p.at(l, feet[i]).y() - c.ground);
            if (!on[l * C + i]) continue;
            ++stance;
            if (l > 0 && on[(l - 1) * C + i]) {
              Eigen::Vector3f d = p.at(l, feet[i]) - p.at(l - 1, feet[i]);
              d.y() = 0;
              slide = std::max(slide, d.norm());
            }
          }
          CHECK(stance >= 8);    // each foot spends time on the ground
          CHECK(lift > 0.005f);  // and steps
        }
        CHECK(slide < 5e-4f);  // < 0.012 units/s while planted
      }
    }
}

TEST_CASE("zoo motions reject kinds outside a family's library and empty clips", "[zoo]") {
  const Character fish = make_character(Family::fish, 1);
  CHECK_THROWS_AS(make_motion(fish, MotionKind::gallop, 1), InputError);
  CHECK_THROWS_WITH(make_motion(fish, MotionKind::gallop, 1),
                    Contains("gallop") && Contains("fish"));
  CHECK_THROWS_AS(make_motion(fish, MotionKind::swim, 1, 0), InputError);
  for (Family f : all_families()) CHECK(!motions_for(f).empty());
}

TEST_CASE("zoo worm and wave motion still serve the renderer benchmark", "[zoo]") {
  const Character w = worm(8, 2000);
  CHECK(w.skeleton.num_joints() == 8);
  CHECK(w.parts.size() == 8);
  const Motion m = wave_motion(w.skeleton, 10, 24);
  CHECK(m.frames == 10);
  CHECK(joint_positions(w.skeleton, m).frames == 10);
}
