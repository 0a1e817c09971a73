#include "skelmo/asset/skeleton.h"

#include <algorithm>
#include <deque>

#include "skelmo/core/error.h"

namespace skelmo {

std::vector<std::vector<int>> Skeleton::children() const {
  std::vector<std::vector<int>> result(parents.size());
  for (int j = 0; j < num_joints(); ++j)
    if (parents[j] >= 0) result[parents[j]].push_back(j);
  return result;
}

std::vector<Eigen::Matrix4f> Skeleton::rest_global() const {
  std::vector<Eigen::Matrix4f> global(parents.size());
  for (int j = 0; j < num_joints(); ++j) {
    const Eigen::Matrix4f local = rest_local[j].matrix();
    global[j] = parents[j] < 0 ? local : Eigen::Matrix4f(global[parents[j]] * local);
  }
  return global;
}

std::vector<Eigen::Vector3f> Skeleton::rest_positions() const {
  std::vector<Eigen::Vector3f> positions;
  for (const auto& g : rest_global()) positions.push_back(g.topRightCorner<3, 1>());
  return positions;
}

void Skeleton::check(const std::string& where) const {
  if (parents.empty()) throw InputError(where + ": skeleton has no joints");
  if (names.size() != parents.size() || rest_local.size() != parents.size())
    throw InputError(where + ": skeleton has " + std::to_string(parents.size()) + " parents, " +
                     std::to_string(names.size()) + " names and " +
                     std::to_string(rest_local.size()) + " rest transforms");
  if (parents[0] != -1) throw InputError(where + ": joint 0 must be the root (parent -1)");
  for (int j = 1; j < num_joints(); ++j)
    if (parents[j] < 0 || parents[j] >= j)
      throw InputError(where + ": joint " + std::to_string(j) + " '" + names[j] + "' has parent " +
                       std::to_string(parents[j]) +
                       " (must be an earlier joint: one root, topological order)");
}

int tree_depth(const Skeleton& skeleton) {
  std::vector<int> depth(skeleton.parents.size(), 0);
  int deepest = 0;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    if (skeleton.parents[j] >= 0) depth[j] = depth[skeleton.parents[j]] + 1;
    deepest = std::max(deepest, depth[j]);
  }
  return deepest;
}

std::vector<int64_t> hop_distances(const Skeleton& skeleton, int cap) {
  const int J = skeleton.num_joints();
  const auto children = skeleton.children();
  std::vector<int64_t> dist(size_t(J) * J, cap);
  // Breadth-first search from every joint over the undirected tree: J^2 for J <= a few hundred.
  for (int s = 0; s < J; ++s) {
    std::vector<int> d(J, -1);
    std::deque<int> queue{s};
    d[s] = 0;
    while (!queue.empty()) {
      const int u = queue.front();
      queue.pop_front();
      auto visit = [&](int v) {
        if (v >= 0 && d[v] < 0) {
          d[v] = d[u] + 1;
          queue.push_back(v);
        }
      };
      visit(skeleton.parents[u]);
      for (int c : children[u]) visit(c);
    }
    for (int j = 0; j < J; ++j) dist[size_t(s) * J + j] = std::min<int64_t>(d[j], cap);
  }
  return dist;
}

const char* to_string(Relation relation) {
  static const char* names[] = {"self", "parent", "child", "sibling", "none", "end_effector"};
  return names[static_cast<int>(relation)];
}

std::vector<Relation> relations(const Skeleton& skeleton) {
  const int J = skeleton.num_joints();
  const auto& p = skeleton.parents;
  const auto children = skeleton.children();
  std::vector<Relation> r(size_t(J) * J, Relation::none);
  for (int i = 0; i < J; ++i) {
    for (int j = 0; j < J; ++j) {
      Relation& x = r[size_t(i) * J + j];
      if (i == j)
        x = children[i].empty() ? Relation::end_effector : Relation::self;
      else if (p[i] == j)
        x = Relation::parent;
      else if (p[j] == i)
        x = Relation::child;
      else if (p[i] >= 0 && p[i] == p[j])
        x = Relation::sibling;
    }
  }
  return r;
}

Skeleton remove_joint(const Skeleton& skeleton, int joint) {
  const int J = skeleton.num_joints();
  if (joint <= 0 || joint >= J)
    throw InputError("remove_joint: joint " + std::to_string(joint) +
                     " is the root or not in [1, " + std::to_string(J) + ")");
  Skeleton out;
  std::vector<int> new_index(J, -1);
  for (int j = 0, n = 0; j < J; ++j)
    if (j != joint) new_index[j] = n++;
  const int up = skeleton.parents[joint];
  for (int j = 0; j < J; ++j) {
    if (j == joint) continue;
    out.names.push_back(skeleton.names[j]);
    Transform local = skeleton.rest_local[j];
    int parent = skeleton.parents[j];
    if (parent == joint) {  // absorb the removed joint's rest transform
      local = Transform::from_matrix(skeleton.rest_local[joint].matrix() * local.matrix());
      parent = up;
    }
    out.parents.push_back(parent < 0 ? -1 : new_index[parent]);
    out.rest_local.push_back(local);
  }
  return out;
}

JointPositions remove_joint(const JointPositions& positions, int joint) {
  JointPositions out;
  out.frames = positions.frames;
  out.joints = positions.joints - 1;
  out.xyz.reserve(size_t(out.frames) * out.joints * 3);
  for (int f = 0; f < positions.frames; ++f)
    for (int j = 0; j < positions.joints; ++j)
      if (j != joint)
        for (int k = 0; k < 3; ++k) out.xyz.push_back(positions.at(f, j)[k]);
  return out;
}

Skeleton insert_joint(const Skeleton& skeleton, int child, float t) {
  const int J = skeleton.num_joints();
  if (child <= 0 || child >= J)
    throw InputError("insert_joint: joint " + std::to_string(child) +
                     " is the root or not in [1, " + std::to_string(J) + ")");
  Skeleton out;
  auto shifted = [&](int j) { return j < 0 ? -1 : (j >= child ? j + 1 : j); };
  for (int j = 0; j < J; ++j) {
    if (j == child) {
      // The new joint: unrotated, a fraction t along the child's rest offset.
      Transform mid;
      mid.translation = t * skeleton.rest_local[child].translation;
      out.names.push_back(skeleton.names[child] + "_in");
      out.parents.push_back(shifted(skeleton.parents[child]));
      out.rest_local.push_back(mid);
      Transform rest = skeleton.rest_local[child];
      rest.translation *= 1 - t;
      out.names.push_back(skeleton.names[child]);
      out.parents.push_back(child);
      out.rest_local.push_back(rest);
      continue;
    }
    out.names.push_back(skeleton.names[j]);
    out.parents.push_back(shifted(skeleton.parents[j]));
    out.rest_local.push_back(skeleton.rest_local[j]);
  }
  return out;
}

JointPositions insert_joint(const JointPositions& positions, const Skeleton& skeleton, int child,
                            float t) {
  const int parent = skeleton.parents.at(child);
  if (parent < 0) throw InputError("insert_joint: the root has no parent bone");
  JointPositions out;
  out.frames = positions.frames;
  out.joints = positions.joints + 1;
  out.xyz.reserve(size_t(out.frames) * out.joints * 3);
  for (int f = 0; f < positions.frames; ++f)
    for (int j = 0; j < positions.joints; ++j) {
      if (j == child) {
        const Eigen::Vector3f mid =
            positions.at(f, parent) + t * (positions.at(f, child) - positions.at(f, parent));
        for (int k = 0; k < 3; ++k) out.xyz.push_back(mid[k]);
      }
      for (int k = 0; k < 3; ++k) out.xyz.push_back(positions.at(f, j)[k]);
    }
  return out;
}

}  // namespace skelmo
