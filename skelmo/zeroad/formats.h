#pragma once
// The game's binary art formats (Wildfire Games wiki, "PMD File Format" v4 and "PSA File Format"
// v1), little-endian. PMD: a mesh with up to 4 bone influences per vertex and the bones' rest
// states; PSA: per-frame bone states. A bone state is a model-space rigid transform
// (translation * rotation); bones have no names, their index is their depth-first place in the
// standard skeleton (skeletons.h). Readers check every count against the bytes before reading.
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace skelmo::zeroad {

struct BoneState {
  Eigen::Vector3f translation = Eigen::Vector3f::Zero();
  Eigen::Quaternionf rotation = Eigen::Quaternionf::Identity();
  // The model-space transform translation * rotation. [4x4]
  Eigen::Matrix4f matrix() const;
};

constexpr uint8_t kNoBone = 0xFF;  // an unused influence slot

struct PmdVertex {
  Eigen::Vector3f position, normal;  // model space, in the rest pose
  Eigen::Vector2f uv;                // the first UV set (the game's V points up)
  uint8_t bones[4] = {kNoBone, kNoBone, kNoBone, kNoBone};
  float weights[4] = {0, 0, 0, 0};
};

struct PmdPropPoint {
  std::string name;
  BoneState offset;  // relative to the bone
  uint8_t bone = kNoBone;
};

struct Pmd {
  std::vector<PmdVertex> vertices;             // [V]
  std::vector<std::array<uint16_t, 3>> faces;  // [F]
  std::vector<BoneState> rest;                 // [B]
  std::vector<PmdPropPoint> props;
  int uv_sets = 1;
};

struct Psa {
  std::string name;
  float frame_length_ms = 1000.0f / 30;  // the converter writes 30 fps
  int bones = 0, frames = 0;
  std::vector<BoneState> states;  // [frames * bones], frame-major
  const BoneState& at(int frame, int bone) const { return states[size_t(frame) * bones + bone]; }
};

// Throw InputError("<where>: ...") naming the field that is wrong.
Pmd read_pmd(const std::string& bytes, const std::string& where);
Psa read_psa(const std::string& bytes, const std::string& where);

// The writers make test fixtures and fuzz seeds (the game's own converter writes the real files).
std::string write_pmd(const Pmd& pmd);
std::string write_psa(const Psa& psa);

}  // namespace skelmo::zeroad
