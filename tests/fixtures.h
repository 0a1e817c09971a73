#pragma once
// Motions, videos and an import folder made in code that the tests of several areas share
// (fit, data, eval, sample).
#include <nlohmann/json.hpp>

#include "helpers.h"
#include "skelmo/asset/gltf_build.h"
#include "skelmo/asset/motion.h"
#include "skelmo/render/framing.h"
#include "skelmo/render/video.h"
#include "skelmo/zoo/character.h"
#include "skelmo/zoo/motion.h"

namespace skelmo::test {

// A bending 3-joint worm: the root sways and slides sideways, the middle joint bends, all in
// the image plane of the front camera.
inline Motion bend(const Skeleton& skeleton, int L) {
  Motion m = Motion::rest(skeleton, L, 24);
  for (int l = 0; l < L; ++l) {
    const float s = float(l) / float(L - 1);
    m.root_translations[l] += Eigen::Vector3f(0.15f * s, 0, 0);
    m.rotation(l, 0) = Eigen::AngleAxisf(0.25f * s, Eigen::Vector3f::UnitZ());
    m.rotation(l, 1) = Eigen::AngleAxisf(1.0f * s, Eigen::Vector3f::UnitZ());
  }
  return m;
}

// The protocol's front video of `motion`, framed on the character's rest pose (render/framing.h).
// `extent` > 1 shows that many times the framed extent (the character smaller in the frame).
inline render::Video framed_video(const zoo::Character& character, const Motion& motion, int size,
                                  float extent = 1) {
  render::VideoOptions vo;
  vo.frames = motion.frames;
  vo.size = size;
  vo.fov_y_degrees =
      render::framed_fov_degrees(character.skeleton.rest_positions(), vo.distance, extent);
  return render::render_video(character.mesh, character.skeleton, motion, vo);
}

// An import folder as `skelmo import` writes it: one GLB per character and index.json, each
// character a zoo snake with one 30-frame clip.
inline void write_import(
    const test::TempDir& dir,
    const std::vector<std::pair<std::string, std::string>>& names_and_species) {
  nlohmann::json characters = nlohmann::json::array();
  for (const auto& [name, species] : names_and_species) {
    const zoo::Character c = zoo::make_character(zoo::Family::snake, 3);
    const Motion motion = zoo::make_motion(c, zoo::MotionKind::slither, 3, 30, 24);
    const auto glb = build_glb(name, c.skeleton, c.mesh, {{"slither", motion}});
    dir.write("import/" + name + ".glb", std::string(glb.begin(), glb.end()));
    characters.push_back({{"name", name},
                          {"file", name + ".glb"},
                          {"species", species},
                          {"family", "snakelike"},
                          {"clips", {{{"state", "Walk"}}}}});
  }
  dir.write("import/index.json", nlohmann::json{{"characters", characters}}.dump());
}

}  // namespace skelmo::test
