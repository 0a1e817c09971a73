#include "skelmo/model/denoiser.h"

#include "skelmo/core/error.h"
#include "skelmo/fit/tracks.h"
#include "skelmo/model/injection.h"
#include "skelmo/model/representation.h"

namespace skelmo::model {
namespace {

// Width of the joint <-> patch locality prior (place_bias), in patches: a joint's own patch and
// its neighbours get most of the attention at first (logit -0.2 at one patch, -2 at three).
constexpr double kPlaceSigma = 1.5;

// The side of the square patch grid of video tokens [B, L, P, C].
int64_t patch_side(const torch::Tensor& video) {
  return int64_t(std::lround(std::sqrt(double(video.size(2)))));
}

torch::nn::LayerNorm layer_norm(int64_t dim) {
  return torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim}));
}

void check_inputs(const data::ModelInputs& in) {
  TORCH_CHECK(in.rest.dim() == 3 && in.rest.size(2) == 3, "model: rest must be [B, J, 3], got ",
              in.rest.sizes());
  const int64_t B = in.rest.size(0), J = in.rest.size(1);
  TORCH_CHECK(in.joint_mask.sizes() == torch::IntArrayRef({B, J}), "model: joint_mask ",
              in.joint_mask.sizes(), " must be [B, J] = [", B, ", ", J, "]");
  TORCH_CHECK(in.frame_mask.dim() == 2 && in.frame_mask.size(0) == B, "model: frame_mask ",
              in.frame_mask.sizes(), " must be [B, L] with B = ", B);
  TORCH_CHECK(
      in.hops.sizes() == torch::IntArrayRef({B, J, J}) && in.relations.sizes() == in.hops.sizes(),
      "model: hops ", in.hops.sizes(), " and relations ", in.relations.sizes(),
      " must be [B, J, J] = [", B, ", ", J, ", ", J, "]");
  TORCH_CHECK(!in.roots.defined() ||
                  in.roots.sizes() == torch::IntArrayRef({B, in.frame_mask.size(1), 3, 4}),
              "model: roots ", in.roots.sizes(), " must be [B, L, 3, 4]");
}

// The offset representations' origin: per frame with search_offset, else the rest pose.
const torch::Tensor& origin(const Condition& condition) {
  return condition.origin.defined() ? condition.origin : condition.rest;
}

}  // namespace

DenoiserBlockImpl::DenoiserBlockImpl(const DenoiserBlockOptions& options) : options_(options) {
  const int64_t dim = options.dim();
  const auto mha = MultiHeadAttentionOptions(dim, options.heads()).dropout(options.dropout());
  const auto mlp_options =
      MlpOptions(dim, int64_t(double(dim) * options.mlp_ratio())).dropout(options.dropout());
  norm_skeletal = register_module("norm_skeletal", layer_norm(dim));
  skeletal = register_module("skeletal", MultiHeadAttention(mha));
  norm_temporal = register_module("norm_temporal", layer_norm(dim));
  temporal = register_module("temporal", MultiHeadAttention(mha));
  if (options.fusion() == FusionMode::none) {
    video_pool = register_module("video_pool", torch::nn::Linear(dim, dim));
  } else {
    norm_joints = register_module("norm_joints", layer_norm(dim));
    norm_video = register_module("norm_video", layer_norm(dim));
    s_from_x =
        register_module("s_from_x", MultiHeadAttention(MultiHeadAttentionOptions(mha).cross(true)));
    if (options.fusion() == FusionMode::bidirectional) {
      norm_video_query = register_module("norm_video_query", layer_norm(dim));
      x_from_s = register_module("x_from_s",
                                 MultiHeadAttention(MultiHeadAttentionOptions(mha).cross(true)));
      norm_video_mlp = register_module("norm_video_mlp", layer_norm(dim));
      video_mlp = register_module("video_mlp", Mlp(mlp_options));
    }
  }
  if (options.injection()) {
    norm_inject = register_module("norm_inject", layer_norm(dim));
    inject = register_module(
        "inject", MultiHeadAttention(MultiHeadAttentionOptions(dim, options.injection_heads())
                                         .cross(true)
                                         .dropout(options.dropout())));
  }
  norm_mlp = register_module("norm_mlp", layer_norm(dim));
  mlp = register_module("mlp", Mlp(mlp_options));
}

torch::Tensor DenoiserBlockImpl::skeletal_update(const torch::Tensor& h,
                                                 const BlockContext& context) {
  // Per frame over joints: batch [B, L+1], sequence J (dimension 2).
  return skeletal->forward(norm_skeletal->forward(h), 2, context.joint_keys, &context.topology);
}

torch::Tensor DenoiserBlockImpl::temporal_update(const torch::Tensor& h,
                                                 const BlockContext& context) {
  // Per joint over frames: batch [B, J], sequence L+1 (dimension 1).
  return temporal->forward(norm_temporal->forward(h), 1, context.temporal_mask);
}

Streams DenoiserBlockImpl::fusion_update(const torch::Tensor& frames, const torch::Tensor& video,
                                         const BlockContext& context) {
  if (options_.fusion() == FusionMode::none)  // the pooled video feature of each frame, added
    return {frames + video_pool->forward(video.mean(2, /*keepdim=*/true)), video};
  // Per frame: the J joints and the P patches of frame l (batch [B, L], sequence dimension 2).
  // X <- S runs first, so the joints then read video tokens already filtered by this skeleton
  // (and the last block's X <- S is not wasted); both streams go on to the next block.
  const auto s = norm_joints->forward(frames);
  auto v = video;
  if (options_.fusion() == FusionMode::bidirectional) {
    v = v + x_from_s->cross(norm_video_query->forward(video), s, 2, context.joint_keys,
                            &context.patch_joint);  // Eq. 5
    v = v + video_mlp->forward(norm_video_mlp->forward(v));
  }
  return {frames + s_from_x->cross(s, norm_video->forward(v), 2, {}, &context.joint_patch),
          v};  // paper Eq. 4: S <- X
}

torch::Tensor DenoiserBlockImpl::injection_update(const torch::Tensor& h,
                                                  const BlockContext& context) {
  // Queries: every joint of every frame as one sequence of (L+1) J tokens; keys/values: the J
  // joints' texture features. One attention call for the whole batch.
  const int64_t B = h.size(0), C = h.size(3);
  const auto q = norm_inject->forward(h).reshape({B, -1, C});
  return inject->cross(q, context.joint_features, 1, context.injection_keys).view(h.sizes());
}

torch::Tensor DenoiserBlockImpl::mlp_update(const torch::Tensor& h) {
  return mlp->forward(norm_mlp->forward(h));
}

Streams DenoiserBlockImpl::forward(const Streams& in, const BlockContext& context) {
  auto h = in.joints;
  h = h + skeletal_update(h, context);
  h = h + temporal_update(h, context);
  // The rest token (index 0) takes no part in the fusion.
  auto fused = fusion_update(h.slice(1, 1), in.video, context);
  h = torch::cat({h.slice(1, 0, 1), fused.joints}, 1);
  if (options_.injection()) h = h + injection_update(h, context);
  h = h + mlp_update(h);
  return {h, fused.video};
}

SkelMoModelImpl::SkelMoModelImpl(const ModelConfig& config) : config_(config) {
  const int64_t dim = config.dim;
  if (dim % config.heads != 0)
    throw ConfigError("model.dim: " + std::to_string(dim) + " is not a multiple of model.heads " +
                      std::to_string(config.heads));
  if (config.injection.enabled && dim % config.injection.heads != 0)
    throw ConfigError("model.dim: " + std::to_string(dim) +
                      " is not a multiple of model.injection.heads " +
                      std::to_string(config.injection.heads));
  if (config.video.backbone == Backbone::dinov2 && config.video.patch != 14)
    throw ConfigError("model.video.patch: " + std::to_string(config.video.patch) +
                      " with model.video.backbone dinov2, which needs 14");
  motion_in = register_module("motion_in", torch::nn::Linear(3, dim));
  rest_in = register_module("rest_in", torch::nn::Linear(3, dim));  // paper Sec. 4.1: z^0
  time_embed = register_module("time_embed",
                               torch::nn::Sequential(torch::nn::Linear(dim, dim), torch::nn::SiLU(),
                                                     torch::nn::Linear(dim, dim)));
  topology = register_module(
      "topology", TopologyEmbedding(TopologyEmbeddingOptions(dim / config.heads, config.heads)
                                        .hop_cap(config.hop_cap)
                                        .mode(config.topology_bias)));
  int64_t backbone_dim = dim;
  if (config.video.backbone == Backbone::conv) {
    backbone =
        register_module("backbone", ConvBackbone(ConvBackboneOptions(dim, config.video.patch)));
  } else {
    dinov2 = register_module("backbone", DinoV2(DinoV2Options()));
    if (!config.video.weights.empty()) dinov2->load(config.video.weights, config.video.freeze);
    backbone_dim = dinov2->dim();
    video_in = register_module("video_in", torch::nn::Linear(backbone_dim, dim));
  }
  video_encoder =
      register_module("video_encoder", VideoEncoder(VideoEncoderOptions(dim, config.heads)
                                                        .layers(config.video.layers)
                                                        .mlp_ratio(config.mlp_ratio)
                                                        .dropout(config.dropout)));
  null_video = register_parameter("null_video", torch::randn({dim}) * 0.02);
  if (config.injection.enabled) {
    view_in = register_module("view_in", torch::nn::Linear(backbone_dim, dim));
    unskinned = register_parameter("unskinned", torch::randn({dim}) * 0.02);
  }
  blocks = register_module("blocks", torch::nn::ModuleList());
  for (int64_t i = 0; i < config.blocks; ++i)
    blocks->push_back(DenoiserBlock(DenoiserBlockOptions(dim, config.heads)
                                        .mlp_ratio(config.mlp_ratio)
                                        .dropout(config.dropout)
                                        .fusion(config.fusion.mode)
                                        .injection(config.injection.enabled)
                                        .injection_heads(config.injection.heads)));
  if (config.tracks) {
    // Zero at first: a model warm-started from one without tracks begins as that model.
    track_in = register_module("track_in", torch::nn::Linear(3, dim));
    torch::NoGradGuard no_grad;
    track_in->weight.zero_();
    track_in->bias.zero_();
  }
  if (config.heading) {  // zero at first too
    heading_in = register_module("heading_in", torch::nn::Linear(3, dim));
    torch::NoGradGuard no_grad;
    heading_in->weight.zero_();
    heading_in->bias.zero_();
  }
  norm_out = register_module("norm_out", layer_norm(dim));
  out = register_module("out", torch::nn::Linear(dim, 3));
  {
    // A small output at initialization (DiT zero-initializes it; small keeps every gradient
    // alive): with x0 prediction in the offset representation the untrained model then starts
    // near the rest pose held still.
    torch::NoGradGuard no_grad;
    out->weight.mul_(0.1);
    out->bias.zero_();
  }
}

torch::Tensor SkelMoModelImpl::backbone_features(const torch::Tensor& images,
                                                 const torch::Tensor& change) {
  if (backbone)
    return backbone->forward(
        torch::cat({images, change.defined() ? change : torch::zeros_like(images)}, 1));
  if (!dinov2->frozen()) return dinov2->forward(images);
  torch::NoGradGuard no_grad;
  return dinov2->forward(images);
}

Condition SkelMoModelImpl::condition(const data::ModelInputs& in) {
  Condition cond = character_condition(in);
  window_condition(in, cond);
  return cond;
}

Condition SkelMoModelImpl::character_condition(const data::ModelInputs& in) {
  check_inputs(in);
  Condition cond;
  if (config_.injection.enabled) cond = texture_condition(in);
  cond.parents = parents_from_relations(in.relations, in.joint_mask);
  cond.rest = in.rest;
  return cond;
}

void SkelMoModelImpl::window_condition(const data::ModelInputs& in, Condition& cond) {
  cond.video = video_condition(in);
  const int64_t side = patch_side(cond.video);
  // Where the joints stand in the clip's first frame (it need not face the camera).
  const auto first = fit::start_rest(in.rest, in.start_heading, in.joint_mask);
  cond.place = fit::joint_grid_place(first, in.joint_mask, side);
  cond.origin = config_.representation == Representation::search_offset && in.roots.defined()
                    ? moved_rest(in.roots, in.rest, in.joint_mask)
                    : torch::Tensor();
  if (!config_.tracks) return;
  TORCH_CHECK(in.video.defined(),
              "model: model.tracks follows the video frames, which are "
              "missing (precomputed video features only)");
  const double pixels = double(in.video.size(3)), per_patch = pixels / double(side);
  const auto start = fit::joint_grid_place(first, in.joint_mask, in.video.size(3));  // pixels
  const auto track = in.tracks.defined()
                         ? in.tracks
                         : fit::point_tracks(in.video, in.frame_mask, start, in.joint_mask);
  const auto moved = (track.slice(-1, 0, 2) - start.unsqueeze(1)) / per_patch;  // [B, L, J, 2]
  const auto joints = in.joint_mask.to(in.rest.dtype()).view({in.rest.size(0), 1, -1, 1});
  cond.tracks = torch::cat({moved, track.slice(-1, 2)}, -1).to(in.rest.dtype()) * joints;
  if (config_.heading) {
    const auto frames = in.frame_mask.to(in.rest.dtype()).view({in.rest.size(0), -1, 1, 1});
    auto heading = fit::track_heading(track, start, first, in.joint_mask);  // [B, L] from frame 0
    if (in.start_heading.defined())
      heading = heading + in.start_heading.to(heading.dtype()).unsqueeze(1);
    cond.heading = fit::turned_rest_offsets(in.rest, heading, in.joint_mask) * frames;
  }
}

torch::Tensor SkelMoModelImpl::video_condition(const data::ModelInputs& in) {
  const int64_t B = in.rest.size(0), L = in.frame_mask.size(1);
  torch::Tensor tokens;  // [B, L, P, C]
  if (in.video_features.defined()) {
    tokens = in.video_features;
  } else {
    TORCH_CHECK(in.video.dim() == 5 && in.video.size(0) == B && in.video.size(1) == L,
                "model: video ", in.video.sizes(), " must be [B, L, 3, H, W] with B = ", B,
                ", L = ", L);
    const auto flat = backbone_features(in.video.flatten(0, 1),
                                        video_change(in.video, in.frame_mask).flatten(0, 1));
    tokens = flat.view({B, L, flat.size(1), flat.size(2)});
  }
  if (video_in) tokens = video_in->forward(tokens);
  return video_encoder->forward(tokens, in.frame_mask);
}

Condition SkelMoModelImpl::texture_condition(const data::ModelInputs& in) {
  TORCH_CHECK(config_.injection.enabled, "model: texture features with injection disabled");
  const int64_t B = in.rest.size(0);
  torch::Tensor features;  // [B, N, P, C_backbone]
  if (in.view_features.defined()) {
    features = in.view_features;
  } else {
    TORCH_CHECK(in.views.dim() == 5 && in.views.size(0) == B, "model: views ", in.views.sizes(),
                " must be [B, N, 3, H, W] with B = ", B);
    const auto flat = backbone_features(in.views.flatten(0, 1));
    features = flat.view({B, in.views.size(1), flat.size(1), flat.size(2)});
  }
  const int64_t N = features.size(1), P = features.size(2);
  const auto side = int64_t(std::lround(std::sqrt(double(P))));
  TORCH_CHECK(side * side == P, "model: view features ", features.sizes(),
              " must have a square patch grid");
  const auto maps = view_in->forward(features).transpose(2, 3).reshape(
      {B, N, config_.dim, side, side});  // [B, N, C, h, w]
  const auto texture = joint_texture_features(maps, in.projections, in.visibility, in.skin);
  Condition cond;
  cond.joint_features = torch::where(texture.skinned.unsqueeze(-1), texture.features,
                                     unskinned.expand_as(texture.features));
  cond.injection_mask = injection_mask(in.skin, in.joint_mask, config_.injection.mask);
  return cond;
}

torch::Tensor SkelMoModelImpl::embed(const torch::Tensor& x_t, const torch::Tensor& t,
                                     const data::ModelInputs& in, const Condition& condition) {
  const int64_t B = in.rest.size(0), J = in.rest.size(1), L = in.frame_mask.size(1);
  TORCH_CHECK(x_t.sizes() == torch::IntArrayRef({B, L, J, 3}), "model: x_t ", x_t.sizes(),
              " must be [B, L, J, 3] = [", B, ", ", L, ", ", J, ", 3]");
  TORCH_CHECK(t.dim() == 1 && t.size(0) == B, "model: t ", t.sizes(), " must be [B] with B = ", B);
  // The rest token always carries the rest pose itself (parent-relative for `relative`).
  const auto rest = config_.representation == Representation::relative
                        ? to_relative(in.rest, condition.parents)
                        : in.rest;
  // Every token of joint j, the rest token and its L frames, also carries what j is (its rest
  // position) and where it would be seen (its place): at high noise x_t says neither.
  const auto rest_embedding = rest_in->forward(rest).unsqueeze(1);  // [B, 1, J, C]
  const auto place = place_embedding(condition.place, config_.dim).unsqueeze(1);
  auto frames_in = motion_in->forward(x_t) + rest_embedding;  // [B, L, J, C]
  if (track_in) frames_in = frames_in + track_in->forward(condition.tracks);
  if (heading_in) frames_in = frames_in + heading_in->forward(condition.heading);
  auto h = torch::cat({rest_embedding, frames_in}, 1) + place;
  const auto time = time_embed->forward(sinusoidal_embedding(t, config_.dim).to(h.dtype()));
  const auto frames = torch::arange(L + 1, t.options().dtype(torch::kLong));
  const auto position = sinusoidal_embedding(frames, config_.dim).to(h.dtype());  // [L+1, C]
  return h + time.view({B, 1, 1, -1}) + position.unsqueeze(1);
}

BlockContext SkelMoModelImpl::context(const data::ModelInputs& in, const Condition& condition,
                                      int64_t frames) {
  const int64_t B = in.rest.size(0), J = in.rest.size(1), T = frames + 1;
  BlockContext ctx;
  ctx.topology = topology->forward(in.hops, in.relations);
  const auto joints = in.joint_mask.to(torch::kBool);
  ctx.joint_keys = joints.view({B, 1, 1, 1, J});
  // Band |i - j| <= window / 2 over token indices, the rest token (index 0) always visible, and
  // padded frames never seen.
  const auto index = torch::arange(T, in.frame_mask.options().dtype(torch::kLong));
  const auto band = (index.unsqueeze(1) - index.unsqueeze(0)).abs() <= config_.temporal_window / 2;
  const auto band_rest = band | (index == 0).unsqueeze(0);  // [T, T]
  const auto keys = torch::cat(
      {torch::ones({B, 1}, joints.options()), in.frame_mask.to(torch::kBool)}, 1);  // [B, T]
  ctx.temporal_mask = (band_rest.unsqueeze(0) & keys.unsqueeze(1)).unsqueeze(1).unsqueeze(1);
  // Joints and patches read each other near the joint's place: its rest place, or with tracks
  // where that place has moved to in each frame.
  const auto place = condition.tracks.defined()
                         ? condition.place.unsqueeze(1) + condition.tracks.slice(-1, 0, 2)
                         : condition.place.unsqueeze(1);  // [B, L or 1, J, 2]
  const auto near = place_bias(place, patch_side(condition.video), kPlaceSigma);  // [B, *, J, P]
  ctx.joint_patch.bias = near.unsqueeze(2);                                       // [B, *, 1, J, P]
  ctx.patch_joint.bias = near.transpose(-1, -2).unsqueeze(2);                     // [B, *, 1, P, J]
  if (config_.injection.enabled) {
    ctx.joint_features = condition.joint_features;
    ctx.injection_keys =
        condition.injection_mask.unsqueeze(1).expand({B, T, J, J}).reshape({B, 1, T * J, J});
  }
  return ctx;
}

Condition SkelMoModelImpl::without_video(const Condition& condition,
                                         const torch::Tensor& drop_video) {
  if (!drop_video.defined()) return condition;
  TORCH_CHECK(drop_video.dim() == 1 && drop_video.size(0) == condition.video.size(0),
              "model: drop_video ", drop_video.sizes(), " must be [B]");
  const auto code = drop_video.to(torch::kLong).view({-1, 1, 1, 1});
  Condition out = condition;
  out.video =
      torch::where(code != kKeepVideo, null_video.expand_as(condition.video), condition.video);
  if (condition.tracks.defined())
    out.tracks =
        torch::where(code == kDropVideo, torch::zeros_like(condition.tracks), condition.tracks);
  if (condition.heading.defined())
    out.heading =
        torch::where(code == kDropVideo, torch::zeros_like(condition.heading), condition.heading);
  return out;
}

torch::Tensor SkelMoModelImpl::forward(const torch::Tensor& x_t, const torch::Tensor& t,
                                       const data::ModelInputs& in, const Condition& condition,
                                       const torch::Tensor& drop_video) {
  check_inputs(in);
  const int64_t L = in.frame_mask.size(1);
  TORCH_CHECK(condition.video.dim() == 4 && condition.video.size(1) == L, "model: condition video ",
              condition.video.sizes(), " must be [B, L, P, C] with L = ", L);
  const Condition cond = without_video(condition, drop_video);
  Streams streams{embed(x_t, t, in, cond), cond.video};
  const BlockContext ctx = context(in, cond, L);
  for (const auto& block : *blocks) streams = block->as<DenoiserBlockImpl>()->forward(streams, ctx);
  const auto y = out->forward(norm_out->forward(streams.joints.slice(1, 1)));  // [B, L, J, 3]
  return y * motion_mask(in).unsqueeze(-1).to(y.dtype());
}

torch::Tensor SkelMoModelImpl::encode_motion(const torch::Tensor& global,
                                             const Condition& condition) const {
  return to_representation(config_.representation, global, condition.parents, origin(condition));
}

torch::Tensor SkelMoModelImpl::decode_motion(const torch::Tensor& motion,
                                             const Condition& condition) const {
  return from_representation(config_.representation, motion, condition.parents, origin(condition));
}

torch::Tensor SkelMoModelImpl::motion_mask(const data::ModelInputs& in) {
  return in.frame_mask.to(torch::kBool).unsqueeze(2) & in.joint_mask.to(torch::kBool).unsqueeze(1);
}

ParameterCount count_parameters(const torch::nn::Module& module) {
  ParameterCount count;
  for (const auto& p : module.parameters()) {
    count.total += p.numel();
    if (p.requires_grad()) count.trainable += p.numel();
  }
  return count;
}

}  // namespace skelmo::model
