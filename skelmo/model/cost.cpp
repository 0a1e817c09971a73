#include "skelmo/model/cost.h"

#include <torch/torch.h>

#include "skelmo/model/denoiser.h"
#include "skelmo/model/dinov2.h"
#include "skelmo/model/topology.h"

namespace skelmo::model {
namespace {

double linear(double tokens, double in, double out) {
  return 2.0 * tokens * in * out;
}
// QK^T and AV for `batch` sequences: `q` queries against `k` keys of width C.
double attention_core(double batch, double q, double k, double c) {
  return 4.0 * batch * q * k * c;
}

// Convolutions of the conv backbone on `images` images of side `side`. Output sizes come from
// running the layers on one blank image, so padding and strides are never restated here.
double conv_backbone_flops(const ConvBackboneImpl& backbone, double images, int64_t side) {
  torch::NoGradGuard no_grad;
  double flops = 0.0;
  auto x = torch::zeros({1, ConvBackboneImpl::kInputChannels, side, side});
  const auto conv = [&](torch::nn::Conv2dImpl& c) {
    x = c.forward(x);
    const auto& w = c.weight;  // [out, in, k, k]
    flops += 2.0 * images * double(x.size(2) * x.size(3)) * double(w.numel());
  };
  for (const auto& child : backbone.stem->children()) {
    if (auto* c = child->as<torch::nn::Conv2dImpl>())
      conv(*c);
    else
      x = child->as<torch::nn::GELUImpl>()->forward(x);
  }
  conv(*backbone.proj.ptr());
  return flops;
}

// A ViT on `images` images of side `side`.
double vit_flops(const DinoV2Impl& vit, double images, int64_t side) {
  const double D = double(vit.dim());
  const int64_t p = (*vit.patch_embed->proj->options.kernel_size())[0];
  const double P = double((side / p) * (side / p)), n = P + 1;
  double per_block = linear(n, D, 4 * D) + attention_core(1, n, n, D) + 2 * linear(n, D, 4 * D);
  return images * (2.0 * P * D * 3 * double(p * p) + double(vit.blocks->size()) * per_block);
}

double backbone_flops(const SkelMoModelImpl& model, double images, int64_t side) {
  return model.backbone ? conv_backbone_flops(*model.backbone, images, side)
                        : vit_flops(*model.dinov2, images, side);
}

}  // namespace

CostDims cost_dims(const Config& config) {
  CostDims d;
  d.batch = config.train.batch_size;
  d.frames = config.data.frames;
  d.joints = std::min<int64_t>(config.data.max_joints, 24);
  d.image = config.data.image_size;
  d.views = config.data.views;
  d.view_size = config.data.view_size;
  d.vertices = config.data.vertex_samples;
  return d;
}

nlohmann::json to_json(const CostDims& d) {
  return {{"batch", d.batch},      {"frames", d.frames}, {"joints", d.joints},
          {"image", d.image},      {"views", d.views},   {"view_size", d.view_size},
          {"vertices", d.vertices}};
}

double ModelCost::total() const {
  double sum = 0.0;
  for (const auto& p : parts) sum += p.flops;
  return sum;
}

double ModelCost::part(const std::string& name) const {
  for (const auto& p : parts)
    if (p.name == name) return p.flops;
  return 0.0;
}

ModelCost forward_flops(const SkelMoModelImpl& model, const CostDims& d) {
  const ModelConfig& cfg = model.config();
  const double B = double(d.batch), L = double(d.frames), J = double(d.joints), C = double(cfg.dim);
  const double T = L + 1, M = double(cfg.blocks);
  const double hidden = double(int64_t(double(cfg.dim) * cfg.mlp_ratio));
  const int64_t grid = d.image / cfg.video.patch;
  const double P = double(grid * grid);
  const int64_t view_grid = d.view_size / cfg.video.patch;
  const double PV = double(view_grid * view_grid);
  const double Nj = B * T * J, Nf = B * L * J, Nx = B * L * P;
  ModelCost cost;
  const auto add = [&](const std::string& name, double flops) {
    cost.parts.push_back({name, flops});
  };
  add("embed_out", linear(B * J, 3, C) + linear(Nf, 3, C) + linear(B, C, C) * 2 + linear(Nf, C, 3));
  add("video_backbone", backbone_flops(model, B * L, d.image));
  const double Cb = model.backbone ? C : double(model.dinov2->dim());
  const double video_in = model.video_in ? linear(B * L * P, Cb, C) : 0.0;
  double encoder = video_in;
  for (int64_t i = 0; i < cfg.video.layers; ++i)
    encoder += 2 * linear(Nx, C, 4 * C) + attention_core(B * L, P, P, C) +
               attention_core(B * P, L, L, C) + 2 * linear(Nx, C, hidden);
  add("video_encoder", encoder);
  if (cfg.injection.enabled)
    add("injection_features", backbone_flops(model, B * double(d.views), d.view_size) +
                                  linear(B * double(d.views) * PV, Cb, C) +
                                  linear(B * J, double(d.vertices), C));
  const double E = double((cfg.hop_cap + 1) * kRelationTypes);
  const double topology = cfg.topology_bias == TopologyBias::embedding ? 2 * linear(Nj, C, E) : 0.0;
  add("skeletal_attention", M * (linear(Nj, C, 4 * C) + attention_core(B * T, J, J, C) + topology));
  add("temporal_attention", M * (linear(Nj, C, 4 * C) + attention_core(B * J, T, T, C)));
  double mlp = M * 2 * linear(Nj, C, hidden);
  if (cfg.fusion.mode == FusionMode::none) {
    add("s_from_x", M * linear(B * L, C, C));
  } else {
    add("s_from_x",
        M * (linear(Nf, C, 2 * C) + linear(Nx, C, 2 * C) + attention_core(B * L, J, P, C)));
    if (cfg.fusion.mode == FusionMode::bidirectional) {
      add("x_from_s",
          M * (linear(Nx, C, 2 * C) + linear(Nf, C, 2 * C) + attention_core(B * L, P, J, C)));
      mlp += M * 2 * linear(Nx, C, hidden);
    }
  }
  if (cfg.injection.enabled)
    add("injection_attention",
        M * (linear(Nj, C, 2 * C) + linear(B * J, C, 2 * C) + attention_core(B, T * J, J, C)));
  add("mlp", mlp);
  return cost;
}

ModelSummary describe_model(const Config& config) {
  torch::NoGradGuard no_grad;
  SkelMoModel model(config.model);
  ModelSummary summary;
  const auto count = count_parameters(*model);
  summary.parameters = count.total;
  summary.trainable = count.trainable;
  summary.dims = cost_dims(config);
  summary.cost = forward_flops(*model, summary.dims);
  return summary;
}

}  // namespace skelmo::model
