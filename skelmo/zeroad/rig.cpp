#include "skelmo/zeroad/rig.h"

#include <algorithm>
#include <cmath>

#include "skelmo/core/error.h"

namespace skelmo::zeroad {
namespace {

// The game's left-handed model space -> glTF's right-handed one: z -> -z. A rotation R becomes
// S R S with S = diag(1, 1, -1): the quaternion's x and y parts change sign.
BoneState mirrored(const BoneState& s) {
  BoneState m;
  m.translation = {s.translation.x(), s.translation.y(), -s.translation.z()};
  m.rotation = Eigen::Quaternionf(s.rotation.w(), -s.rotation.x(), -s.rotation.y(), s.rotation.z());
  return m;
}
Eigen::Vector3f mirrored(const Eigen::Vector3f& v) {
  return {v.x(), v.y(), -v.z()};
}

bool is_identity(const BoneState& s) {
  return s.translation.norm() < 1e-6f && std::abs(std::abs(s.rotation.w()) - 1) < 1e-6f;
}

// Every bone's model-space state in one frame, in glTF's frame. [B]
using Pose = std::vector<BoneState>;

// `b`'s translation in `p`'s frame (what a glTF local translation holds).
Eigen::Vector3f local_offset(const Pose& pose, int b, int p) {
  return pose[p].rotation.conjugate() * (pose[b].translation - pose[p].translation);
}

// How far bone b's offset from p strays from the rest pose's over `frames`, as a share of the
// character's size.
float drift(const Pose& rest, const std::vector<Pose>& frames, int b, int p, float size) {
  const Eigen::Vector3f r = local_offset(rest, b, p);
  float worst = 0;
  for (const auto& pose : frames) worst = std::max(worst, (local_offset(pose, b, p) - r).norm());
  return worst / size;
}

// The nearest kept ancestor of each bone (-1: none). [B]
std::vector<int> kept_parents(const std::vector<int>& parents, const std::vector<bool>& keep) {
  std::vector<int> out(parents.size(), -1);
  for (size_t b = 0; b < parents.size(); ++b) {
    int p = parents[b];
    while (p >= 0 && !keep[p]) p = parents[p];
    out[b] = p;
  }
  return out;
}

// The bones to keep: present (not left at identity by the converter everywhere) and followed
// by a vertex, or above one that is; then, while the top bone is followed by no vertex and has
// one kept child, that child becomes the top (so a body's bob is the root's motion). [B]
std::vector<bool> kept_bones(const Pmd& pmd, const Pose& rest,
                             const std::vector<std::vector<Pose>>& clips,
                             const std::vector<int>& parents) {
  const int B = int(pmd.rest.size());
  std::vector<bool> weighted(B, false), present(B, false), keep(B, false);
  for (const auto& v : pmd.vertices)
    for (int k = 0; k < 4; ++k)
      if (v.bones[k] != kNoBone && v.weights[k] > 0) weighted[v.bones[k]] = true;
  for (int b = 0; b < B; ++b) {
    present[b] = !is_identity(rest[b]);
    for (const auto& frames : clips)
      for (const auto& pose : frames) present[b] = present[b] || !is_identity(pose[b]);
  }
  std::vector<bool> below(weighted);  // a weighted bone is in b's subtree
  for (int b = B - 1; b > 0; --b)
    if (parents[b] >= 0 && below[b]) below[parents[b]] = true;
  for (int b = 0; b < B; ++b) keep[b] = (present[b] || weighted[b]) && below[b];
  for (;;) {
    const std::vector<int> parent = kept_parents(parents, keep);
    std::vector<int> tops, children;
    for (int b = 0; b < B; ++b)
      if (keep[b] && parent[b] < 0) tops.push_back(b);
    if (tops.size() != 1 || weighted[tops[0]]) break;
    for (int b = 0; b < B; ++b)
      if (keep[b] && parent[b] == tops[0]) children.push_back(b);
    if (children.size() != 1) break;
    keep[tops[0]] = false;
  }
  return keep;
}

// The worst drift of a kept bone below another kept bone in one clip, and which bone.
std::pair<float, int> worst_drift(const Pose& rest, const std::vector<Pose>& frames,
                                  const std::vector<bool>& keep, const std::vector<int>& parent,
                                  float size) {
  std::pair<float, int> worst{0.0f, -1};
  for (size_t b = 0; b < keep.size(); ++b)
    if (keep[b] && parent[b] >= 0)
      worst = std::max(worst, {drift(rest, frames, int(b), parent[b], size), int(b)});
  return worst;
}

struct Choice {
  const StandardSkeleton* skeleton = nullptr;
  std::vector<bool> keep;
  std::vector<int> parent;  // nearest kept ancestor [B]
  float score = -1;
};

// The candidate whose bones stay rigid: per clip, the share of kept bones that drift at most
// kRigidDrift; the score is that share's median over clips (a clip made for another rig with the
// same bone count does not sink the right tree).
Choice choose_skeleton(const std::string& where, const Pmd& pmd,
                       const std::vector<StandardSkeleton>& skeletons, const Pose& rest,
                       const std::vector<std::vector<Pose>>& clips, float size) {
  const int B = int(pmd.rest.size());
  Choice best;
  std::string tried;
  for (const auto& s : skeletons) {
    if (s.num_bones() != B) continue;
    Choice c;
    c.skeleton = &s;
    c.keep = kept_bones(pmd, rest, clips, s.parents);
    c.parent = kept_parents(s.parents, c.keep);
    std::vector<float> shares;
    for (const auto& frames : clips) {
      if (frames.empty()) continue;
      int edges = 0, rigid = 0;
      for (int b = 0; b < B; ++b)
        if (c.keep[b] && c.parent[b] >= 0) {
          ++edges;
          rigid += drift(rest, frames, b, c.parent[b], size) <= kRigidDrift;
        }
      shares.push_back(edges ? float(rigid) / edges : 1.0f);
    }
    std::sort(shares.begin(), shares.end());
    c.score = shares.empty() ? 1.0f : shares[shares.size() / 2];
    tried += (tried.empty() ? "" : ", ") + s.id + " " + std::to_string(int(100 * c.score)) + "%";
    if (c.score > best.score) best = std::move(c);
  }
  if (!best.skeleton)
    throw InputError(where + ": no standard skeleton has " + std::to_string(B) + " bones");
  if (best.score < kMinRigidShare)
    throw InputError(where + ": no standard skeleton with " + std::to_string(B) +
                     " bones keeps the bone lengths (median share of rigid bones: " + tried + ")");
  return best;
}

// Joint order: kept bones in depth-first order. The kept tree's top bone is the root; other top
// bones go below it (a clip where they move apart from it then drifts).
struct JointMap {
  std::vector<int> bone_of_joint;  // [J]
  std::vector<int> joint_of_bone;  // [B], -1 when dropped
  std::vector<int> parents;        // [J]
};

JointMap map_joints(const Choice& c) {
  JointMap m;
  const int B = int(c.keep.size());
  m.joint_of_bone.assign(B, -1);
  for (int b = 0; b < B; ++b)
    if (c.keep[b]) {
      m.joint_of_bone[b] = int(m.bone_of_joint.size());
      m.bone_of_joint.push_back(b);
    }
  for (int b : m.bone_of_joint)
    m.parents.push_back(c.parent[b] >= 0 ? m.joint_of_bone[c.parent[b]] : -1);
  for (size_t j = 1; j < m.parents.size(); ++j)
    if (m.parents[j] < 0) m.parents[j] = 0;
  return m;
}

SkinnedMesh make_mesh(const std::string& where, const Pmd& pmd, const JointMap& m,
                      const cv::Mat& texture, const std::vector<Eigen::Matrix4f>& rest_global) {
  SkinnedMesh mesh;
  for (const auto& v : pmd.vertices) {
    mesh.vertices.push_back(mirrored(v.position));
    mesh.normals.push_back(mirrored(v.normal));
    mesh.uvs.emplace_back(v.uv.x(), 1 - v.uv.y());  // the game's V points up, glTF's down
    std::vector<std::pair<int, float>> influences;
    for (int k = 0; k < 4; ++k) {
      if (v.bones[k] == kNoBone || v.weights[k] <= 0) continue;
      const int joint = m.joint_of_bone[v.bones[k]];
      auto same = std::find_if(influences.begin(), influences.end(),
                               [&](const auto& x) { return x.first == joint; });
      if (same != influences.end())  // some meshes name a bone in two slots: one influence
        same->second += v.weights[k];
      else
        influences.emplace_back(joint, v.weights[k]);
    }
    if (influences.empty()) influences.emplace_back(0, 1.0f);  // follows the root
    mesh.add_influences(influences);
  }
  for (const auto& f : pmd.faces) mesh.faces.emplace_back(f[0], f[2], f[1]);  // mirrored: rewound
  mesh.face_materials.assign(mesh.faces.size(), 0);
  Material material;
  material.name = where;
  material.texture = texture;
  mesh.materials.push_back(material);
  mesh.bind_to_rest(rest_global);
  return mesh;
}

// The clip as a Motion on the rig: each joint's rotation against its parent, the root's
// translation; a kept bone's offset stays the rest pose's (rigid bones). [frames]
Motion make_motion(const std::vector<Pose>& frames, const JointMap& m, const Skeleton& skeleton,
                   float fps) {
  Motion motion;
  motion.fps = fps;
  motion.frames = int(frames.size());
  motion.joints = skeleton.num_joints();
  for (const auto& pose : frames)
    for (int j = 0; j < motion.joints; ++j) {
      const int b = m.bone_of_joint[j];
      if (j == 0) {
        motion.rotations.push_back(pose[b].rotation);
        motion.root_translations.push_back(pose[b].translation);
      } else {
        const int p = m.bone_of_joint[skeleton.parents[j]];
        motion.rotations.push_back((pose[p].rotation.conjugate() * pose[b].rotation).normalized());
      }
    }
  return motion;
}

}  // namespace

Rig build_rig(const std::string& where, const Pmd& pmd, const cv::Mat& texture,
              const std::vector<StandardSkeleton>& skeletons,
              const std::vector<ClipSource>& clips) {
  const int B = int(pmd.rest.size());
  if (B == 0) throw InputError(where + ": the mesh has no bones (a static mesh)");
  if (pmd.faces.empty()) throw InputError(where + ": the mesh has no triangles");
  Rig rig;
  // Poses in glTF's frame: the rest pose and each clip's frames (none for a clip of another bone
  // count, which is skipped).
  Pose rest;
  for (const auto& s : pmd.rest) rest.push_back(mirrored(s));
  std::vector<std::vector<Pose>> frames(clips.size());
  for (size_t c = 0; c < clips.size(); ++c) {
    const Psa& psa = clips[c].psa;
    if (psa.bones != B) {
      rig.skipped_clips.push_back(clips[c].clip.file + ": " + std::to_string(psa.bones) +
                                  " bones, the mesh has " + std::to_string(B));
      continue;
    }
    for (int f = 0; f < psa.frames; ++f) {
      Pose pose;
      for (int b = 0; b < B; ++b) pose.push_back(mirrored(psa.at(f, b)));
      frames[c].push_back(std::move(pose));
    }
  }
  Eigen::AlignedBox3f box;
  for (const auto& v : pmd.vertices) box.extend(v.position);
  const float size = std::max(1e-6f, box.sizes().maxCoeff());

  const Choice choice = choose_skeleton(where, pmd, skeletons, rest, frames, size);
  rig.skeleton_id = choice.skeleton->id;
  rig.skeleton_file = choice.skeleton->file;
  const JointMap m = map_joints(choice);
  for (int b = 0; b < B; ++b)
    if (!choice.keep[b]) rig.dropped_bones.push_back(choice.skeleton->names[b]);

  // The skeleton's rest locals from the rest pose's model-space states.
  Skeleton& sk = rig.skeleton;
  const int J = int(m.bone_of_joint.size());
  if (J < kMinJoints)
    throw InputError(where + ": " + std::to_string(J) + " bones move the mesh (a character needs " +
                     std::to_string(kMinJoints) + ")");
  for (int j = 0; j < J; ++j) {
    const int b = m.bone_of_joint[j];
    sk.names.push_back(choice.skeleton->names[b]);
    sk.parents.push_back(m.parents[j]);
    Transform local;
    if (j == 0) {
      local.translation = rest[b].translation;
      local.rotation = rest[b].rotation;
    } else {
      const int p = m.bone_of_joint[m.parents[j]];
      local.translation = local_offset(rest, b, p);
      local.rotation = (rest[p].rotation.conjugate() * rest[b].rotation).normalized();
    }
    sk.rest_local.push_back(local);
  }
  sk.check(where);
  rig.mesh = make_mesh(where, pmd, m, texture, sk.rest_global());

  for (size_t c = 0; c < clips.size(); ++c) {
    if (frames[c].empty()) continue;
    const auto [worst, bone] = worst_drift(rest, frames[c], choice.keep, choice.parent, size);
    if (worst > kMaxDrift) {
      rig.skipped_clips.push_back(
          clips[c].clip.file + ": bone '" + choice.skeleton->names[bone] + "' drifts from its " +
          "parent by " + std::to_string(int(100 * worst)) + "% of the character's size (limit " +
          std::to_string(int(100 * kMaxDrift)) + "%)");
      continue;
    }
    const float fps = 1000.0f / clips[c].psa.frame_length_ms;
    // The converter samples every clip at 30 fps; a frame length outside 1-240 fps is not one.
    Motion motion = make_motion(frames[c], m, sk, fps >= 1 && fps <= 240 ? fps : 30.0f);
    std::string name = entry_stem(clips[c].clip.file);
    for (int k = 2; std::any_of(rig.clips.begin(), rig.clips.end(),
                                [&](const NamedClip& x) { return x.name == name; });
         ++k)
      name = entry_stem(clips[c].clip.file) + "_" + std::to_string(k);
    rig.clips.push_back({name, std::move(motion)});
    rig.clip_sources.push_back(clips[c].clip);
    rig.clip_drift.push_back(worst);
  }
  if (rig.clips.empty())
    throw InputError(
        where + ": no clip could be converted (" + std::to_string(clips.size()) + " tried" +
        (rig.skipped_clips.empty() ? "" : "; the first: " + rig.skipped_clips[0]) + ")");
  return rig;
}

}  // namespace skelmo::zeroad
