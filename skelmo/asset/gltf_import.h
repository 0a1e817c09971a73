#pragma once
// glTF 2.0 import (.glb and .gltf, through tinygltf): one skinned, textured mesh, its skeleton and
// the file's clips, normalized (normalize.h). Every problem with the file is an InputError naming
// the file and the element, e.g. `Fox.glb: skin 0 joint 7: parent cycle through node 12`.
#include <string>

#include "skelmo/asset/asset.h"

namespace skelmo {

// The skeleton is the chosen skin's joints (the skin used by the most mesh vertices), with
// non-joint nodes between joints collapsed into the child's rest transform. When the skin's joints
// form several trees, their nearest common ancestor node becomes the root joint (or, when they
// share none, an added joint "root" at the origin). All meshes and primitives skinned with that
// skin are merged; unskinned meshes under a joint node are rigidly skinned to that joint; other
// meshes are left out (and logged).
Asset import_gltf(const std::string& path, const ImportOptions& options = {});

}  // namespace skelmo
