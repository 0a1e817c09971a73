#include "skelmo/ik/ik.h"

#include <Eigen/SVD>
#include <cmath>
#include <limits>

#include "skelmo/core/error.h"

namespace skelmo::ik {
namespace {

using Eigen::Matrix3f;
using Eigen::Quaternionf;
using Eigen::Vector3f;

// The world rotation that best turns the bone vectors `from` into the directions of `to`
// (weights: bone lengths). One bone: the shortest arc (no twist). Several: Kabsch/Wahba by SVD,
// falling back to the shortest arc of their sum when they are (nearly) collinear.
Quaternionf aim(const std::vector<Vector3f>& from, const std::vector<Vector3f>& to) {
  if (from.size() == 1) return Quaternionf::FromTwoVectors(from[0], to[0]);
  Matrix3f h = Matrix3f::Zero();
  Vector3f from_sum = Vector3f::Zero(), to_sum = Vector3f::Zero();
  for (size_t k = 0; k < from.size(); ++k) {
    const Vector3f target = to[k].normalized() * from[k].norm();
    h += target * from[k].transpose();
    from_sum += from[k];
    to_sum += target;
  }
  Eigen::JacobiSVD<Matrix3f> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vector3f s = svd.singularValues();
  if (s(1) < 1e-6f * std::max(s(0), 1e-12f)) return Quaternionf::FromTwoVectors(from_sum, to_sum);
  Matrix3f d = Matrix3f::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0f : 1.0f;
  return Quaternionf(Matrix3f(svd.matrixU() * d * svd.matrixV().transpose()));
}

// The rotation part of an affine 3x3 (uniform or mild non-uniform scale): nearest rotation.
Matrix3f rotation_of(const Matrix3f& a) {
  Eigen::JacobiSVD<Matrix3f> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3f r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    Matrix3f d = Matrix3f::Identity();
    d(2, 2) = -1;
    r = svd.matrixU() * d * svd.matrixV().transpose();
  }
  return r;
}

// One frame's pose while it is fitted: local rotations and the globals they give.
struct Pose {
  const Skeleton& skeleton;
  std::vector<Quaternionf> rotation;  // [J] absolute local rotations
  Vector3f root;                      // root translation
  std::vector<Matrix3f> linear;       // [J] global rotation-scale
  std::vector<Vector3f> position;     // [J] global position

  void update(int j) {  // globals of joint j from its parent's
    const Transform& rest = skeleton.rest_local[j];
    const Matrix3f local = rotation[j].toRotationMatrix() * rest.scale.asDiagonal();
    const int p = skeleton.parents[j];
    if (p < 0) {
      linear[j] = local;
      position[j] = root;
    } else {
      linear[j] = linear[p] * local;
      position[j] = linear[p] * rest.translation + position[p];
    }
  }
  void update_all() {
    for (int j = 0; j < skeleton.num_joints(); ++j) update(j);
  }
};

}  // namespace

IkResult solve(const Skeleton& skeleton, const JointPositions& targets, float fps,
               const IkOptions& options) {
  const int J = skeleton.num_joints(), L = targets.frames;
  if (targets.joints != J)
    throw InputError("ik: targets have " + std::to_string(targets.joints) +
                     " joints, the skeleton " + std::to_string(J));
  for (size_t i = 0; i < targets.xyz.size(); ++i)
    if (!std::isfinite(targets.xyz[i]))
      throw InputError("ik: the target of joint " + std::to_string(i / 3 % size_t(J)) +
                       " in frame " + std::to_string(i / 3 / size_t(J)) + " is " +
                       std::to_string(targets.xyz[i]) + ", not a finite position");
  const auto children = skeleton.children();

  IkResult result;
  result.motion = Motion::rest(skeleton, L, fps);
  result.positions = targets;
  Pose pose{skeleton, {}, Vector3f::Zero(), std::vector<Matrix3f>(J), std::vector<Vector3f>(J)};
  for (const auto& rest : skeleton.rest_local) pose.rotation.push_back(rest.rotation);
  double error_sum = 0;
  for (int l = 0; l < L; ++l) {
    pose.root = targets.at(l, 0);
    pose.update_all();
    float previous = std::numeric_limits<float>::infinity(), error = 0;
    int it = 0;
    for (; it < options.iterations; ++it) {
      // Top down: aim each joint's bones at its children's targets, from where the joint is now.
      for (int j = 0; j < J; ++j) {
        pose.update(j);
        std::vector<Vector3f> from, to;
        for (int c : children[j]) {
          const Vector3f bone = pose.linear[j] * skeleton.rest_local[c].translation;
          const Vector3f wanted = targets.at(l, c) - pose.position[j];
          if (bone.norm() < 1e-8f || wanted.norm() < 1e-8f) continue;  // zero-length bone
          from.push_back(bone);
          to.push_back(wanted);
        }
        if (from.empty()) continue;
        const Quaternionf delta = aim(from, to);  // world-space
        const int p = skeleton.parents[j];
        const Matrix3f parent = p < 0 ? Matrix3f::Identity() : rotation_of(pose.linear[p]);
        pose.rotation[j] =
            (Quaternionf(Matrix3f(parent.transpose() * delta.toRotationMatrix() * parent)) *
             pose.rotation[j])
                .normalized();
        pose.update(j);
      }
      error = 0;
      for (int j = 0; j < J; ++j) error += (pose.position[j] - targets.at(l, j)).norm();
      error /= float(J);
      if (error < options.tolerance || std::abs(previous - error) < options.tolerance) {
        ++it;
        break;
      }
      previous = error;
    }
    result.max_iterations = std::max(result.max_iterations, it);
    error_sum += error;
    for (int j = 0; j < J; ++j) {
      // Keep each quaternion in the hemisphere of the previous frame's, for interpolation.
      Quaternionf q = pose.rotation[j];
      if (l > 0 && q.dot(result.motion.rotation(l - 1, j)) < 0) q.coeffs() *= -1.0f;
      result.motion.rotation(l, j) = q;
      result.positions.at(l, j) = pose.position[j];
    }
    result.motion.root_translations[l] = pose.root;
  }
  result.mean_error = L > 0 ? float(error_sum / L) : 0.0f;
  return result;
}

}  // namespace skelmo::ik
