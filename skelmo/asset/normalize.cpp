#include "skelmo/asset/normalize.h"

#include <cmath>

namespace skelmo {

Eigen::Matrix4f Normalization::matrix() const {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = scale * rotation;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Eigen::Matrix4f Normalization::inverse() const {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = rotation.transpose() / scale;
  m.topRightCorner<3, 1>() = -(rotation.transpose() * translation) / scale;
  return m;
}

Normalization compute_normalization(const std::vector<Eigen::Vector3f>& points, float yaw_degrees) {
  Normalization n;
  n.rotation = Eigen::AngleAxisf(yaw_degrees * float(M_PI) / 180, Eigen::Vector3f::UnitY())
                   .toRotationMatrix();
  if (points.empty()) return n;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY), hi = -lo;
  for (const auto& p : points) {
    const Eigen::Vector3f r = n.rotation * p;
    lo = lo.cwiseMin(r);
    hi = hi.cwiseMax(r);
  }
  const float side = (hi - lo).maxCoeff();
  n.scale = side > 0 ? 1 / side : 1;
  n.translation = -n.scale * (lo + hi) / 2;
  return n;
}

void apply_normalization(const Normalization& n, Skeleton& skeleton, SkinnedMesh& mesh) {
  const Eigen::Matrix4f m = n.matrix();
  if (!skeleton.rest_local.empty())
    skeleton.rest_local[0] = Transform::from_matrix(m * skeleton.rest_local[0].matrix());
  for (auto& v : mesh.vertices) v = (m * v.homogeneous()).head<3>();
  for (auto& v : mesh.normals) v = n.rotation * v;
}

}  // namespace skelmo
