#pragma once
// Joint positions as JSON, in normalized space, with the normalization that maps them back:
// {"fps", "joint_names", "parents", "frames": [L][J][3],
//  "normalization": {"scale", "rotation": [3][3] row-major, "translation": [3]}}
// where normalized = scale * rotation * asset + translation.
#include <nlohmann/json.hpp>
#include <string>

#include "skelmo/asset/normalize.h"
#include "skelmo/asset/skeleton.h"

namespace skelmo {

// {"scale", "rotation": [3][3] row-major, "translation": [3], "maps": "..."}.
nlohmann::json normalization_json(const Normalization& normalization);

std::string joints_json(const Skeleton& skeleton, const JointPositions& positions, float fps,
                        const Normalization& normalization);
void write_joints_json(const std::string& path, const Skeleton& skeleton,
                       const JointPositions& positions, float fps,
                       const Normalization& normalization);

}  // namespace skelmo
