#pragma once
// Normalization (paper Sec. 3): the rest pose's bounding box is centred at the origin and scaled
// so that its largest side is 1; front = +Z, up = +Y (glTF's axes, with an optional extra yaw for
// assets whose front is known to differ). The transform is recorded so that results can be mapped
// back to the asset's space: normalized = scale * rotation * asset + translation.
#include <vector>

#include "skelmo/asset/mesh.h"
#include "skelmo/asset/skeleton.h"

namespace skelmo {

struct Normalization {
  float scale = 1;
  Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();
  Eigen::Vector3f translation = Eigen::Vector3f::Zero();

  Eigen::Matrix4f matrix() const;   // asset -> normalized
  Eigen::Matrix4f inverse() const;  // normalized -> asset
};

// The normalization of points [V] (rest-pose vertices, or joints when there is no mesh), after a
// rotation of `yaw_degrees` about +Y.
Normalization compute_normalization(const std::vector<Eigen::Vector3f>& points,
                                    float yaw_degrees = 0);

// Moves a skeleton and its mesh into normalized space: the root's rest transform is premultiplied
// (every other local stays), rest vertices and normals are transformed; the bind data stays.
void apply_normalization(const Normalization& n, Skeleton& skeleton, SkinnedMesh& mesh);

}  // namespace skelmo
