#pragma once
// What the sampler writes for one motion, each file to a temporary name renamed into place:
//   animated.glb  the asset (its mesh, skin, materials) with the new clip "skelmo"
//   motion.bvh    the same motion as BVH (normalized units)
//   joints.json   global joint positions [F, J, 3] in normalized space with the normalization
//                 that maps them back to the asset's space (asset/joints_json.h)
// and the preview: the normalized driving video | the asset skinned with the motion, seen from
// the protocol's front camera | the skeleton. torch-free.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "skelmo/asset/asset.h"

namespace skelmo::sample {

inline constexpr const char* kClipName = "skelmo";

// `motion` (normalized space, the asset's skeleton) -> dir/animated.glb and dir/motion.bvh;
// `joints` [F, J, 3] -> dir/joints.json. `dir` must exist.
void write_motion_files(const std::string& dir, const Asset& asset, const Motion& motion,
                        const JointPositions& joints);

// Preview frames [F], each 3 * size wide: `driving` [F] (scaled to size) | the asset rendered
// with `motion` | the skeleton: the exported bones (`motion`, in colour) over the model's
// generated joints (`generated` [F, J, 3], grey).
std::vector<cv::Mat> preview_frames(const Asset& asset, const std::vector<cv::Mat>& driving,
                                    const Motion& motion, const JointPositions& generated,
                                    int size = 256);

}  // namespace skelmo::sample
