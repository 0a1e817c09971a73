#pragma once
// Skinning-aware texture-semantic injection (paper Sec. 4.2): multi-view image features sampled at
// each vertex's projection, averaged over the views that see it (Eq. 1), pooled per joint with
// skinning weights normalized over vertices (Eq. 2-3). The blocks inject the result by masked
// cross-attention (denoiser.h); the mask comes from `injection_mask`.
#include <torch/torch.h>

namespace skelmo::model {

struct JointTexture {
  torch::Tensor features;  // [B, J, C] F_S = W_hat F_V; zero rows for joints without skin
  torch::Tensor skinned;   // [B, J] bool: the joint has at least one skinned vertex
};

// feature_maps [B, N, C, h, w] (one map per view), projections [B, N, V, 2] in [-1, 1]
// (grid_sample convention, align_corners = false), visibility [B, N, V], skin [B, J, V].
JointTexture joint_texture_features(const torch::Tensor& feature_maps,
                                    const torch::Tensor& projections,
                                    const torch::Tensor& visibility, const torch::Tensor& skin);

// Eq. 1 alone: -> F_V [B, V, C], zero for vertices no view sees.
torch::Tensor vertex_features(const torch::Tensor& feature_maps, const torch::Tensor& projections,
                              const torch::Tensor& visibility);

// Which joint k joint j may attend to: [B, J, J] bool, (W W^T > 0) | I when `use_skin`, all
// pairs otherwise, and never a padded k. skin [B, J, V], joint_mask [B, J].
torch::Tensor injection_mask(const torch::Tensor& skin, const torch::Tensor& joint_mask,
                             bool use_skin);

}  // namespace skelmo::model
