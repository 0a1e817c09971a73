#pragma once
// A procedural character (the synthetic dataset's source, standing in for the paper's rigged
// assets, Sec. 3): a skeleton with meaningful joint names and a semantic part per joint, and a
// skinned, textured mesh, in normalized space (rest-pose bounding box centred at the origin,
// largest side 1, facing +Z, up +Y, the character's left at +X). Rest local rotations are the
// identity, so rest global frames are world-aligned.
#include <cstdint>
#include <string>
#include <vector>

#include "skelmo/asset/motion.h"
#include "skelmo/core/enum.h"

namespace skelmo::zoo {

// Morphology families of the zoo.
SKELMO_ENUM(Family, humanoid, stylized, quadruped, bird, insect, spider, snake, fish, tentacled,
            fantastical)
// Semantic body parts; each has its own band of the character's texture atlas.
SKELMO_ENUM(Part, torso, head, neck, arm, leg, wing, tail, fin, tentacle)

// A chain of joints with one role, from its base (attached to the body) to its tip.
struct Limb {
  Part part = Part::torso;
  int side = 0;             // +1 left (+X), -1 right, 0 centre
  int index = 0;            // position among limbs of this part and side, front (or top) first
  std::vector<int> joints;  // parent to child
  // Legs only: index into `joints` of the joint that touches the ground (the IK end effector);
  // the two joints before it are the upper and lower bone, and any joint before those swings
  // about the vertical (an insect's coxa).
  int contact = -1;
};

struct Character {
  std::string name;
  Family family = Family::snake;
  Skeleton skeleton;
  SkinnedMesh mesh;
  std::vector<Part> parts;  // [J]
  std::vector<Limb> limbs;  // the spine (part torso) first
  float ground = 0;         // rest height of the contact joints (the ground plane in the rest pose)

  // Joints that touch the ground in gaits (feet), one per leg, in `limbs` order.
  std::vector<int> contacts() const;
  // Limbs of one part.
  std::vector<const Limb*> limbs_of(Part part) const;
};

// A character of `family`, every choice (proportions, joint counts, colours, patterns) drawn from
// `seed`: the same seed gives a bit-identical character.
Character make_character(Family family, uint64_t seed);

// A standing worm: a vertical chain of `joints` joints wrapped in a textured tube of about
// `triangles` triangles. The renderer benchmark's asset.
Character worm(int joints, int triangles);

// Every non-root joint swings about the view axis and the vertical, a wave travelling up the chain.
Motion wave_motion(const Skeleton& skeleton, int frames, float fps, float amplitude = 0.35f);

}  // namespace skelmo::zoo
