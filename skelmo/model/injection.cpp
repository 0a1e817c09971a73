#include "skelmo/model/injection.h"

namespace skelmo::model {

namespace F = torch::nn::functional;

torch::Tensor vertex_features(const torch::Tensor& feature_maps, const torch::Tensor& projections,
                              const torch::Tensor& visibility) {
  TORCH_CHECK(feature_maps.dim() == 5 && projections.dim() == 4 && projections.size(-1) == 2 &&
                  visibility.dim() == 3 &&
                  feature_maps.sizes().slice(0, 2) == projections.sizes().slice(0, 2) &&
                  visibility.sizes() == projections.sizes().slice(0, 3),
              "injection: feature maps ", feature_maps.sizes(), ", projections ",
              projections.sizes(), " and visibility ", visibility.sizes(),
              " must be [B, N, C, h, w], [B, N, V, 2] and [B, N, V]");
  const int64_t B = feature_maps.size(0), N = feature_maps.size(1), C = feature_maps.size(2);
  const int64_t V = projections.size(2);
  const auto grid = projections.reshape({B * N, V, 1, 2}).to(feature_maps.dtype());
  auto sampled = F::grid_sample(feature_maps.flatten(0, 1), grid,
                                F::GridSampleFuncOptions()
                                    .mode(torch::kBilinear)
                                    .padding_mode(torch::kZeros)
                                    .align_corners(false));            // [B*N, C, V, 1]
  sampled = sampled.view({B, N, C, V}).transpose(2, 3);                // [B, N, V, C]
  const auto vis = visibility.to(feature_maps.dtype()).unsqueeze(-1);  // [B, N, V, 1]
  // paper Eq. 1: mean over the views in which the vertex is visible.
  return (sampled * vis).sum(1) / vis.sum(1).clamp_min(1.0);  // [B, V, C]
}

JointTexture joint_texture_features(const torch::Tensor& feature_maps,
                                    const torch::Tensor& projections,
                                    const torch::Tensor& visibility, const torch::Tensor& skin) {
  const auto f_v = vertex_features(feature_maps, projections, visibility);  // [B, V, C]
  TORCH_CHECK(skin.dim() == 3 && skin.size(0) == f_v.size(0) && skin.size(2) == f_v.size(1),
              "injection: skin ", skin.sizes(), " must be [B, J, V] with V = ", f_v.size(1));
  const auto w = skin.to(f_v.dtype()).clamp_min(0.0);
  const auto total = w.sum(-1, /*keepdim=*/true);  // [B, J, 1]
  JointTexture out;
  out.skinned = total.squeeze(-1) > 0;
  // paper Eq. 2-3: W_hat rows sum to one over vertices; F_S = W_hat F_V.
  out.features = torch::matmul(w / total.clamp_min(1e-12), f_v);
  return out;
}

torch::Tensor injection_mask(const torch::Tensor& skin, const torch::Tensor& joint_mask,
                             bool use_skin) {
  TORCH_CHECK(skin.dim() == 3 && joint_mask.dim() == 2 && skin.size(1) == joint_mask.size(1),
              "injection: skin ", skin.sizes(), " and joint_mask ", joint_mask.sizes(),
              " must be [B, J, V] and [B, J]");
  const int64_t J = skin.size(1);
  const auto keys = joint_mask.to(torch::kBool).unsqueeze(1);  // [B, 1, J]
  if (!use_skin) return keys.expand({skin.size(0), J, J}).clone();
  const auto w = (skin > 0).to(torch::kFloat);
  const auto shared = torch::matmul(w, w.transpose(1, 2)) > 0;  // W W^T > 0
  const auto self = torch::eye(J, torch::TensorOptions().dtype(torch::kBool).device(skin.device()));
  return (shared | self) & keys;
}

}  // namespace skelmo::model
