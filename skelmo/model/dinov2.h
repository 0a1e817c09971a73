#pragma once
// DINOv2 ViT (Oquab et al. 2023), the paper's image backbone (Sec. 4.2, 4.3): patch embedding,
// CLS token, position embeddings interpolated to the input's patch grid, pre-norm blocks with
// layer scale. Parameter names match the official checkpoints (patch_embed.proj, cls_token,
// pos_embed, blocks.N.{norm1, attn.qkv, attn.proj, ls1.gamma, norm2, mlp.fc1, mlp.fc2, ls2.gamma},
// norm), so scripts/convert_dinov2.py only changes the file format.
#include <torch/torch.h>

#include <cstdint>
#include <string>

#include "skelmo/model/attention.h"

namespace skelmo::model {

struct DinoV2Options {
  // Defaults: ViT-S/14 as released (518 px pretraining: a 37 x 37 position grid).
  TORCH_ARG(int64_t, dim) = 384;
  TORCH_ARG(int64_t, depth) = 12;
  TORCH_ARG(int64_t, heads) = 6;
  TORCH_ARG(int64_t, patch) = 14;
  TORCH_ARG(double, mlp_ratio) = 4.0;
  TORCH_ARG(int64_t, position_grid) = 37;
};

class LayerScaleImpl : public torch::nn::Module {
 public:
  explicit LayerScaleImpl(int64_t dim);
  torch::Tensor forward(const torch::Tensor& x) { return x * gamma; }
  torch::Tensor gamma;  // [C]
};
TORCH_MODULE(LayerScale);

class PatchEmbedImpl : public torch::nn::Module {
 public:
  PatchEmbedImpl(int64_t dim, int64_t patch);
  // images [B, 3, H, W] -> [B, C, H / patch, W / patch]
  torch::Tensor forward(const torch::Tensor& images) { return proj->forward(images); }
  torch::nn::Conv2d proj{nullptr};
};
TORCH_MODULE(PatchEmbed);

class DinoV2BlockImpl : public torch::nn::Module {
 public:
  explicit DinoV2BlockImpl(const DinoV2Options& options);
  torch::Tensor forward(const torch::Tensor& x);  // [B, 1 + P, C] -> same
  torch::nn::LayerNorm norm1{nullptr}, norm2{nullptr};
  MultiHeadAttention attn{nullptr};
  LayerScale ls1{nullptr}, ls2{nullptr};
  Mlp mlp{nullptr};
};
TORCH_MODULE(DinoV2Block);

class DinoV2Impl : public torch::nn::Module {
 public:
  explicit DinoV2Impl(const DinoV2Options& options = {});

  // images [B, 3, H, W] RGB in [0, 1] (normalized here with the ImageNet mean and std), H and W
  // multiples of patch -> normalized patch tokens [B, P, C] (the CLS token is dropped).
  torch::Tensor forward(const torch::Tensor& images);

  // Loads a safetensors file with exactly this module's parameters. Throws InputError naming the
  // tensor for a missing, extra or wrongly shaped one. `freeze`: no gradients from then on.
  void load(const std::string& path, bool freeze);
  // Writes this module's parameters in the same format (the C++ side of the conversion path).
  void save(const std::string& path) const;

  int64_t dim() const { return options_.dim(); }
  bool frozen() const { return frozen_; }

  // Position embeddings for an h x w patch grid -> [1, 1 + h w, C]: pos_embed itself for the
  // stored grid, else its patch part resized bicubically as the official DINOv2 code does (scale
  // factors (h + 0.1) / grid, (w + 0.1) / grid, not resizing to h x w). Public for its test.
  torch::Tensor positions(int64_t h, int64_t w) const;

  PatchEmbed patch_embed{nullptr};
  torch::Tensor cls_token, pos_embed;  // [1, 1, C], [1, 1 + grid^2, C]
  torch::nn::ModuleList blocks{nullptr};
  torch::nn::LayerNorm norm{nullptr};

 private:
  DinoV2Options options_;
  bool frozen_ = false;
};
TORCH_MODULE(DinoV2);

}  // namespace skelmo::model
