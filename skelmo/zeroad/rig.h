#pragma once
// One game character as a SkelMo rig: the PMD's mesh and rest bones on the standard skeleton that
// fits it, and its PSA clips as motions, all mirrored into glTF's frame (the game's model space is
// left-handed: z is negated, triangles are rewound, V is flipped).
//
// The PMD does not name its skeleton, so it is chosen among the standard skeletons with as many
// bones: bones are rigid, so in the right tree every bone keeps its length in the rest pose and
// in every frame of every clip; in a wrong one most do not. Bones the converter left at identity
// (in the standard skeleton, absent from the artist's), and bones no vertex follows and none of
// whose descendants any vertex follows (IK targets, prop points), are dropped.
//
// Game rigs move some bones against their parents (IK legs stretch 10-16% in the fox's walk, a
// bear's shoulders slide); a SkelMo motion has rigid bones, so a clip keeps each joint's rotation
// and the rest pose's offsets, and one where a kept bone drifts from its parent by more than
// kMaxDrift of the character's size is skipped with the reason.
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "skelmo/asset/gltf_build.h"
#include "skelmo/zeroad/actors.h"
#include "skelmo/zeroad/formats.h"
#include "skelmo/zeroad/skeletons.h"

namespace skelmo::zeroad {

struct ClipSource {
  ActorClip clip;
  Psa psa;
};

struct Rig {
  Skeleton skeleton;  // glTF frame, the game's units (about 1 per metre)
  SkinnedMesh mesh;
  std::vector<NamedClip> clips;
  std::vector<ActorClip> clip_sources;  // [clips] where each clip came from
  std::vector<float> clip_drift;        // [clips] the most any kept bone drifted (share of size)
  std::string skeleton_id, skeleton_file;
  std::vector<std::string> dropped_bones;
  std::vector<std::string> skipped_clips;  // "<entry>: <reason>"
};

// Drifts are shares of the character's size (its rest bounding box's largest side). A bone is
// rigid in a clip when it drifts at most kRigidDrift; a skeleton fits when, in the median clip,
// kMinRigidShare of its kept bones are rigid; a clip is kept when no bone drifts over kMaxDrift.
constexpr float kRigidDrift = 0.02f;
constexpr float kMinRigidShare = 0.7f;
constexpr float kMaxDrift = 0.1f;
constexpr int kMinJoints = 3;  // fewer kept bones: a prop or a marker, not a character

// InputError("<where>: ...") when the mesh has no bones or faces, no candidate skeleton keeps
// the bone lengths, or no clip is left.
Rig build_rig(const std::string& where, const Pmd& pmd, const cv::Mat& texture,
              const std::vector<StandardSkeleton>& skeletons, const std::vector<ClipSource>& clips);

}  // namespace skelmo::zeroad
