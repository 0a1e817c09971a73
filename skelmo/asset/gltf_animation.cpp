// Animations of an import: every clip's translation, rotation and scale channels, checked
// (targets, samplers, key counts per interpolation) and kept for sampling (gltf_clip.cpp).
#include <algorithm>

#include "skelmo/asset/gltf_source.h"
#include "skelmo/core/error.h"

namespace skelmo {
namespace {

std::string interpolation_name(Interpolation i) {
  return i == Interpolation::step ? "STEP" : i == Interpolation::linear ? "LINEAR" : "CUBICSPLINE";
}

}  // namespace

void parse_animations(GltfSource& s, std::vector<ClipInfo>& infos) {
  const auto& model = s.model;
  for (size_t a = 0; a < model.animations.size(); ++a) {
    const auto& anim = model.animations[a];
    const std::string where =
        s.file + ": animation " + (anim.name.empty() ? std::to_string(a) : "'" + anim.name + "'");
    GltfClip clip;
    clip.name = anim.name;
    int most_keys = 0;
    for (size_t c = 0; c < anim.channels.size(); ++c) {
      const auto& ch = anim.channels[c];
      const std::string at = where + " channel " + std::to_string(c);
      GltfChannel out;
      if (ch.target_path == "weights") continue;  // morph targets: not part of a rig
      if (ch.target_path == "translation")
        out.path = ChannelPath::translation;
      else if (ch.target_path == "rotation")
        out.path = ChannelPath::rotation;
      else if (ch.target_path == "scale")
        out.path = ChannelPath::scale;
      else
        throw InputError(at + ": unknown target path '" + ch.target_path + "'");
      if (ch.target_node < 0 || ch.target_node >= int(model.nodes.size()))
        throw InputError(at + ": target node " + std::to_string(ch.target_node) +
                         " out of range (" + std::to_string(model.nodes.size()) + " nodes)");
      if (ch.sampler < 0 || ch.sampler >= int(anim.samplers.size()))
        throw InputError(at + ": sampler " + std::to_string(ch.sampler) + " out of range (" +
                         std::to_string(anim.samplers.size()) + " samplers)");
      const auto& sampler = anim.samplers[ch.sampler];
      out.node = ch.target_node;
      Keyframes& keys = out.keys;
      if (sampler.interpolation == "LINEAR" || sampler.interpolation.empty())
        keys.interpolation = Interpolation::linear;
      else if (sampler.interpolation == "STEP")
        keys.interpolation = Interpolation::step;
      else if (sampler.interpolation == "CUBICSPLINE")
        keys.interpolation = Interpolation::cubic_spline;
      else
        throw InputError(at + ": unknown interpolation '" + sampler.interpolation + "'");
      keys.rotation = out.path == ChannelPath::rotation;
      keys.width = keys.rotation ? 4 : 3;
      keys.times = read_floats(model, sampler.input, TINYGLTF_TYPE_SCALAR, at + " input");
      keys.values =
          read_floats(model, sampler.output,
                      keys.rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3, at + " output");
      const int K = keys.num_keys();
      if (K == 0) throw InputError(at + ": no keyframes");
      for (int k = 1; k < K; ++k)
        if (!(keys.times[k] > keys.times[k - 1]))
          throw InputError(at + ": keyframe times not increasing at key " + std::to_string(k) +
                           " (" + std::to_string(keys.times[k - 1]) + " then " +
                           std::to_string(keys.times[k]) + ")");
      const int per_key = keys.interpolation == Interpolation::cubic_spline ? 3 : 1;
      const size_t values = keys.values.size() / keys.width;
      if (values != size_t(K) * per_key)
        throw InputError(at + ": " + std::to_string(K) + " keyframe times but " +
                         std::to_string(values) + " " + ch.target_path + " values (" +
                         interpolation_name(keys.interpolation) + " needs " +
                         std::to_string(K * per_key) + ")");
      clip.duration = std::max(clip.duration, keys.end());
      most_keys = std::max(most_keys, K);
      clip.channels.push_back(std::move(out));
    }
    ClipInfo info;
    info.name = anim.name;
    info.index = int(a);
    info.channels = int(clip.channels.size());
    info.keyframes = most_keys;
    info.duration = clip.duration;
    infos.push_back(info);
    s.clips.push_back(std::move(clip));
  }
}

}  // namespace skelmo
