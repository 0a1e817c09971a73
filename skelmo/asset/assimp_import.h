#pragma once
// Rigged files in the formats Assimp reads (FBX, COLLADA, DirectX .x, ...): the file's scene is
// mapped onto a glTF model in memory (its node tree, one skin over every bone of the skinned
// meshes with their offset matrices as inverse bind matrices, weights, UVs, base colours and
// textures, and each animation's keys as glTF channels) and imported by the glTF path
// (import_model in gltf_source.h), so the skeleton, the rest pose, normalization, limits, clips,
// export and every message are those of a glTF file with the same content. Messages name the file
// and the glTF element of that model: `x.fbx: no skin (...)`, `x.fbx: skin 0: 80 joints, ...`.
#include <string>

#include "skelmo/asset/asset.h"

namespace skelmo {

Asset import_assimp(const std::string& path, const ImportOptions& options = {});

// Whether Assimp reads files with this extension (".fbx", any case), and the list of them
// ("3d 3ds ... fbx ... x").
bool assimp_reads(const std::string& extension);
std::string assimp_extensions();

}  // namespace skelmo
