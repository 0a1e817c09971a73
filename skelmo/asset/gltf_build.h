#pragma once
// Rigs built in code (the zoo's characters) as glTF: a new model with one node per joint, the
// skinned mesh node at the scene root, and one material per mesh material (its texture embedded
// as PNG). `make_asset` imports that model back, so a built rig is an Asset like any file read
// from disk: export_glb() writes it with a clip, and every importer check applies to it.
#include <string>
#include <vector>

#include "skelmo/asset/asset.h"

namespace skelmo {

struct NamedClip {
  std::string name;
  Motion motion;  // on the rig's skeleton, in its own space
};

// The rig as GLB bytes, with `clips` as its animations (each joint's rotation, the root's
// translation). The mesh's bind data (bind_vertices, inverse_bind) become POSITION and
// inverseBindMatrices; UVs, vertex colours and normals are written when present.
std::vector<unsigned char> build_glb(const std::string& name, const Skeleton& skeleton,
                                     const SkinnedMesh& mesh,
                                     const std::vector<NamedClip>& clips = {});

// The rig as an imported Asset; `name` becomes its path in messages.
Asset make_asset(const std::string& name, const Skeleton& skeleton, const SkinnedMesh& mesh,
                 const ImportOptions& options = {});

}  // namespace skelmo
