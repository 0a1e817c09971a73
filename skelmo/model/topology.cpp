#include "skelmo/model/topology.h"

namespace skelmo::model {

TopologyEmbeddingImpl::TopologyEmbeddingImpl(const TopologyEmbeddingOptions& options)
    : options_(options) {
  const int64_t hops = options.hop_cap() + 1;
  if (options.mode() == TopologyBias::embedding) {
    const auto init = [&](int64_t rows) { return torch::randn({rows, options.head_dim()}) * 0.02; };
    hop_query = register_parameter("hop_query", init(hops));
    hop_key = register_parameter("hop_key", init(hops));
    relation_query = register_parameter("relation_query", init(kRelationTypes));
    relation_key = register_parameter("relation_key", init(kRelationTypes));
  } else {
    hop_bias = register_parameter("hop_bias", torch::zeros({options.heads(), hops}));
  }
}

TopologyTerm TopologyEmbeddingImpl::forward(const torch::Tensor& hops,
                                            const torch::Tensor& relations) {
  TORCH_CHECK(hops.dim() == 3 && hops.size(1) == hops.size(2) && relations.sizes() == hops.sizes(),
              "topology: hops ", hops.sizes(), " and relations ", relations.sizes(),
              " must both be [B, J, J]");
  const int64_t cap = options_.hop_cap();
  const auto hop = hops.clamp(0, cap).to(torch::kLong);
  TopologyTerm term;
  if (options_.mode() == TopologyBias::scalar) {
    const int64_t B = hops.size(0), J = hops.size(1);
    term.bias = hop_bias.index_select(1, hop.reshape({-1}))
                    .view({options_.heads(), B, J, J})
                    .permute({1, 0, 2, 3})
                    .unsqueeze(1);  // [B, 1, H, J, J]
    return term;
  }
  const auto relation = relations.clamp(0, kRelationTypes - 1).to(torch::kLong);
  // One table row per (hop, relation) pair: e = E_hop[h] + E_rel[r], so one gather per term.
  const auto table = [&](const torch::Tensor& e_hop, const torch::Tensor& e_rel) {
    return (e_hop.unsqueeze(1) + e_rel.unsqueeze(0)).reshape({-1, options_.head_dim()});
  };
  term.key_table = table(hop_key, relation_key);        // [(cap+1) * 6, C_head]
  term.query_table = table(hop_query, relation_query);  // [(cap+1) * 6, C_head]
  term.index = (hop * kRelationTypes + relation).unsqueeze(1).unsqueeze(1);  // [B, 1, 1, J, J]
  return term;
}

}  // namespace skelmo::model
