#include "skelmo/eval/rerig.h"

#include <vector>

namespace skelmo::eval {

Rig sparser_rig(const Skeleton& skeleton, const SkinnedMesh& mesh) {
  const int J = skeleton.num_joints();
  std::vector<int> children(J, 0);
  for (int j = 1; j < J; ++j) ++children[skeleton.parents[j]];
  // Parents come before children, so one pass alternates along each chain.
  std::vector<bool> removed(J, false);
  for (int j = 1; j < J; ++j) removed[j] = children[j] == 1 && !removed[skeleton.parents[j]];

  Rig rig{skeleton, mesh};
  for (int j = J - 1; j > 0; --j)  // from the back, so that lower indices stay valid
    if (removed[j]) rig.skeleton = remove_joint(rig.skeleton, j);

  std::vector<int> new_index(J, -1);
  for (int j = 0, n = 0; j < J; ++j)
    if (!removed[j]) new_index[j] = n++;
  for (int j = 0; j < J; ++j)  // a removed joint's weights go to its nearest kept ancestor
    if (removed[j]) new_index[j] = new_index[skeleton.parents[j]];
  for (int& joint : rig.mesh.influence_joints) joint = new_index[joint];
  rig.mesh.inverse_bind.clear();
  for (int j = 0; j < J; ++j)
    if (!removed[j]) rig.mesh.inverse_bind.push_back(mesh.inverse_bind[j]);
  return rig;
}

}  // namespace skelmo::eval
