#pragma once
// Topology terms of skeletal attention (paper Sec. 4.1, after AnyTop): learned query and key
// embeddings of the tree hop distance (capped) and of the relation type, shared by all blocks.
#include <torch/torch.h>

#include <cstdint>

#include "skelmo/core/config.h"
#include "skelmo/model/attention.h"

namespace skelmo::model {

// Relation type of joint j seen from joint i, as stored in `relations[b, i, j]`.
enum RelationType : int64_t {
  kRelationSelf = 0,
  kRelationParent = 1,  // j is i's parent
  kRelationChild = 2,   // j is a child of i
  kRelationSibling = 3,
  kRelationNone = 4,
  kRelationEndEffector = 5,  // on the diagonal, for joints without children
};
constexpr int64_t kRelationTypes = 6;

struct TopologyEmbeddingOptions {
  TopologyEmbeddingOptions(int64_t head_dim, int64_t heads) : head_dim_(head_dim), heads_(heads) {}
  TORCH_ARG(int64_t, head_dim);
  TORCH_ARG(int64_t, heads);
  TORCH_ARG(int64_t, hop_cap) = 5;
  // embedding: AnyTop q/k embeddings of hop distance and relation; scalar: a bias per head and hop.
  TORCH_ARG(TopologyBias, mode) = TopologyBias::embedding;
};

class TopologyEmbeddingImpl : public torch::nn::Module {
 public:
  explicit TopologyEmbeddingImpl(const TopologyEmbeddingOptions& options);

  // hops [B, J, J] int64 (any value >= hop_cap shares one row), relations [B, J, J] int64 in
  // [0, 6) -> the term for skeletal attention over q [B, L, H, J, C] (index [B, 1, 1, J, J]).
  TopologyTerm forward(const torch::Tensor& hops, const torch::Tensor& relations);

  torch::Tensor hop_query, hop_key, relation_query, relation_key;  // [cap+1 | 6, C_head]
  torch::Tensor hop_bias;                                          // [H, cap+1]

 private:
  TopologyEmbeddingOptions options_;
};
TORCH_MODULE(TopologyEmbedding);

}  // namespace skelmo::model
