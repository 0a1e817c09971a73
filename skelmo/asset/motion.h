#pragma once
// A skeleton motion: per frame, every joint's local rotation and the root's local translation.
// A rotation is absolute, like a glTF node's `rotation`: it replaces the joint's rest rotation;
// the other joints keep their rest translation and scale. That maps 1:1 onto glTF channels.
// Forward kinematics: global[j] = global[parent[j]] * local[j].
#include <vector>

#include "skelmo/asset/mesh.h"
#include "skelmo/asset/skeleton.h"

namespace skelmo {

struct Motion {
  float fps = 24;
  int frames = 0, joints = 0;
  std::vector<Eigen::Quaternionf> rotations;       // [L * J] frame-major
  std::vector<Eigen::Vector3f> root_translations;  // [L]

  Eigen::Quaternionf& rotation(int frame, int joint) {
    return rotations[size_t(frame) * joints + joint];
  }
  const Eigen::Quaternionf& rotation(int frame, int joint) const {
    return rotations[size_t(frame) * joints + joint];
  }
  float duration() const { return frames > 1 ? (frames - 1) / fps : 0.0f; }
  // `frames` frames of the rest pose.
  static Motion rest(const Skeleton& skeleton, int frames, float fps);
};

// Joint j's local transform at `frame`. [4x4]
Eigen::Matrix4f local_transform(const Skeleton& skeleton, const Motion& motion, int frame, int j);
// Global transforms of one frame [J] and of every frame [L * J].
std::vector<Eigen::Matrix4f> global_transforms(const Skeleton& skeleton, const Motion& motion,
                                               int frame);
std::vector<Eigen::Matrix4f> global_transforms(const Skeleton& skeleton, const Motion& motion);
// Global joint positions [L, J, 3].
JointPositions joint_positions(const Skeleton& skeleton, const Motion& motion);
// The whole motion turned about the vertical axis through the origin by `radians` (x' = x cos +
// z sin): the root joints' rotations and the root translations; the body articulates as before.
Motion turned_about_vertical(const Skeleton& skeleton, const Motion& motion, float radians);
// How far joint 0 (the root) is turned about the vertical at `frame` against the rest, radians
// (x' = x cos + z sin, as turned_about_vertical): exact for a root turned about the vertical
// alone, the turn's heading otherwise.
float root_heading(const Skeleton& skeleton, const Motion& motion, int frame);

// Linear blend skinning of the mesh with one frame's joint globals [J]; returns vertices [V].
std::vector<Eigen::Vector3f> skin_vertices(const SkinnedMesh& mesh,
                                           const std::vector<Eigen::Matrix4f>& globals);

}  // namespace skelmo
