#pragma once
// Animated GLB export: the imported file's mesh, skin and materials, plus one new clip made from a
// Motion (per-joint rotation channels, root translation), in the asset's own space, so that it
// plays in Blender and three.js and passes the Khronos validator with no errors and no warnings.
#include <string>

#include "skelmo/asset/asset.h"

namespace skelmo {

struct GlbExportOptions {
  std::string clip_name = "skelmo";
  bool keep_clips = false;  // also keep the file's own animations (after the new clip)
};

// `motion` is in normalized space (the asset's skeleton); it is mapped back with the recorded
// normalization. The file is written atomically. The file's buffers are merged into the GLB's
// one binary chunk, external images embedded, and skinned mesh nodes moved to the scene root
// (glTF ignores their transforms; the validator warns about skinned meshes below other nodes).
void export_glb(const Asset& asset, const Motion& motion, const std::string& path,
                const GlbExportOptions& options = {});

}  // namespace skelmo
