#include "skelmo/zoo/tube.h"

#include <cmath>

#include "skelmo/core/error.h"

namespace skelmo::zoo {
namespace {

// A unit vector perpendicular to `d`.
Eigen::Vector3f perpendicular(const Eigen::Vector3f& d) {
  const Eigen::Vector3f a =
      std::abs(d.x()) < 0.9f ? Eigen::Vector3f::UnitX() : Eigen::Vector3f::UnitY();
  return d.cross(a).normalized();
}

// Faces between consecutive rings of S + 1 vertices (the last duplicates the first: UV seam) and
// fans from `top`/`bottom` pole vertices to the first/last ring; counter-clockwise from outside
// when the rings turn counter-clockwise about the direction from first to last ring.
void ring_faces(SkinnedMesh& mesh, int first, int rings, int S, int top, int bottom) {
  auto at = [&](int r, int s) { return first + r * (S + 1) + s; };
  for (int r = 0; r + 1 < rings; ++r)
    for (int s = 0; s < S; ++s) {
      mesh.faces.push_back({at(r, s), at(r, s + 1), at(r + 1, s + 1)});
      mesh.faces.push_back({at(r, s), at(r + 1, s + 1), at(r + 1, s)});
    }
  for (int s = 0; s < S; ++s) {
    mesh.faces.push_back({top, at(0, s + 1), at(0, s)});
    mesh.faces.push_back({bottom, at(rings - 1, s), at(rings - 1, s + 1)});
  }
}

}  // namespace

void add_tube(SkinnedMesh& mesh, const Skeleton& skeleton, const std::vector<int>& chain,
              const TubeOptions& o) {
  if (chain.size() < 2) throw Error("add_tube: a chain needs at least two joints");
  for (size_t k = 1; k < chain.size(); ++k)
    if (skeleton.parents[chain[k]] != chain[k - 1])
      throw Error("add_tube: chain is not parent-to-child");
  if (!o.radii.empty() && o.radii.size() != chain.size())
    throw Error("add_tube: " + std::to_string(o.radii.size()) + " radii for a chain of " +
                std::to_string(chain.size()) + " joints");
  const auto joints = skeleton.rest_positions();
  const int bones = int(chain.size()) - 1, S = o.segments, R = bones * o.rings_per_bone + 1;
  const float end_radius = o.end_radius < 0 ? o.radius : o.end_radius;
  const int first = mesh.num_vertices();
  auto radius_at = [&](int bone, float t, float along) {
    if (o.radii.empty()) return o.radius + (end_radius - o.radius) * along;
    return o.radii[bone] + (o.radii[bone + 1] - o.radii[bone]) * t;
  };

  // Rings: centre, direction and a rotation-minimizing "side" vector transported along the chain.
  const Eigen::Vector3f dir0 = (joints[chain[1]] - joints[chain[0]]).normalized();
  Eigen::Vector3f side = perpendicular(dir0);
  const Eigen::Vector3f ref = o.reference - o.reference.dot(dir0) * dir0;
  if (ref.norm() > 1e-4f) side = ref.normalized();
  for (int r = 0; r < R; ++r) {
    const int bone = std::min(r / o.rings_per_bone, bones - 1);
    const float t = float(r - bone * o.rings_per_bone) / float(o.rings_per_bone);
    const Eigen::Vector3f a = joints[chain[bone]], b = joints[chain[bone + 1]];
    const Eigen::Vector3f dir = (b - a).normalized();
    side = (side - side.dot(dir) * dir).normalized();  // transport: drop the component along dir
    const Eigen::Vector3f up = dir.cross(side);
    const float along = float(r) / float(R - 1);
    const float radius = radius_at(bone, t, along);
    // Weights: the bone's joint, blended with the previous bone's joint near this joint.
    std::vector<std::pair<int, float>> w;
    const float blend = bone > 0 ? std::max(0.0f, 0.5f - 2.0f * t) : 0.0f;
    w.push_back({chain[bone], 1.0f - blend});
    if (blend > 0) w.push_back({chain[bone - 1], blend});
    if (r == R - 1) w = {{chain[bone], 1.0f}};
    for (int s = 0; s <= S; ++s) {  // s == S duplicates s == 0 with u = 1 (the UV seam)
      const float angle = 2.0f * float(M_PI) * float(s) / float(S);
      const float c = std::cos(angle), sn = std::sin(angle);
      const Eigen::Vector3f p = c * o.section.x() * side + sn * o.section.y() * up;
      const Eigen::Vector3f n = (c / o.section.x() * side + sn / o.section.y() * up).normalized();
      mesh.vertices.push_back(a + t * (b - a) + radius * p);
      mesh.normals.push_back(n);
      mesh.uvs.push_back({float(s) / float(S), along});
      mesh.add_influences(w);
    }
  }
  // Caps: a pole vertex at each end (out by cap * radius), fanned to its ring.
  const Eigen::Vector3f last = (joints[chain[bones]] - joints[chain[bones - 1]]).normalized();
  const int top = mesh.num_vertices();
  mesh.vertices.push_back(joints[chain[0]] - o.cap * radius_at(0, 0, 0) * dir0);
  mesh.normals.push_back(-dir0);
  mesh.uvs.push_back({0.5f, 0.0f});
  mesh.add_influences({{chain[0], 1.0f}});
  mesh.vertices.push_back(joints[chain[bones]] + o.cap * radius_at(bones - 1, 1, 1) * last);
  mesh.normals.push_back(last);
  mesh.uvs.push_back({0.5f, 1.0f});
  mesh.add_influences({{chain[bones - 1], 1.0f}});
  ring_faces(mesh, first, R, S, top, top + 1);
  mesh.face_materials.resize(mesh.faces.size(), o.material);
}

void add_ellipsoid(SkinnedMesh& mesh, const EllipsoidOptions& o) {
  const int S = o.segments, R = std::max(2, o.rings), first = mesh.num_vertices();
  const Eigen::Vector3f& c = o.centre;
  const Eigen::Vector3f& k = o.radii;
  // Rings from top to bottom turning counter-clockwise about -y (x towards z), as add_tube's.
  for (int r = 1; r < R; ++r) {
    const float theta = float(M_PI) * float(r) / float(R);
    for (int s = 0; s <= S; ++s) {
      const float phi = 2.0f * float(M_PI) * float(s) / float(S);
      const Eigen::Vector3f unit(std::sin(theta) * std::cos(phi), std::cos(theta),
                                 std::sin(theta) * std::sin(phi));
      mesh.vertices.push_back(c + unit.cwiseProduct(k));
      mesh.normals.push_back(unit.cwiseQuotient(k).normalized());
      mesh.uvs.push_back({float(s) / float(S), float(r) / float(R)});
      mesh.add_influences({{o.joint, 1.0f}});
    }
  }
  const int top = mesh.num_vertices();
  for (int end = 0; end < 2; ++end) {
    const float y = end == 0 ? 1.0f : -1.0f;
    mesh.vertices.push_back(c + Eigen::Vector3f(0, y * k.y(), 0));
    mesh.normals.push_back({0, y, 0});
    mesh.uvs.push_back({0.5f, end == 0 ? 0.0f : 1.0f});
    mesh.add_influences({{o.joint, 1.0f}});
  }
  ring_faces(mesh, first, R - 1, S, top, top + 1);
  mesh.face_materials.resize(mesh.faces.size(), o.material);
}

}  // namespace skelmo::zoo
