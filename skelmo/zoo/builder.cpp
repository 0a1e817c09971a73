#include "skelmo/zoo/builder.h"

#include <algorithm>

#include "skelmo/core/error.h"
#include "skelmo/zoo/texture.h"

namespace skelmo::zoo {

Builder::Builder(Family family, uint64_t seed) : rng(mix_seed(seed, uint64_t(family))) {
  c_.family = family;
}

int Builder::joint(const std::string& name, int parent, const Eigen::Vector3f& position,
                   Part part) {
  const int j = num_joints();
  if (parent >= j || (parent < 0 && j > 0) || (parent >= 0 && j == 0))
    throw Error("zoo " + to_string(c_.family) + ": joint '" + name + "' has parent " +
                std::to_string(parent) + " (joints so far: " + std::to_string(j) + ")");
  if (std::find(c_.skeleton.names.begin(), c_.skeleton.names.end(), name) !=
      c_.skeleton.names.end())
    throw Error("zoo " + to_string(c_.family) + ": joint name '" + name + "' is used twice");
  c_.skeleton.names.push_back(name);
  c_.skeleton.parents.push_back(parent);
  Transform t;
  t.translation = parent < 0 ? position : Eigen::Vector3f(position - positions_[parent]);
  c_.skeleton.rest_local.push_back(t);
  c_.parts.push_back(part);
  positions_.push_back(position);
  return j;
}

std::vector<int> Builder::chain(const std::vector<std::string>& names, int parent,
                                const std::vector<Eigen::Vector3f>& points, Part part) {
  std::vector<int> out;
  for (size_t k = 0; k < names.size(); ++k)
    out.push_back(joint(names[k], k == 0 ? parent : out.back(), points.at(k), part));
  return out;
}

void Builder::limb(Part part, int side, int index, const std::vector<int>& joints, int contact) {
  Limb l;
  l.part = part;
  l.side = side;
  l.index = index;
  l.joints = joints;
  l.contact = contact;
  c_.limbs.push_back(l);
}

void Builder::tube(const std::vector<int>& chain, const TubeOptions& options, Part part) {
  Piece p;
  p.chain = chain;
  p.tube = options;
  p.part = part;
  pieces_.push_back(p);
}

void Builder::ellipsoid(const EllipsoidOptions& options, Part part) {
  Piece p;
  p.is_tube = false;
  p.ellipsoid = options;
  p.part = part;
  pieces_.push_back(p);
}

Character Builder::finish(const std::string& name) {
  c_.name = name;
  SkinnedMesh& mesh = c_.mesh;
  for (const Piece& p : pieces_) {
    const int first = mesh.num_vertices();
    if (p.is_tube)
      add_tube(mesh, c_.skeleton, p.chain, p.tube);
    else
      add_ellipsoid(mesh, p.ellipsoid);
    for (int v = first; v < mesh.num_vertices(); ++v)
      mesh.uvs[v].y() = atlas_v(p.part, mesh.uvs[v].y());
  }
  mesh.face_materials.assign(mesh.faces.size(), 0);
  Material m;
  m.name = to_string(c_.family) + "_parts";
  m.texture = part_atlas(rng);
  mesh.materials = {m};

  // Normalize: rest-pose mesh bbox centred at the origin, largest side 1 (rotations are the
  // identity, so scaling every translation scales the skeleton).
  Eigen::Vector3f lo = mesh.vertices[0], hi = mesh.vertices[0];
  for (const auto& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const Eigen::Vector3f centre = 0.5f * (lo + hi);
  const float scale = 1.0f / (hi - lo).maxCoeff();
  for (auto& v : mesh.vertices) v = scale * (v - centre);
  for (size_t j = 0; j < positions_.size(); ++j) {
    positions_[j] = scale * (positions_[j] - centre);
    auto& t = c_.skeleton.rest_local[j].translation;
    t = j == 0 ? positions_[0] : Eigen::Vector3f(scale * t);
  }
  const auto feet = c_.contacts();
  c_.ground = scale * (lo.y() - centre.y());
  if (!feet.empty()) {
    c_.ground = 0;
    for (int f : feet) c_.ground += positions_[f].y() / float(feet.size());
  }
  mesh.bind_to_rest(c_.skeleton.rest_global());
  c_.skeleton.check("zoo " + name);
  return c_;
}

std::vector<std::string> numbered(const std::string& prefix, int n) {
  std::vector<std::string> names;
  for (int k = 1; k <= n; ++k) names.push_back(prefix + "_" + std::to_string(k));
  return names;
}

std::vector<Eigen::Vector3f> line(const Eigen::Vector3f& a, const Eigen::Vector3f& b, int n) {
  std::vector<Eigen::Vector3f> points;
  for (int k = 0; k <= n; ++k) points.push_back(a + (b - a) * (float(k) / float(n)));
  return points;
}

std::string side_name(int side) {
  return side > 0 ? "left_" : "right_";
}

}  // namespace skelmo::zoo
