#pragma once
// Proportion augmentation of imported characters (data.real_proportions): a training window's
// character with every bone lengthened or shortened, so that some twenty real species teach the
// model more body shapes than their own (a camel is a horse with longer legs and neck). The bones
// of a left/right pair change alike. torch-free.
#include <cstdint>
#include <string>

#include "skelmo/asset/mesh.h"
#include "skelmo/asset/motion.h"
#include "skelmo/asset/skeleton.h"

namespace skelmo::data {

struct Proportioned {
  Skeleton skeleton;
  SkinnedMesh mesh;  // bound to the new rest pose
  Motion motion;     // the same local rotations; root translations in the new normalized space
};

// The name a bone shares with its mirror image: lower case, side words (l, r, left, right) dropped
// ("Bovidae_FrontCalf_left" and "Bovidae_FrontCalf_right" give "bovidae frontcalf").
std::string unsided_name(const std::string& name);

// Each bone (a joint's offset from its parent) scaled by exp(u * spread), u uniform in [-1, 1]
// drawn per unsided name from `seed`. A vertex follows its bones: along a joint's only child it
// stretches with that bone, elsewhere it moves with the joint. The result is normalized again
// (largest rest side 1, centred), the motion's root translations with it. spread 0: unchanged.
Proportioned proportioned(const Skeleton& skeleton, const SkinnedMesh& mesh, const Motion& motion,
                          float spread, uint64_t seed);

}  // namespace skelmo::data
