#pragma once
// Internal to skelmo/asset: the parsed glTF file behind an Asset. Includes tinygltf, so only the
// glTF .cpp files include this header.
#include <tiny_gltf.h>

#include <string>
#include <vector>

#include "skelmo/asset/animation_sampling.h"
#include "skelmo/asset/asset.h"

namespace skelmo {

enum class ChannelPath { translation, rotation, scale };

struct GltfChannel {
  int node = -1;
  ChannelPath path = ChannelPath::translation;
  Keyframes keys;
};

struct GltfClip {
  std::string name;
  std::vector<GltfChannel> channels;  // translation, rotation, scale channels only
  float duration = 0;
};

struct GltfSource {
  std::string file;
  tinygltf::Model model;
  std::vector<int> node_parent;      // [nodes] -1 for scene roots
  std::vector<int> node_order;       // every node, parents before children
  std::vector<Transform> node_rest;  // [nodes] the node's own TRS (a matrix split)
  std::vector<GltfClip> clips;
  int skin = 0;  // the skin the asset's mesh uses

  // Global transforms of every node [nodes] from their local transforms [nodes].
  std::vector<Eigen::Matrix4f> node_globals(const std::vector<Transform>& locals) const;
};

// Accessor reading with every index, count and range checked; `where` prefixes the error
// ("Fox.glb: mesh 0 primitive 1 POSITION"). Normalized integers become floats in [0, 1] or
// [-1, 1]; non-finite floats are rejected. Returns count * components values.
std::vector<float> read_floats(const tinygltf::Model& model, int accessor, int type,
                               const std::string& where);
std::vector<uint32_t> read_uints(const tinygltf::Model& model, int accessor, int type,
                                 const std::string& where);
int accessor_count(const tinygltf::Model& model, int accessor, const std::string& where);

// Parses and checks every animation of the file into s.clips (gltf_animation.cpp).
void parse_animations(GltfSource& s, std::vector<ClipInfo>& infos);

// Merges every mesh node of the default scene into `mesh` (gltf_mesh.cpp): primitives skinned
// with the chosen skin, and unskinned meshes under a joint node, rigidly bound to that joint.
// `mesh.inverse_bind` [J] must be set; fills everything else, the rest pose included.
// joint_of_node [nodes] (-1: not a joint), rest_global [J], node_global [nodes] at rest.
void merge_meshes(const GltfSource& s, const std::vector<int>& joint_of_node,
                  const std::vector<Eigen::Matrix4f>& rest_global,
                  const std::vector<Eigen::Matrix4f>& node_global, int max_vertices,
                  SkinnedMesh& mesh);

// A node's local TRS; throws on non-finite values.
Transform node_transform(const tinygltf::Node& node, const std::string& where);

}  // namespace skelmo
