#include "skelmo/data/proportions.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "skelmo/asset/normalize.h"
#include "skelmo/render/skinned.h"
#include "skelmo/zoo/random.h"

namespace skelmo::data {
namespace {

// A joint's stretch of the vertices it carries: along its only child's bone by that bone's factor.
struct BoneStretch {
  Eigen::Vector3f head = Eigen::Vector3f::Zero();  // the joint's rest position
  Eigen::Vector3f axis = Eigen::Vector3f::Zero();  // unit, towards the only child (0: none)
  float length = 0, factor = 1;
};

// Vertex v carried by one joint: moved with the joint, and stretched along its bone between the
// joint (no stretch) and the child (stretched by the whole bone's change).
Eigen::Vector3f carried(const Eigen::Vector3f& v, const BoneStretch& bone,
                        const Eigen::Vector3f& moved_head) {
  const Eigen::Vector3f offset = v - bone.head;
  const float along = std::clamp(bone.axis.dot(offset), 0.0f, bone.length);
  return moved_head + offset + (bone.factor - 1) * along * bone.axis;
}

}  // namespace

std::string unsided_name(const std::string& name) {
  std::string lower;
  for (unsigned char c : name) lower += std::isalnum(c) ? char(std::tolower(c)) : ' ';
  std::istringstream words(lower);
  std::string word, out;
  while (words >> word) {
    for (const char* side : {"left", "right"})
      if (word.rfind(side, 0) == 0 && word.size() > std::string(side).size())
        word = word.substr(std::string(side).size());  // "leftarm": "arm"
    if (word == "l" || word == "r" || word == "left" || word == "right") continue;
    out += (out.empty() ? "" : " ") + word;
  }
  return out;
}

Proportioned proportioned(const Skeleton& skeleton, const SkinnedMesh& mesh, const Motion& motion,
                          float spread, uint64_t seed) {
  Proportioned out{skeleton, mesh, motion};
  if (spread <= 0) return out;
  const int J = skeleton.num_joints();
  std::vector<float> factor(size_t(J), 1.0f);
  for (int j = 1; j < J; ++j) {
    zoo::Rng rng(zoo::mix_seed(seed, zoo::name_seed(unsided_name(skeleton.names[size_t(j)]))));
    factor[size_t(j)] = std::exp(spread * rng.range(-1.0f, 1.0f));
    out.skeleton.rest_local[size_t(j)].translation *= factor[size_t(j)];
  }
  const std::vector<Eigen::Vector3f> before = skeleton.rest_positions();
  const std::vector<Eigen::Vector3f> after = out.skeleton.rest_positions();
  const std::vector<std::vector<int>> children = skeleton.children();
  std::vector<BoneStretch> bones(static_cast<size_t>(J));
  for (int j = 0; j < J; ++j) {
    BoneStretch& bone = bones[size_t(j)];
    bone.head = before[size_t(j)];
    if (children[size_t(j)].size() != 1) continue;
    const int c = children[size_t(j)][0];
    const Eigen::Vector3f d = before[size_t(c)] - bone.head;
    if (d.norm() < 1e-8f) continue;
    bone.axis = d.normalized();
    bone.length = d.norm();
    bone.factor = factor[size_t(c)];
  }
  // Linear blend of the joints' moves: v' = sum_k w_k carried_k(v) [V].
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    Eigen::Vector3f moved = Eigen::Vector3f::Zero();
    for (int i = mesh.influence_offsets[size_t(v)]; i < mesh.influence_offsets[size_t(v) + 1];
         ++i) {
      const int j = mesh.influence_joints[size_t(i)];
      moved += mesh.influence_weights[size_t(i)] *
               carried(mesh.vertices[size_t(v)], bones[size_t(j)], after[size_t(j)]);
    }
    out.mesh.vertices[size_t(v)] = moved;
  }
  if (!out.mesh.normals.empty())
    out.mesh.normals = render::vertex_normals(out.mesh.vertices, out.mesh.faces);

  // Normalized again as imports are (the rest vertices, or the joints where there is no mesh; no
  // turn, so the rotations stay), the root's path moved and scaled with it.
  const Normalization n = compute_normalization(
      out.mesh.vertices.empty() ? out.skeleton.rest_positions() : out.mesh.vertices);
  apply_normalization(n, out.skeleton, out.mesh);
  for (Eigen::Vector3f& t : out.motion.root_translations) t = n.scale * t + n.translation;
  out.mesh.bind_to_rest(out.skeleton.rest_global());
  return out;
}

}  // namespace skelmo::data
