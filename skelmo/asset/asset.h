#pragma once
// A rigged asset as SkelMo uses it: skeleton, skinned mesh and the clips of the file, all in
// normalized space (normalize.h), plus what export needs of the original file, held opaquely.
#include <memory>
#include <string>
#include <vector>

#include "skelmo/asset/mesh.h"
#include "skelmo/asset/motion.h"
#include "skelmo/asset/normalize.h"
#include "skelmo/asset/skeleton.h"

namespace skelmo {

struct DataConfig;

// Limits and choices of one import; the CLI fills them from Config.data.
struct ImportOptions {
  int max_joints = 64;        // data.max_joints
  int max_vertices = 500000;  // data.max_vertices
  float fps = 24;             // data.fps: the rate clips are resampled to
  float yaw_degrees = 0;      // extra rotation about +Y for assets whose front is not +Z
  bool normalize = true;      // false: keep the asset's own space (scale 1, no offset)
};
ImportOptions import_options(const DataConfig& data);

struct ClipInfo {
  std::string name;  // "" when the file gives none
  int index = 0;
  int channels = 0;
  int keyframes = 0;            // the most keys of any channel
  float duration = 0;           // seconds, from t = 0 to the last key
  int frames(float fps) const;  // frames when resampled to fps (0 for a zero-length clip)
};

// The parsed file behind an asset (tinygltf's model and the node bookkeeping), internal to
// skelmo/asset; see gltf_source.h.
struct GltfSource;

struct Asset {
  std::string path;
  Skeleton skeleton;  // normalized space
  SkinnedMesh mesh;   // normalized space (rest vertices), bind data in the asset's own space
  Normalization normalization;
  std::vector<ClipInfo> clips;
  std::vector<int> joint_nodes;  // [J] the glTF node of each joint; -1 for an added common root
  std::shared_ptr<const GltfSource> source;
};

}  // namespace skelmo
