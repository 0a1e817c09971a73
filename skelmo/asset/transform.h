#pragma once
// A joint's or node's local transform as translation, rotation and scale (glTF's TRS), with the
// conversions to and from 4x4 matrices. Matrices are column-vector convention: p' = M p.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace skelmo {

struct Transform {
  Eigen::Vector3f translation = Eigen::Vector3f::Zero();
  Eigen::Quaternionf rotation = Eigen::Quaternionf::Identity();
  Eigen::Vector3f scale = Eigen::Vector3f::Ones();

  // T * R * S, as glTF composes a node's TRS.
  Eigen::Matrix4f matrix() const;
  // Splits an affine matrix into T, R, S. A matrix with shear has no exact TRS: the rotation is
  // the nearest one (polar decomposition) and the scale the column lengths. A mirroring matrix
  // gets a negative x scale.
  static Transform from_matrix(const Eigen::Matrix4f& m);
};

// Rotation by `angle` radians about `axis`, as a 4x4 matrix.
Eigen::Matrix4f rotation_matrix(float angle, const Eigen::Vector3f& axis);

}  // namespace skelmo
