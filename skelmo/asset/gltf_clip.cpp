#include "skelmo/asset/gltf_clip.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "skelmo/asset/gltf_source.h"
#include "skelmo/core/error.h"
#include "skelmo/core/limits.h"

namespace skelmo {
namespace {}  // namespace

int ClipInfo::frames(float fps) const {
  if (!(duration > 0) || !(fps > 0)) return 0;
  return int(std::min(std::floor(double(duration) * fps + 1e-3), 1e9)) + 1;
}

int find_clip(const Asset& asset, const std::string& name_or_index) {
  if (asset.clips.empty()) throw InputError(asset.path + ": no animations");
  for (const auto& c : asset.clips)
    if (c.name == name_or_index) return c.index;
  const bool number =
      !name_or_index.empty() && std::all_of(name_or_index.begin(), name_or_index.end(),
                                            [](unsigned char c) { return std::isdigit(c); });
  if (number && name_or_index.size() < 9 && std::stoi(name_or_index) < int(asset.clips.size()))
    return std::stoi(name_or_index);
  std::string known;
  for (const auto& c : asset.clips)
    known += (known.empty() ? "" : ", ") + std::to_string(c.index) + " '" + c.name + "'";
  throw InputError(asset.path + ": no animation '" + name_or_index + "' (clips: " + known + ")");
}

Motion sample_clip(const Asset& asset, int clip, float fps, JointPositions* exact) {
  if (!asset.source) throw Error(asset.path + ": asset has no glTF source to sample clips from");
  const GltfSource& s = *asset.source;
  if (clip < 0 || clip >= int(s.clips.size()))
    throw InputError(asset.path + ": animation " + std::to_string(clip) + " out of range (" +
                     std::to_string(s.clips.size()) + " animations)");
  const GltfClip& c = s.clips[clip];
  const std::string where =
      asset.path + ": animation " + (c.name.empty() ? std::to_string(clip) : "'" + c.name + "'");
  if (!(fps > 0)) throw InputError(where + ": frame rate must be positive");
  const int L = asset.clips[clip].frames(fps);
  if (L == 0)
    throw InputError(where + ": zero-length clip (every keyframe at t = 0" +
                     std::string(c.channels.empty() ? ", or no channels" : "") + ")");
  if (L > limits().clip_frames)
    throw InputError(where + ": " + std::to_string(c.duration) + " s is " + std::to_string(L) +
                     " frames at " + std::to_string(fps) +
                     " fps, more than the run.limits.clip_frames limit of " +
                     std::to_string(limits().clip_frames));
  const int J = asset.skeleton.num_joints();
  const Eigen::Matrix4f norm = asset.normalization.matrix();
  Motion m;
  m.fps = fps;
  m.frames = L;
  m.joints = J;
  m.rotations.reserve(size_t(L) * J);
  if (exact) {
    exact->frames = L;
    exact->joints = J;
    exact->xyz.assign(size_t(L) * J * 3, 0.0f);
  }
  std::vector<Eigen::Matrix4f> global(J);
  for (int f = 0; f < L; ++f) {
    const float t = std::min(f / fps, c.duration);
    std::vector<Transform> locals = s.node_rest;
    for (const auto& ch : c.channels) {
      float v[4];
      sample_keyframes(ch.keys, t, v);
      Transform& local = locals[ch.node];
      if (ch.path == ChannelPath::translation)
        local.translation = Eigen::Vector3f(v[0], v[1], v[2]);
      else if (ch.path == ChannelPath::scale)
        local.scale = Eigen::Vector3f(v[0], v[1], v[2]);
      else
        local.rotation = Eigen::Quaternionf(v[3], v[0], v[1], v[2]).normalized();
    }
    const auto node_global = s.node_globals(locals);
    for (int j = 0; j < J; ++j) {
      const int n = asset.joint_nodes[j];
      global[j] = n < 0 ? norm : Eigen::Matrix4f(norm * node_global[n]);
      const int p = asset.skeleton.parents[j];
      const Transform local = Transform::from_matrix(
          p < 0 ? global[j] : Eigen::Matrix4f(global[p].inverse() * global[j]));
      Eigen::Quaternionf q = local.rotation;
      // Keep each joint's quaternions in one hemisphere over time (q and -q are one rotation).
      if (f > 0 && q.dot(m.rotation(f - 1, j)) < 0) q.coeffs() = -q.coeffs();
      m.rotations.push_back(q);
      if (p < 0) m.root_translations.push_back(local.translation);
      if (exact) exact->at(f, j) = global[j].topRightCorner<3, 1>();
    }
  }
  return m;
}

}  // namespace skelmo
