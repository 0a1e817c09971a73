#include <cstring>

#include "skelmo/asset/assimp_scene.h"
#include "skelmo/core/log.h"

namespace skelmo::assimp {
namespace {

// Ticks per second when a file gives none (mTicksPerSecond == 0, "not specified" in anim.h): 25,
// the rate Assimp's viewer and the usual Assimp animation players assume.
constexpr double kDefaultTicksPerSecond = 25;

// One sampler and channel for a key track: times in seconds (keys at or before the previous
// key's time dropped, as glTF needs increasing times), each key's values appended by `value`.
template <class Key, class Value>
void add_track(Builder& b, tinygltf::Animation& animation, int node, const char* path,
               const Key* keys, unsigned count, double ticks_per_second, Value value) {
  std::vector<float> times, values;
  for (unsigned k = 0; k < count; ++k) {
    const float t = float(keys[k].mTime / ticks_per_second);
    if (!times.empty() && !(t > times.back())) continue;
    times.push_back(t);
    value(keys[k], values);
  }
  if (times.empty()) return;
  const int input =
      b.w.accessor(times, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, 1, 0, true);
  const bool rotation = std::strcmp(path, "rotation") == 0;
  const int output =
      b.w.accessor(values, TINYGLTF_COMPONENT_TYPE_FLOAT,
                   rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3, rotation ? 4 : 3, 0);
  add_linear_channel(animation, input, output, node, path);
}

}  // namespace

// Every animation's node channels (mesh morph channels are not skeleton motion: left out).
void add_animations(Builder& b) {
  auto vec3 = [](const aiVectorKey& k, std::vector<float>& out) {
    out.insert(out.end(), {k.mValue.x, k.mValue.y, k.mValue.z});
  };
  auto quat = [](const aiQuatKey& k, std::vector<float>& out) {
    aiQuaternion q = k.mValue;
    q.Normalize();
    out.insert(out.end(), {q.x, q.y, q.z, q.w});
  };
  for (unsigned a = 0; a < b.scene.mNumAnimations; ++a) {
    const aiAnimation& source = *b.scene.mAnimations[a];
    const double tps = source.mTicksPerSecond > 0 ? source.mTicksPerSecond : kDefaultTicksPerSecond;
    tinygltf::Animation animation;
    animation.name = source.mName.C_Str();
    for (unsigned c = 0; c < source.mNumChannels; ++c) {
      const aiNodeAnim& ch = *source.mChannels[c];
      const auto it = b.node_of_name.find(ch.mNodeName.C_Str());
      if (it == b.node_of_name.end()) {
        log::get("asset")->warn("{}: animation {} channel {}: no node '{}': left out", b.path, a, c,
                                ch.mNodeName.C_Str());
        continue;
      }
      add_track(b, animation, it->second, "translation", ch.mPositionKeys, ch.mNumPositionKeys, tps,
                vec3);
      add_track(b, animation, it->second, "rotation", ch.mRotationKeys, ch.mNumRotationKeys, tps,
                quat);
      add_track(b, animation, it->second, "scale", ch.mScalingKeys, ch.mNumScalingKeys, tps, vec3);
    }
    if (!animation.channels.empty()) b.model.animations.push_back(animation);
  }
}

}  // namespace skelmo::assimp
