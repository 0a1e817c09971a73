#pragma once
// Actor XMLs (art/actors/**.xml, version 1): groups of variants; a variant may pull in a variant
// file (art/variants/) and names a mesh, textures, props and animations. An actor here is what
// makes one animated character: the first mesh and base texture its groups name (the game picks
// one variant per group at random; the first is always a valid pick) and every animation of every
// variant (the game plays them as alternatives and per state).
#include <string>
#include <vector>

namespace skelmo::zeroad {

class Archive;

struct ActorClip {
  std::string state;  // the actor's animation name: Idle, Walk, Attack_Melee, ...
  std::string file;   // archive entry of the PSA
  float speed = 1;    // the actor's speed attribute / 100 (a multiplier the game combines with
                      // movement speed or attack timing; recorded, not applied)
};

struct Actor {
  std::string entry;             // archive entry of the actor XML
  std::string mesh;              // archive entry of the PMD, or "" when no variant names a mesh
  std::string texture;           // archive entry of the base-colour DDS, or ""
  std::vector<ActorClip> clips;  // in document order, each file once
};

// Archive entries of the game's cached files for the paths actors write.
std::string mesh_entry(const std::string& actor_path);       // skeletal/x.dae
std::string texture_entry(const std::string& actor_path);    // skeletal/x.png or x.dds
std::string animation_entry(const std::string& actor_path);  // quadraped/x.dae
// An entry's file name up to its first dot: art/animation/quadraped/fox_walk.dae.cached.psa ->
// fox_walk (character and clip names).
std::string entry_stem(const std::string& entry);

// InputError naming the entry when the XML does not parse or variant files nest deeper than 8
// (or in a cycle).
Actor read_actor(const Archive& archive, const std::string& entry);

}  // namespace skelmo::zeroad
