#pragma once
// A skeleton: joints in topological order (parents before children, the root's parent is -1),
// each with a rest local transform relative to its parent. Topology features for skeletal
// attention (hop distances and relation types, paper Sec. 4.1 after AnyTop) and the joint edits
// used by topology augmentation live here too.
#include <cstdint>
#include <string>
#include <vector>

#include "skelmo/asset/transform.h"

namespace skelmo {

struct Skeleton {
  std::vector<std::string> names;     // [J]
  std::vector<int> parents;           // [J], parents[j] < j, root -1
  std::vector<Transform> rest_local;  // [J], relative to the parent (the root: to the world)

  int num_joints() const { return static_cast<int>(parents.size()); }
  std::vector<std::vector<int>> children() const;  // [J][children]
  // Rest global transforms [J] and positions [J] (the translation of each global).
  std::vector<Eigen::Matrix4f> rest_global() const;
  std::vector<Eigen::Vector3f> rest_positions() const;
  // Throws InputError("<where>: ...") unless sizes agree, there is one root at index 0 and
  // parents come before their children.
  void check(const std::string& where) const;
};

// Number of edges on the longest root-to-leaf path (one joint: 0).
int tree_depth(const Skeleton& skeleton);

// Tree path length between every pair of joints, values above `cap` set to `cap`. [J*J] row-major.
std::vector<int64_t> hop_distances(const Skeleton& skeleton, int cap);

enum class Relation : int64_t { self, parent, child, sibling, none, end_effector };
const char* to_string(Relation relation);
// R[i*J + j]: how joint j relates to joint i (parent: j is i's parent). The diagonal is
// end_effector for leaves, self otherwise. [J*J] row-major.
std::vector<Relation> relations(const Skeleton& skeleton);

// Joint positions per frame: xyz [L, J, 3] as one flat frame-major float array.
struct JointPositions {
  int frames = 0, joints = 0;
  std::vector<float> xyz;  // [L * J * 3]
  Eigen::Map<Eigen::Vector3f> at(int frame, int joint) {
    return Eigen::Map<Eigen::Vector3f>(&xyz[(size_t(frame) * joints + joint) * 3]);
  }
  Eigen::Map<const Eigen::Vector3f> at(int frame, int joint) const {
    return Eigen::Map<const Eigen::Vector3f>(&xyz[(size_t(frame) * joints + joint) * 3]);
  }
};

// Topology augmentation works on rest transforms and global positions (the model's
// representation): removing a joint keeps every other joint's global position, inserting one
// puts it on the bone between `child` and its parent, at fraction `t` from the parent.
// Removing joint j reparents its children to j's parent; the root cannot be removed.
Skeleton remove_joint(const Skeleton& skeleton, int joint);
JointPositions remove_joint(const JointPositions& positions, int joint);
// The new joint takes index `child` (it comes right before the child, so the order stays
// topological) and is named "<child name>_in".
Skeleton insert_joint(const Skeleton& skeleton, int child, float t = 0.5f);
JointPositions insert_joint(const JointPositions& positions, const Skeleton& skeleton, int child,
                            float t = 0.5f);

}  // namespace skelmo
