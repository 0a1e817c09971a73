#pragma once
// The video pathway (paper Sec. 4.3): an image backbone gives patch tokens per frame, then layers
// of spatial (within a frame) and temporal (per patch, over frames) self-attention.
// The convolutional patch encoder here is the default backbone (trained jointly); DINOv2 is in
// dinov2.h.
#include <torch/torch.h>

#include <cstdint>

#include "skelmo/model/attention.h"

namespace skelmo::model {

// Fixed 2D sine-cosine position embedding of a grid, row-major: -> [h * w, C].
torch::Tensor grid_position_embedding(int64_t h, int64_t w, int64_t dim,
                                      const torch::TensorOptions& options);

// The same embedding at any places [..., 2] (row, col) in patch units -> [..., C]. Joint tokens
// carry it at their fit::joint_grid_place so that joint <- video attention starts with a shared
// notion of place (a hint: other framings are learned around it).
torch::Tensor place_embedding(const torch::Tensor& place, int64_t dim);

// Additive attention logits that favour the patches near each joint's place: -d^2 / (2 sigma^2),
// d the distance in patches between the joint's place [..., J, 2] and each patch of the side x side
// grid -> [..., J, side * side]. Joint <-> video attention starts local instead of uniform: with a
// backbone trained from scratch, a joint cannot learn what to read before it reads its own patch.
torch::Tensor place_bias(const torch::Tensor& place, int64_t side, double sigma);

struct ConvBackboneOptions {
  ConvBackboneOptions(int64_t dim, int64_t patch) : dim_(dim), patch_(patch) {}
  TORCH_ARG(int64_t, dim);
  TORCH_ARG(int64_t, patch);
};

// What moved in each frame of a clip: the frame minus the mean of the clip's real frames (zero on
// padded frames). video [B, L, 3, H, W], frame_mask [B, L] -> [B, L, 3, H, W]. A joint moves a
// few pixels in a driving video; in the change those pixels stand out from a still background
// and texture, which the conv backbone (trained from scratch) did not find in the frames alone.
torch::Tensor video_change(const torch::Tensor& video, const torch::Tensor& frame_mask);

// Strided 3x3 convolutions (up to two, each halving the resolution) and a final patchifying
// convolution, so each token covers patch x patch pixels; then a 2D position embedding and a norm.
// Its input is an image and what changed in it (video_change; zeros for a still image).
class ConvBackboneImpl : public torch::nn::Module {
 public:
  static constexpr int64_t kInputChannels = 6;  // RGB and its change

  explicit ConvBackboneImpl(const ConvBackboneOptions& options);
  // images with their change [B, 6, H, W] (H, W multiples of patch) -> tokens [B, P, C],
  // P = (H / patch) * (W / patch).
  torch::Tensor forward(const torch::Tensor& images);
  int64_t dim() const { return options_.dim(); }

  torch::nn::Sequential stem{nullptr};
  torch::nn::Conv2d proj{nullptr};
  torch::nn::LayerNorm norm{nullptr};

 private:
  ConvBackboneOptions options_;
};
TORCH_MODULE(ConvBackbone);

struct VideoEncoderOptions {
  VideoEncoderOptions(int64_t dim, int64_t heads) : dim_(dim), heads_(heads) {}
  TORCH_ARG(int64_t, dim);
  TORCH_ARG(int64_t, heads);
  TORCH_ARG(int64_t, layers) = 2;
  TORCH_ARG(double, mlp_ratio) = 4.0;
  TORCH_ARG(double, dropout) = 0.0;
};

// One spatial + temporal self-attention layer pair with an MLP (pre-norm residual).
class VideoEncoderLayerImpl : public torch::nn::Module {
 public:
  explicit VideoEncoderLayerImpl(const VideoEncoderOptions& options);
  // x [B, L, P, C], frame_key_mask [B, 1, 1, 1, L] bool -> [B, L, P, C]
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& frame_key_mask);

  torch::nn::LayerNorm norm1{nullptr}, norm2{nullptr}, norm3{nullptr};
  MultiHeadAttention spatial{nullptr}, temporal{nullptr};
  Mlp mlp{nullptr};
};
TORCH_MODULE(VideoEncoderLayer);

class VideoEncoderImpl : public torch::nn::Module {
 public:
  explicit VideoEncoderImpl(const VideoEncoderOptions& options);
  // tokens [B, L, P, C], frame_mask [B, L] bool -> [B, L, P, C] (F_X^global, paper Sec. 4.3).
  // Frame l gets the temporal position embedding of index l + 1 (index 0 is the rest token).
  torch::Tensor forward(const torch::Tensor& tokens, const torch::Tensor& frame_mask);

  torch::nn::ModuleList layers{nullptr};
  torch::nn::LayerNorm norm{nullptr};

 private:
  VideoEncoderOptions options_;
};
TORCH_MODULE(VideoEncoder);

}  // namespace skelmo::model
