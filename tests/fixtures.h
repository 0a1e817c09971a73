#pragma once
// Motions and videos made in code that the tests of several areas share (fit, eval, sample).
#include "skelmo/asset/motion.h"
#include "skelmo/render/framing.h"
#include "skelmo/render/video.h"
#include "skelmo/zoo/character.h"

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
inline render::Video framed_video(const zoo::Character& character, const Motion& motion, int size) {
  render::VideoOptions vo;
  vo.frames = motion.frames;
  vo.size = size;
  vo.fov_y_degrees = render::framed_fov_degrees(character.skeleton.rest_positions(), vo.distance);
  return render::render_video(character.mesh, character.skeleton, motion, vo);
}

}  // namespace skelmo::test
