#pragma once
// The one entry for a user's rigged file: chosen by extension, .glb/.gltf through import_gltf,
// the formats Assimp reads (FBX, COLLADA, ...) through import_assimp, anything else an InputError
// listing the formats read.
#include <string>

#include "skelmo/asset/asset.h"

namespace skelmo {

Asset import_asset(const std::string& path, const ImportOptions& options = {});

// "glb gltf, and through Assimp: 3d 3ds ..." for messages and --help.
std::string readable_formats();

// Whether a folder scan (dataset build --assets) takes files with this extension (".FBX"): glTF
// and the Assimp formats that carry skins (fbx dae x smd md5mesh ms3d b3d iqm), not every
// extension Assimp reads (.xml, .txt, .raw, ... would only be skipped with a warning).
bool rigged_extension(const std::string& extension);

}  // namespace skelmo
