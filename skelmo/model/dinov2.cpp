#include "skelmo/model/dinov2.h"

#include <set>
#include <sstream>

#include "skelmo/core/error.h"
#include "skelmo/model/safetensors.h"

namespace skelmo::model {
namespace {

namespace F = torch::nn::functional;

std::string shape_text(torch::IntArrayRef sizes) {
  std::ostringstream out;
  out << sizes;
  return out.str();
}

torch::nn::LayerNorm layer_norm(int64_t dim) {
  return torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim}).eps(1e-6));
}

}  // namespace

LayerScaleImpl::LayerScaleImpl(int64_t dim) {
  gamma = register_parameter("gamma", torch::full({dim}, 1e-5));
}

PatchEmbedImpl::PatchEmbedImpl(int64_t dim, int64_t patch) {
  proj = register_module("proj",
                         torch::nn::Conv2d(torch::nn::Conv2dOptions(3, dim, patch).stride(patch)));
}

DinoV2BlockImpl::DinoV2BlockImpl(const DinoV2Options& options) {
  const int64_t dim = options.dim();
  norm1 = register_module("norm1", layer_norm(dim));
  attn =
      register_module("attn", MultiHeadAttention(MultiHeadAttentionOptions(dim, options.heads())));
  ls1 = register_module("ls1", LayerScale(dim));
  norm2 = register_module("norm2", layer_norm(dim));
  mlp = register_module("mlp", Mlp(MlpOptions(dim, int64_t(double(dim) * options.mlp_ratio()))));
  ls2 = register_module("ls2", LayerScale(dim));
}

torch::Tensor DinoV2BlockImpl::forward(const torch::Tensor& x) {
  auto h = x + ls1->forward(attn->forward(norm1->forward(x), 1));
  return h + ls2->forward(mlp->forward(norm2->forward(h)));
}

DinoV2Impl::DinoV2Impl(const DinoV2Options& options) : options_(options) {
  const int64_t dim = options.dim(), grid = options.position_grid();
  cls_token = register_parameter("cls_token", torch::randn({1, 1, dim}) * 1e-6);
  pos_embed = register_parameter("pos_embed", torch::randn({1, 1 + grid * grid, dim}) * 0.02);
  patch_embed = register_module("patch_embed", PatchEmbed(dim, options.patch()));
  blocks = register_module("blocks", torch::nn::ModuleList());
  for (int64_t i = 0; i < options.depth(); ++i) blocks->push_back(DinoV2Block(options));
  norm = register_module("norm", layer_norm(dim));
}

torch::Tensor DinoV2Impl::positions(int64_t h, int64_t w) const {
  const int64_t grid = options_.position_grid(), dim = options_.dim();
  if (h == grid && w == grid) return pos_embed;
  // As the official interpolate_pos_encoding (facebookresearch/dinov2, vision_transformer.py):
  // bicubic by scale factor (h + 0.1) / grid, (w + 0.1) / grid (interpolate_offset 0.1, no
  // antialias), in float32. The kernel maps output to input coordinates with this scale, not with
  // h / grid as resizing by output size does, which moves every interpolated position (38% of the
  // patch tokens' scale on 224 px). recompute_scale_factor(false) keeps the given scale (PyTorch's
  // default, None, does the same; LibTorch 1.13 also warns then).
  // pos_embed [1, 1 + grid^2, C] -> patches [1, C, grid, grid] -> resized [1, C, h, w].
  const auto patches =
      pos_embed.slice(1, 1).to(torch::kFloat).reshape({1, grid, grid, dim}).permute({0, 3, 1, 2});
  const auto scale =
      std::vector<double>{(double(h) + 0.1) / double(grid), (double(w) + 0.1) / double(grid)};
  const auto resized = F::interpolate(patches, F::InterpolateFuncOptions()
                                                   .scale_factor(scale)
                                                   .mode(torch::kBicubic)
                                                   .align_corners(false)
                                                   .recompute_scale_factor(false));
  TORCH_CHECK(resized.size(2) == h && resized.size(3) == w, "dinov2: position grid ", grid, " x ",
              grid, " scaled by ", torch::ArrayRef<double>(scale), " gave ", resized.sizes(),
              ", expected [1, ", dim, ", ", h, ", ", w, "]");
  return torch::cat(
      {pos_embed.slice(1, 0, 1),
       resized.permute({0, 2, 3, 1}).reshape({1, h * w, dim}).to(pos_embed.scalar_type())},
      1);
}

torch::Tensor DinoV2Impl::forward(const torch::Tensor& images) {
  const int64_t p = options_.patch();
  TORCH_CHECK(images.dim() == 4 && images.size(1) == 3 && images.size(2) % p == 0 &&
                  images.size(3) % p == 0,
              "dinov2: images must be [B, 3, H, W] with H, W multiples of ", p, ", got ",
              images.sizes());
  const auto options = images.options();
  const auto mean = torch::tensor({0.485, 0.456, 0.406}, options).view({1, 3, 1, 1});
  const auto std = torch::tensor({0.229, 0.224, 0.225}, options).view({1, 3, 1, 1});
  auto x = patch_embed->forward((images - mean) / std);  // [B, C, h, w]
  const int64_t h = x.size(2), w = x.size(3), B = x.size(0);
  x = x.flatten(2).transpose(1, 2);  // [B, P, C]
  x = torch::cat({cls_token.expand({B, 1, options_.dim()}), x}, 1) + positions(h, w);
  for (const auto& block : *blocks) x = block->as<DinoV2BlockImpl>()->forward(x);
  return norm->forward(x).slice(1, 1);
}

void DinoV2Impl::load(const std::string& path, bool freeze) {
  const auto tensors = read_safetensors(path);
  torch::NoGradGuard no_grad;
  std::set<std::string> used;
  for (auto& item : named_parameters()) {
    const auto found = tensors.find(item.key());
    if (found == tensors.end())
      throw InputError(path + ": tensor '" + item.key() + "' is missing (expected shape " +
                       shape_text(item.value().sizes()) + ")");
    if (found->second.sizes() != item.value().sizes())
      throw InputError(path + ": tensor '" + item.key() + "' has shape " +
                       shape_text(found->second.sizes()) + ", expected " +
                       shape_text(item.value().sizes()) + " (a different DINOv2 size?)");
    item.value().copy_(found->second.to(item.value().dtype()));
    used.insert(item.key());
  }
  for (const auto& [name, tensor] : tensors)
    if (!used.count(name))
      throw InputError(path + ": tensor '" + name + "' " + shape_text(tensor.sizes()) +
                       " is not a parameter of this ViT");
  frozen_ = freeze;
  for (auto& p : parameters()) p.set_requires_grad(!freeze);
  if (freeze) eval();
}

void DinoV2Impl::save(const std::string& path) const {
  std::map<std::string, torch::Tensor> tensors;
  for (const auto& item : named_parameters()) tensors[item.key()] = item.value();
  write_safetensors(path, tensors);
}

}  // namespace skelmo::model
