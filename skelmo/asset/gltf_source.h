#pragma once
// Internal to skelmo/asset: the parsed glTF file behind an Asset. Includes tinygltf, so only the
// glTF .cpp files include this header.
#include <tiny_gltf.h>

#include <filesystem>
#include <limits>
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

// The checks and steps of import_gltf after the file is parsed, on a model parsed or built in
// code: `path` is the file it stands for, named in every message.
Asset import_model(const std::string& path, tinygltf::Model model, const ImportOptions& options);

// Why the file at `path` may not be read as part of an asset whose canonical folder is `folder`
// ("" when it may): the rule glTF uris follow, for every file an asset refers to.
std::string confinement_problem(const std::filesystem::path& folder, const std::string& path);
// The asset's canonical folder, as confinement_problem takes it.
std::filesystem::path asset_folder(const std::string& path);

// The bytes of an asset file: a regular, non-empty file within run.limits.file_bytes, or an
// InputError naming it.
std::vector<unsigned char> read_asset_bytes(const std::string& path);
// The same checks without reading (for importers that open the file themselves).
void check_asset_file(const std::string& path);

constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

// Appends views and accessors to one buffer (models built in code: gltf_build.cpp,
// assimp_import.cpp). `data` is the model's buffer 0.
struct ModelWriter {
  tinygltf::Model& model;
  std::vector<unsigned char>& data;

  int view(const void* bytes, size_t size, int target) {
    while (data.size() % 4) data.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = data.size();
    v.byteLength = size;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(bytes);
    data.insert(data.end(), p, p + size);
    model.bufferViews.push_back(v);
    return int(model.bufferViews.size()) - 1;
  }

  template <class T>
  int accessor(const std::vector<T>& values, int component, int type, int width, int target,
               bool bounds = false) {
    tinygltf::Accessor a;
    a.bufferView = view(values.data(), values.size() * sizeof(T), target);
    a.componentType = component;
    a.type = type;
    a.count = values.size() / width;
    if (bounds) {  // POSITION must carry min and max
      a.minValues.assign(width, std::numeric_limits<double>::infinity());
      a.maxValues.assign(width, -std::numeric_limits<double>::infinity());
      for (size_t i = 0; i < values.size(); ++i) {
        a.minValues[i % width] = std::min<double>(a.minValues[i % width], values[i]);
        a.maxValues[i % width] = std::max<double>(a.maxValues[i % width], values[i]);
      }
    }
    model.accessors.push_back(a);
    return int(model.accessors.size()) - 1;
  }
};

// Appends a LINEAR sampler over the accessors `input` (times) and `output` (values) and the
// channel by which it drives `node`'s `path` ("translation", "rotation", "scale").
inline void add_linear_channel(tinygltf::Animation& animation, int input, int output, int node,
                               const char* path) {
  tinygltf::AnimationSampler sampler;
  sampler.input = input;
  sampler.output = output;
  sampler.interpolation = "LINEAR";
  animation.samplers.push_back(sampler);
  tinygltf::AnimationChannel channel;
  channel.sampler = int(animation.samplers.size()) - 1;
  channel.target_node = node;
  channel.target_path = path;
  animation.channels.push_back(channel);
}

}  // namespace skelmo
