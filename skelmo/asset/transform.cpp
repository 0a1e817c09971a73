#include "skelmo/asset/transform.h"

#include <Eigen/SVD>

namespace skelmo {

Eigen::Matrix4f Transform::matrix() const {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = rotation.normalized().toRotationMatrix() * scale.asDiagonal();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Transform Transform::from_matrix(const Eigen::Matrix4f& m) {
  Transform t;
  t.translation = m.topRightCorner<3, 1>();
  Eigen::Matrix3f a = m.topLeftCorner<3, 3>();
  for (int i = 0; i < 3; ++i) t.scale[i] = a.col(i).norm();
  if (a.determinant() < 0) t.scale[0] = -t.scale[0];
  Eigen::Matrix3f r = a;
  for (int i = 0; i < 3; ++i)
    if (t.scale[i] != 0) r.col(i) /= t.scale[i];
  // Orthonormalize: exact for T*R*S matrices, the nearest rotation for sheared ones.
  Eigen::JacobiSVD<Eigen::Matrix3f> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3f rot = svd.matrixU() * svd.matrixV().transpose();
  if (rot.determinant() < 0) rot = Eigen::Matrix3f::Identity();  // degenerate (zero scale)
  t.rotation = Eigen::Quaternionf(rot).normalized();
  return t;
}

Eigen::Matrix4f rotation_matrix(float angle, const Eigen::Vector3f& axis) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = Eigen::AngleAxisf(angle, axis.normalized()).toRotationMatrix();
  return m;
}

}  // namespace skelmo
