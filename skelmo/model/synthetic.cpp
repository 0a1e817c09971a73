#include "skelmo/model/synthetic.h"

#include "skelmo/model/topology.h"

namespace skelmo::model {

std::pair<torch::Tensor, torch::Tensor> tree_topology(const std::vector<int64_t>& parents) {
  const auto J = int64_t(parents.size());
  const int64_t far = J + 1;
  std::vector<int64_t> dist(J * J, far);
  std::vector<bool> has_child(J, false);
  for (int64_t j = 0; j < J; ++j) {
    dist[j * J + j] = 0;
    if (parents[j] >= 0) {
      dist[j * J + parents[j]] = dist[parents[j] * J + j] = 1;
      has_child[parents[j]] = true;
    }
  }
  for (int64_t k = 0; k < J; ++k)  // Floyd-Warshall: J is small
    for (int64_t i = 0; i < J; ++i)
      for (int64_t j = 0; j < J; ++j)
        dist[i * J + j] = std::min(dist[i * J + j], dist[i * J + k] + dist[k * J + j]);
  auto hops = torch::empty({J, J}, torch::kLong);
  auto relations = torch::empty({J, J}, torch::kLong);
  auto h = hops.accessor<int64_t, 2>();
  auto r = relations.accessor<int64_t, 2>();
  for (int64_t i = 0; i < J; ++i) {
    for (int64_t j = 0; j < J; ++j) {
      h[i][j] = dist[i * J + j];
      if (i == j)
        r[i][j] = has_child[i] ? kRelationSelf : kRelationEndEffector;
      else if (parents[i] == j)
        r[i][j] = kRelationParent;
      else if (parents[j] == i)
        r[i][j] = kRelationChild;
      else if (parents[i] >= 0 && parents[i] == parents[j])
        r[i][j] = kRelationSibling;
      else
        r[i][j] = kRelationNone;
    }
  }
  return {hops, relations};
}

SyntheticBatch synthetic_batch(const SyntheticSizes& s) {
  const int64_t B = s.batch, L = s.frames, J = s.joints;
  std::vector<torch::Tensor> hops, relations;
  for (int64_t b = 0; b < B; ++b) {
    std::vector<int64_t> parents(J, -1);
    for (int64_t j = 1; j < J; ++j) parents[j] = torch::randint(0, j, {1}).item<int64_t>();
    auto [h, r] = tree_topology(parents);
    hops.push_back(h);
    relations.push_back(r);
  }
  SyntheticBatch out;
  auto& in = out.inputs;
  in.rest = torch::rand({B, J, 3}) - 0.5;
  in.joint_mask = torch::ones({B, J}, torch::kBool);
  in.frame_mask = torch::ones({B, L}, torch::kBool);
  in.hops = torch::stack(hops);
  in.relations = torch::stack(relations);
  in.video = torch::rand({B, L, 3, s.image, s.image});
  in.views = torch::rand({B, s.views, 3, s.view_size, s.view_size});
  in.projections = torch::rand({B, s.views, s.vertices, 2}) * 2.0 - 1.0;
  in.visibility = torch::rand({B, s.views, s.vertices}) > 0.3;
  // Each vertex is skinned to one or two joints.
  const auto first = torch::randint(0, J, {B, 1, s.vertices});
  const auto second = torch::randint(0, J, {B, 1, s.vertices});
  const auto joints = torch::arange(J).view({1, J, 1});
  in.skin = (joints == first).to(torch::kFloat) * 0.7 + (joints == second).to(torch::kFloat) * 0.3;
  const auto drift = torch::cumsum(torch::randn({B, L, 1, 3}) * 0.05, 1);
  out.motion = in.rest.unsqueeze(1) + drift + torch::randn({B, L, J, 3}) * 0.02;
  return out;
}

}  // namespace skelmo::model
