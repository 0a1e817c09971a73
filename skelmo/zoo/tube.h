#pragma once
// Tubes swept along chains of bones and ellipsoids around joints: the building blocks of
// procedural characters' bodies, limbs, tails and tentacles. Tube rings follow the rest pose with
// rotation-minimizing frames (no twist), UVs run around (u) and along (v) the tube, and skin
// weights blend smoothly between a bone's joint and its parent's near each joint, so bends do not
// crease. Faces are counter-clockwise seen from outside (glTF front faces).
#include <vector>

#include "skelmo/asset/mesh.h"
#include "skelmo/asset/skeleton.h"

namespace skelmo::zoo {

struct TubeOptions {
  float radius = 0.05f;      // at the chain's start
  float end_radius = -1;     // at its end; < 0: same as radius
  std::vector<float> radii;  // per chain joint [chain size]; replaces radius/end_radius if set
  int segments = 16;         // vertices around a ring
  int rings_per_bone = 4;    // rings from one joint to the next
  int material = 0;          // face material of the tube
  // Elliptic cross-section: radius factors along the ring's first axis (the start `reference`
  // projected off the first bone, or any perpendicular when zero) and its second axis.
  Eigen::Vector2f section{1.0f, 1.0f};
  Eigen::Vector3f reference = Eigen::Vector3f::Zero();
  float cap = 0.0f;  // end caps bulge out by cap * radius (0: flat)
};

// Adds a closed tube around the bones of `chain` (joint indices, each the parent of the next) to
// `mesh` at the skeleton's rest pose. A bone a -> b is skinned to joint a (a's rotation moves it).
void add_tube(SkinnedMesh& mesh, const Skeleton& skeleton, const std::vector<int>& chain,
              const TubeOptions& options);

struct EllipsoidOptions {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();  // rest-pose world space
  Eigen::Vector3f radii{0.05f, 0.05f, 0.05f};        // along world x, y, z
  int joint = 0;                                     // skinned fully to this joint
  int segments = 16, rings = 8;
  int material = 0;
};

// Adds a closed ellipsoid (poles on the world y axis; u around, v from top to bottom).
void add_ellipsoid(SkinnedMesh& mesh, const EllipsoidOptions& options);

}  // namespace skelmo::zoo
