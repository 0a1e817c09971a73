#include "skelmo/asset/joints_json.h"

#include <nlohmann/json.hpp>

#include "skelmo/core/files.h"

namespace skelmo {

std::string joints_json(const Skeleton& skeleton, const JointPositions& positions, float fps,
                        const Normalization& normalization) {
  nlohmann::json j;
  j["fps"] = fps;
  j["joint_names"] = skeleton.names;
  j["parents"] = skeleton.parents;
  auto frames = nlohmann::json::array();
  for (int f = 0; f < positions.frames; ++f) {
    auto frame = nlohmann::json::array();
    for (int k = 0; k < positions.joints; ++k) {
      const auto p = positions.at(f, k);
      frame.push_back({p.x(), p.y(), p.z()});
    }
    frames.push_back(std::move(frame));
  }
  j["frames"] = std::move(frames);
  j["normalization"] = normalization_json(normalization);
  return j.dump() + "\n";
}

nlohmann::json normalization_json(const Normalization& n) {
  auto rotation = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    rotation.push_back({n.rotation(r, 0), n.rotation(r, 1), n.rotation(r, 2)});
  return {{"scale", n.scale},
          {"rotation", rotation},
          {"translation", {n.translation.x(), n.translation.y(), n.translation.z()}},
          {"maps", "normalized = scale * rotation * asset + translation"}};
}

void write_joints_json(const std::string& path, const Skeleton& skeleton,
                       const JointPositions& positions, float fps,
                       const Normalization& normalization) {
  write_file_atomic(path, joints_json(skeleton, positions, fps, normalization));
}

}  // namespace skelmo
