#pragma once
// Motion representations (paper Sec. 4.1 and the ablation of Sec. 5.3), converted in one place:
//   global:   xyz of every joint in every frame (the paper's choice)
//   relative: child - parent offsets; the root keeps its global position.
#include <torch/torch.h>

#include "skelmo/core/config.h"

namespace skelmo::model {

// Parent index of each joint read from the relation matrix (relations[b, i, j] == parent means j
// is i's parent): relations [B, J, J] int64, joint_mask [B, J] -> [B, J] int64, -1 for roots and
// padded joints.
torch::Tensor parents_from_relations(const torch::Tensor& relations,
                                     const torch::Tensor& joint_mask);

// A[b, j, k] = 1 when k is j or one of j's ancestors: parents [B, J] -> [B, J, J] float.
// Any joint order works (the tree need not be topologically sorted).
torch::Tensor ancestor_matrix(const torch::Tensor& parents);

// x [B, L, J, 3] or [B, J, 3] global positions -> parent-relative offsets (same shape).
torch::Tensor to_relative(const torch::Tensor& global, const torch::Tensor& parents);
// The inverse: offsets summed along the tree. x [B, L, J, 3] or [B, J, 3].
torch::Tensor to_global(const torch::Tensor& relative, const torch::Tensor& parents);

// Either direction for a representation switch; `global` is the identity, `rest_offset` and
// `search_offset` subtract their origin from motion [B, L, J, 3]: the rest pose [B, J, 3] in every
// frame, or one pose per frame [B, L, J, 3] (the rest pose moved by the searched root,
// moved_rest).
torch::Tensor to_representation(Representation representation, const torch::Tensor& global,
                                const torch::Tensor& parents, const torch::Tensor& origin);
torch::Tensor from_representation(Representation representation, const torch::Tensor& motion,
                                  const torch::Tensor& parents, const torch::Tensor& origin);

// The rest pose moved per frame by rigid transforms: roots [B, L, 3, 4] (R | t, x -> R x + t),
// rest [B, J, 3], joint_mask [B, J] -> [B, L, J, 3], zero on padded joints.
torch::Tensor moved_rest(const torch::Tensor& roots, const torch::Tensor& rest,
                         const torch::Tensor& joint_mask);

}  // namespace skelmo::model
