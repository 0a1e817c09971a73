#include "skelmo/zoo/character.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "skelmo/core/error.h"

#include "skelmo/zoo/builder.h"
#include "skelmo/zoo/tube.h"

namespace skelmo::zoo {

std::vector<int> Character::contacts() const {
  std::vector<int> feet;
  for (const Limb& l : limbs)
    if (l.part == Part::leg && l.contact >= 0) feet.push_back(l.joints[l.contact]);
  return feet;
}

std::vector<const Limb*> Character::limbs_of(Part part) const {
  std::vector<const Limb*> out;
  for (const Limb& l : limbs)
    if (l.part == part) out.push_back(&l);
  return out;
}

Character make_character(Family family, uint64_t seed) {
  switch (family) {
    case Family::humanoid:
    case Family::stylized:
    case Family::fantastical:
      return make_humanoid(seed, family);
    case Family::quadruped:
      return make_quadruped(seed);
    case Family::bird:
      return make_bird(seed);
    case Family::insect:
      return make_insect(seed);
    case Family::spider:
      return make_spider(seed);
    case Family::snake:
      return make_snake(seed);
    case Family::fish:
      return make_fish(seed);
    case Family::tentacled:
      return make_tentacled(seed);
  }
  throw Error("zoo: unknown family " + std::to_string(int(family)));
}

Character worm(int joints, int triangles) {
  Character c;
  c.name = "worm";
  c.family = Family::snake;
  const float length = 1.0f, step = length / float(joints - 1);
  for (int j = 0; j < joints; ++j) {
    c.skeleton.names.push_back(j == 0 ? "root" : "segment_" + std::to_string(j));
    c.skeleton.parents.push_back(j - 1);
    Transform t;
    t.translation = j == 0 ? Eigen::Vector3f(0, -0.5f * length, 0) : Eigen::Vector3f(0, step, 0);
    c.skeleton.rest_local.push_back(t);
    c.parts.push_back(Part::torso);
  }
  c.limbs.push_back({Part::torso, 0, 0, {}, -1});
  std::vector<int> chain(joints);
  for (int j = 0; j < joints; ++j) chain[j] = j;
  c.limbs[0].joints = chain;
  // Triangles of a tube: 2 * segments * (rings - 1) + 2 * segments (caps), with rings = bones * k
  // + 1.
  TubeOptions o;
  o.radius = 0.09f;
  o.end_radius = 0.05f;
  o.segments = 48;
  o.rings_per_bone = std::max(1, (triangles / (2 * o.segments) - 1) / (joints - 1));
  add_tube(c.mesh, c.skeleton, chain, o);

  // Stripes along the body and a checker around it, so motion is visible in every frame.
  Material m;
  m.name = "worm_skin";
  m.texture = cv::Mat(256, 256, CV_8UC3);
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) {
      const bool band = (y / 16) % 2 == 0, check = ((x / 32) + (y / 32)) % 2 == 0;
      m.texture.at<cv::Vec3b>(y, x) =
          band ? (check ? cv::Vec3b(220, 120, 40) : cv::Vec3b(240, 200, 90))
               : cv::Vec3b(60, 140, 200);
    }
  c.mesh.materials = {m};
  c.ground = -0.5f * length;
  c.mesh.bind_to_rest(c.skeleton.rest_global());
  return c;
}

Motion wave_motion(const Skeleton& skeleton, int frames, float fps, float amplitude) {
  Motion m = Motion::rest(skeleton, frames, fps);
  for (int l = 0; l < frames; ++l)
    for (int j = 1; j < skeleton.num_joints(); ++j) {
      const float phase = 2.0f * float(M_PI) * (float(l) / 24.0f - 0.15f * float(j));
      m.rotation(l, j) =
          Eigen::AngleAxisf(amplitude * std::sin(phase), Eigen::Vector3f::UnitZ()) *
          Eigen::AngleAxisf(0.5f * amplitude * std::cos(phase), Eigen::Vector3f::UnitY()) *
          skeleton.rest_local[j].rotation;
    }
  return m;
}

}  // namespace skelmo::zoo
