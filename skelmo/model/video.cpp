#include "skelmo/model/video.h"

namespace skelmo::model {
namespace {

// The (row, col) of every patch of an h x w grid, row-major -> [h * w, 2].
torch::Tensor patch_grid(int64_t h, int64_t w, const torch::TensorOptions& options) {
  return torch::stack(
      {torch::arange(h, options).repeat_interleave(w), torch::arange(w, options).repeat({h})}, -1);
}

}  // namespace

// Rows fill the first half of the channels, columns the second.
torch::Tensor place_embedding(const torch::Tensor& place, int64_t dim) {
  const auto sizes = place.sizes().slice(0, place.dim() - 1).vec();
  const auto embed = [&](int64_t axis, int64_t d) {
    auto shape = sizes;
    shape.push_back(d);
    return sinusoidal_embedding(place.select(-1, axis).flatten(), d).view(shape);
  };
  return torch::cat({embed(0, dim / 2), embed(1, dim - dim / 2)}, -1).to(place.dtype());
}

torch::Tensor grid_position_embedding(int64_t h, int64_t w, int64_t dim,
                                      const torch::TensorOptions& options) {
  return place_embedding(patch_grid(h, w, options), dim);
}

torch::Tensor place_bias(const torch::Tensor& place, int64_t side, double sigma) {
  const auto grid = patch_grid(side, side, place.options());    // [P, 2]
  const auto d2 = (place.unsqueeze(-2) - grid).pow(2).sum(-1);  // [..., J, P]
  return -d2 / (2.0 * sigma * sigma);
}

torch::Tensor video_change(const torch::Tensor& video, const torch::Tensor& frame_mask) {
  const auto mask = frame_mask.to(video.dtype()).view({video.size(0), video.size(1), 1, 1, 1});
  const auto mean = (video * mask).sum(1, /*keepdim=*/true) /
                    mask.sum(1, /*keepdim=*/true).clamp_min(1.0);  // [B, 1, 3, H, W]
  return (video - mean) * mask;
}

ConvBackboneImpl::ConvBackboneImpl(const ConvBackboneOptions& options) : options_(options) {
  const int64_t dim = options.dim();
  stem = torch::nn::Sequential();
  int64_t stride = 1, channels = kInputChannels;
  for (int64_t stage = 0; stage < 2 && options.patch() % (stride * 2) == 0; ++stage) {
    const int64_t out = std::max<int64_t>(dim >> (2 - stage), 8);  // C/4, then C/2
    stem->push_back(
        torch::nn::Conv2d(torch::nn::Conv2dOptions(channels, out, 3).stride(2).padding(1)));
    stem->push_back(torch::nn::GELU());
    channels = out;
    stride *= 2;
  }
  register_module("stem", stem);
  const int64_t rest = options.patch() / stride;
  proj = register_module(
      "proj", torch::nn::Conv2d(torch::nn::Conv2dOptions(channels, dim, rest).stride(rest)));
  norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
}

torch::Tensor ConvBackboneImpl::forward(const torch::Tensor& images) {
  TORCH_CHECK(images.dim() == 4 && images.size(1) == kInputChannels &&
                  images.size(2) % options_.patch() == 0 && images.size(3) % options_.patch() == 0,
              "conv backbone: images must be [B, 6, H, W] with H, W multiples of patch ",
              options_.patch(), ", got ", images.sizes());
  auto x = stem->is_empty() ? images : stem->forward(images);
  x = proj->forward(x);  // [B, C, h, w]
  const int64_t h = x.size(2), w = x.size(3);
  x = x.flatten(2).transpose(1, 2);  // [B, P, C]
  return norm->forward(x + grid_position_embedding(h, w, options_.dim(), x.options()));
}

VideoEncoderLayerImpl::VideoEncoderLayerImpl(const VideoEncoderOptions& options) {
  const int64_t dim = options.dim();
  const auto ln = [&] { return torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})); };
  const auto mha = MultiHeadAttentionOptions(dim, options.heads()).dropout(options.dropout());
  norm1 = register_module("norm1", ln());
  spatial = register_module("spatial", MultiHeadAttention(mha));
  norm2 = register_module("norm2", ln());
  temporal = register_module("temporal", MultiHeadAttention(mha));
  norm3 = register_module("norm3", ln());
  mlp = register_module(
      "mlp",
      Mlp(MlpOptions(dim, int64_t(double(dim) * options.mlp_ratio())).dropout(options.dropout())));
}

torch::Tensor VideoEncoderLayerImpl::forward(const torch::Tensor& x,
                                             const torch::Tensor& frame_key_mask) {
  auto h = x + spatial->forward(norm1->forward(x), /*seq_dim=*/2);
  h = h + temporal->forward(norm2->forward(h), /*seq_dim=*/1, frame_key_mask);
  return h + mlp->forward(norm3->forward(h));
}

VideoEncoderImpl::VideoEncoderImpl(const VideoEncoderOptions& options) : options_(options) {
  layers = register_module("layers", torch::nn::ModuleList());
  for (int64_t i = 0; i < options.layers(); ++i) layers->push_back(VideoEncoderLayer(options));
  norm =
      register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({options.dim()})));
}

torch::Tensor VideoEncoderImpl::forward(const torch::Tensor& tokens,
                                        const torch::Tensor& frame_mask) {
  TORCH_CHECK(tokens.dim() == 4 && tokens.size(-1) == options_.dim() &&
                  frame_mask.sizes() == tokens.sizes().slice(0, 2),
              "video encoder: tokens ", tokens.sizes(), " and frame_mask ", frame_mask.sizes(),
              " must be [B, L, P, C] and [B, L]");
  const int64_t L = tokens.size(1);
  const auto frames = torch::arange(1, L + 1, tokens.options().dtype(torch::kLong));
  auto x = tokens + sinusoidal_embedding(frames, options_.dim()).to(tokens.dtype()).unsqueeze(1);
  const auto key_mask = frame_mask.to(torch::kBool).view({-1, 1, 1, 1, L});  // [B, 1, 1, 1, L]
  for (const auto& layer : *layers) x = layer->as<VideoEncoderLayer>()->forward(x, key_mask);
  return norm->forward(x);
}

}  // namespace skelmo::model
