#pragma once
// The zoo's motion library: gaits with phase-correct limb coordination (walk, trot, gallop, crawl
// with metachronal waves, slither, swim, flap) and actions (jump, turn, wave/reach, look around,
// idle breathing, strike), each with a root trajectory and speed, amplitude and style drawn from
// a seed. Legged motions solve each leg by IK every frame, so a stance foot stays exactly on its
// ground contact point while the body moves (no foot sliding).
#include <cstdint>
#include <vector>

#include "skelmo/zoo/character.h"

namespace skelmo::zoo {

SKELMO_ENUM(MotionKind, walk, trot, gallop, crawl, slither, swim, flap, jump, turn, wave,
            look_around, idle, strike)

// The kinds a family's characters can perform (its motion library).
const std::vector<MotionKind>& motions_for(Family family);
// Gaits that move over the ground on legs: their stance feet must stay planted.
bool is_legged_gait(MotionKind kind);

// `frames` frames at `fps` of `kind` on `character`, everything drawn from `seed` (the same seed
// gives a bit-identical motion). The character moves at most about half a unit over 40 frames
// and stays near the origin. Throws InputError for a kind not in motions_for(family) or
// frames < 1 or fps <= 0.
Motion make_motion(const Character& character, MotionKind kind, uint64_t seed, int frames = 40,
                   float fps = 24);

// Per frame and contact joint (character.contacts() order): 1 where the joint is within
// `tolerance` of the ground height (character.ground). [L * C] frame-major.
std::vector<uint8_t> foot_contacts(const Character& character, const JointPositions& positions,
                                   float tolerance = 0.003f);

}  // namespace skelmo::zoo
