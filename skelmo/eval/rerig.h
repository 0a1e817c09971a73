#pragma once
// Re-rigged skeletons for the Table 3 analogue (paper Sec. 5.3, "re-rigged skeletons"): the same
// mesh bound to another skeleton, so that methods can be compared in vertex space against the
// ground-truth rig's animation. torch-free.
#include "skelmo/asset/mesh.h"
#include "skelmo/asset/skeleton.h"

namespace skelmo::eval {

struct Rig {
  Skeleton skeleton;
  SkinnedMesh mesh;
};

// Sparser chains: along every chain (joints with exactly one child), every second joint is
// removed (remove_joint: the others keep their rest transforms), and its skin weights go to the
// nearest kept ancestor. The rest pose skins to the same vertices; the root and the end joints
// stay. A skeleton without such joints comes back unchanged.
Rig sparser_rig(const Skeleton& skeleton, const SkinnedMesh& mesh);

}  // namespace skelmo::eval
