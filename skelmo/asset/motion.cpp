#include "skelmo/asset/motion.h"

#include <algorithm>
#include <cmath>

#include "skelmo/core/error.h"

namespace skelmo {

int SkinnedMesh::max_influences() const {
  int most = 0;
  for (size_t v = 0; v + 1 < influence_offsets.size(); ++v)
    most = std::max(most, influence_offsets[v + 1] - influence_offsets[v]);
  return most;
}

void SkinnedMesh::add_influences(const std::vector<std::pair<int, float>>& joint_weights) {
  if (influence_offsets.empty()) influence_offsets.push_back(0);
  float total = 0;
  for (const auto& [joint, weight] : joint_weights)
    if (weight > 0) total += weight;
  for (const auto& [joint, weight] : joint_weights) {
    if (weight <= 0) continue;
    influence_joints.push_back(joint);
    influence_weights.push_back(weight / total);
  }
  influence_offsets.push_back(static_cast<int>(influence_joints.size()));
}

void SkinnedMesh::bind_to_rest(const std::vector<Eigen::Matrix4f>& rest_global) {
  bind_vertices = vertices;
  bind_normals = normals;
  inverse_bind.clear();
  for (const auto& g : rest_global) inverse_bind.push_back(g.inverse());
}

Motion Motion::rest(const Skeleton& skeleton, int frames, float fps) {
  Motion m;
  m.fps = fps;
  m.frames = frames;
  m.joints = skeleton.num_joints();
  for (int f = 0; f < frames; ++f) {
    for (const auto& local : skeleton.rest_local) m.rotations.push_back(local.rotation);
    m.root_translations.push_back(skeleton.rest_local.at(0).translation);
  }
  return m;
}

Eigen::Matrix4f local_transform(const Skeleton& skeleton, const Motion& motion, int frame, int j) {
  Transform local = skeleton.rest_local[j];
  local.rotation = motion.rotation(frame, j);
  if (skeleton.parents[j] < 0) local.translation = motion.root_translations[frame];
  return local.matrix();
}

std::vector<Eigen::Matrix4f> global_transforms(const Skeleton& skeleton, const Motion& motion,
                                               int frame) {
  if (motion.joints != skeleton.num_joints())
    throw Error("forward kinematics: motion has " + std::to_string(motion.joints) +
                " joints, skeleton " + std::to_string(skeleton.num_joints()));
  std::vector<Eigen::Matrix4f> global(skeleton.parents.size());
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const Eigen::Matrix4f local = local_transform(skeleton, motion, frame, j);
    const int p = skeleton.parents[j];
    global[j] = p < 0 ? local : Eigen::Matrix4f(global[p] * local);
  }
  return global;
}

std::vector<Eigen::Matrix4f> global_transforms(const Skeleton& skeleton, const Motion& motion) {
  std::vector<Eigen::Matrix4f> all;
  all.reserve(size_t(motion.frames) * motion.joints);
  for (int f = 0; f < motion.frames; ++f) {
    const auto g = global_transforms(skeleton, motion, f);
    all.insert(all.end(), g.begin(), g.end());
  }
  return all;
}

JointPositions joint_positions(const Skeleton& skeleton, const Motion& motion) {
  JointPositions p;
  p.frames = motion.frames;
  p.joints = skeleton.num_joints();
  p.xyz.resize(size_t(p.frames) * p.joints * 3);
  for (int f = 0; f < motion.frames; ++f) {
    const auto g = global_transforms(skeleton, motion, f);
    for (int j = 0; j < p.joints; ++j) p.at(f, j) = g[j].topRightCorner<3, 1>();
  }
  return p;
}

std::vector<Eigen::Vector3f> skin_vertices(const SkinnedMesh& mesh,
                                           const std::vector<Eigen::Matrix4f>& globals) {
  std::vector<Eigen::Matrix4f> skinning(globals.size());
  for (size_t j = 0; j < globals.size(); ++j) skinning[j] = globals[j] * mesh.inverse_bind.at(j);
  std::vector<Eigen::Vector3f> out(mesh.bind_vertices.size(), Eigen::Vector3f::Zero());
  for (size_t v = 0; v < out.size(); ++v) {
    const Eigen::Vector4f b = mesh.bind_vertices[v].homogeneous();
    Eigen::Vector4f sum = Eigen::Vector4f::Zero();
    for (int i = mesh.influence_offsets[v]; i < mesh.influence_offsets[v + 1]; ++i)
      sum += mesh.influence_weights[i] * (skinning[mesh.influence_joints[i]] * b);
    out[v] = sum.head<3>();
  }
  return out;
}

Motion turned_about_vertical(const Skeleton& skeleton, const Motion& motion, float radians) {
  const Eigen::Quaternionf turn(Eigen::AngleAxisf(radians, Eigen::Vector3f::UnitY()));
  Motion out = motion;
  for (int l = 0; l < motion.frames; ++l) {
    out.root_translations[size_t(l)] = turn * motion.root_translations[size_t(l)];
    for (int j = 0; j < motion.joints; ++j)
      if (skeleton.parents[size_t(j)] < 0) out.rotation(l, j) = turn * motion.rotation(l, j);
  }
  return out;
}

float root_heading(const Skeleton& skeleton, const Motion& motion, int frame) {
  const Eigen::Matrix4f turn =
      local_transform(skeleton, motion, frame, 0) *
      local_transform(skeleton, Motion::rest(skeleton, 1, motion.fps), 0, 0).inverse();
  return std::atan2(turn(0, 2), turn(0, 0));
}

}  // namespace skelmo
