#include "skelmo/model/representation.h"

#include "skelmo/model/topology.h"

namespace skelmo::model {
namespace {

// P[b, j, k] = 1 when k is j's parent: parents [B, J] -> [B, J, J] float.
torch::Tensor parent_matrix(const torch::Tensor& parents, torch::ScalarType dtype) {
  TORCH_CHECK(parents.dim() == 2, "representation: parents must be [B, J], got ", parents.sizes());
  const int64_t J = parents.size(1);
  const auto has_parent = parents.ge(0);
  const auto onehot = torch::one_hot(parents.clamp_min(0), J).to(dtype);  // [B, J, J]
  return onehot * has_parent.unsqueeze(-1).to(dtype);
}

// Applies M [B, J, J] over the joints of x [B, L, J, 3] or [B, J, 3].
torch::Tensor over_joints(const torch::Tensor& m, const torch::Tensor& x) {
  if (x.dim() == 3) return torch::matmul(m, x);
  TORCH_CHECK(x.dim() == 4, "representation: motion must be [B, L, J, 3] or [B, J, 3], got ",
              x.sizes());
  return torch::matmul(m.unsqueeze(1), x);
}

}  // namespace

torch::Tensor parents_from_relations(const torch::Tensor& relations,
                                     const torch::Tensor& joint_mask) {
  TORCH_CHECK(
      relations.dim() == 3 && joint_mask.dim() == 2 && relations.size(1) == joint_mask.size(1),
      "representation: relations ", relations.sizes(), " and joint_mask ", joint_mask.sizes(),
      " must be [B, J, J] and [B, J]");
  const auto is_parent = relations.eq(kRelationParent) & joint_mask.unsqueeze(1);  // [B, J, J]
  const auto index = is_parent.to(torch::kLong).argmax(-1);
  const auto found = is_parent.any(-1) & joint_mask.to(torch::kBool);
  return torch::where(found, index, torch::full_like(index, -1));
}

torch::Tensor ancestor_matrix(const torch::Tensor& parents) {
  const auto p = parent_matrix(parents, torch::kFloat);
  // A = I + P + P^2 + ...: P is nilpotent on a tree, so this ends within the tree's depth.
  auto a = torch::eye(parents.size(1), p.options()).expand_as(p).clone();
  auto power = p;
  for (int64_t depth = 0; depth < parents.size(1) && power.any().item<bool>(); ++depth) {
    a = a + power;
    power = torch::matmul(power, p);
  }
  return a;
}

torch::Tensor to_relative(const torch::Tensor& global, const torch::Tensor& parents) {
  return global - over_joints(parent_matrix(parents, global.scalar_type()), global);
}

torch::Tensor to_global(const torch::Tensor& relative, const torch::Tensor& parents) {
  return over_joints(ancestor_matrix(parents).to(relative.scalar_type()), relative);
}

namespace {

// origin [B, J, 3] or [B, L, J, 3] -> broadcastable over [B, L, J, 3].
torch::Tensor per_frame(const torch::Tensor& origin) {
  return origin.dim() == 3 ? origin.unsqueeze(1) : origin;
}

}  // namespace

torch::Tensor to_representation(Representation representation, const torch::Tensor& global,
                                const torch::Tensor& parents, const torch::Tensor& origin) {
  switch (representation) {
    case Representation::relative:
      return to_relative(global, parents);
    case Representation::rest_offset:
    case Representation::search_offset:
      return global - per_frame(origin);
    case Representation::global:
      break;
  }
  return global;
}

torch::Tensor from_representation(Representation representation, const torch::Tensor& motion,
                                  const torch::Tensor& parents, const torch::Tensor& origin) {
  switch (representation) {
    case Representation::relative:
      return to_global(motion, parents);
    case Representation::rest_offset:
    case Representation::search_offset:
      return motion + per_frame(origin);
    case Representation::global:
      break;
  }
  return motion;
}

torch::Tensor moved_rest(const torch::Tensor& roots, const torch::Tensor& rest,
                         const torch::Tensor& joint_mask) {
  TORCH_CHECK(roots.dim() == 4 && roots.size(2) == 3 && roots.size(3) == 4 && rest.dim() == 3 &&
                  roots.size(0) == rest.size(0),
              "representation: roots ", roots.sizes(), " and rest ", rest.sizes(),
              " must be [B, L, 3, 4] and [B, J, 3]");
  const auto rotation = roots.slice(-1, 0, 3), translation = roots.select(-1, 3);
  // [B, 1, J, 3] x [B, L, 3, 3]^T + [B, L, 1, 3]
  const auto moved =
      torch::matmul(rest.unsqueeze(1), rotation.transpose(-1, -2)) + translation.unsqueeze(2);
  return moved * joint_mask.to(moved.dtype()).view({rest.size(0), 1, -1, 1});
}

}  // namespace skelmo::model
