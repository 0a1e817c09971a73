#pragma once
// The SkelMo denoiser (paper Sec. 4): joint tokens [B, L+1, J, C] (the rest-pose token at temporal
// index 0, then one token per joint per frame) pass M blocks of
//   skeletal attention (per frame, over joints, with topology terms)
//   temporal attention (per joint, over frames, windowed; the rest token always visible)
//   video-skeleton fusion (per frame: S <- X and X <- S cross-attention, Sec. 4.3)
//   texture-semantic injection (masked cross-attention to the joints' texture features, Sec. 4.2)
//   MLP
// and an output projection to the diffusion target (eps, x0 or v).
//
// What depends only on the sample (video tokens, joint texture features, masks) is computed once
// by `condition()` and reused by every denoising step's `forward()`:
//   const Condition cond = model->condition(in);
//   const diffusion::DenoiseFn fn = [&](auto& x_t, auto& t, auto& drop) {
//     return model->forward(x_t, t, in, cond, drop); };
//   training: diffusion.loss(fn, model->encode_motion(motion, cond),
//   SkelMoModelImpl::motion_mask(in)) sampling: model->decode_motion(diffusion::sample(diffusion,
//   fn, x_T, mask, options), cond)
#include <torch/torch.h>

#include <cstdint>

#include "skelmo/core/config.h"
#include "skelmo/data/model_inputs.h"
#include "skelmo/model/attention.h"
#include "skelmo/model/dinov2.h"
#include "skelmo/model/topology.h"
#include "skelmo/model/video.h"

namespace skelmo::model {

// Everything the denoiser needs that does not change across denoising steps.
struct Condition {
  torch::Tensor video;           // [B, L, P, C] video encoder output F_X^global
  torch::Tensor joint_features;  // [B, J, C] texture features F_S (undefined: injection off)
  torch::Tensor injection_mask;  // [B, J, J] bool
  torch::Tensor parents;         // [B, J] int64, -1 for roots and padding
  torch::Tensor rest;            // [B, J, 3] rest pose (the `offset` representation's origin)
  // [B, L, J, 3] the `search_offset` representation's origin, the rest pose moved by the window's
  // roots (moved_rest); undefined: the rest pose.
  torch::Tensor origin;
  torch::Tensor place;  // [B, J, 2] where each joint is seen in the patch grid (joint_grid_place)
  // [B, L, J, 3] (model.tracks; else undefined): how far the spot under each joint's place has
  // moved in frame l, (row, col) in patches, and 1 while its track holds (point_tracks).
  torch::Tensor tracks;
  // [B, L, J, 3] (model.heading; else undefined): the rest pose turned about the vertical axis by
  // frame l's heading fitted to the tracks, minus the rest pose (track_heading).
  torch::Tensor heading;
};

struct DenoiserBlockOptions {
  DenoiserBlockOptions(int64_t dim, int64_t heads) : dim_(dim), heads_(heads) {}
  TORCH_ARG(int64_t, dim);
  TORCH_ARG(int64_t, heads);
  TORCH_ARG(double, mlp_ratio) = 4.0;
  TORCH_ARG(double, dropout) = 0.0;
  TORCH_ARG(FusionMode, fusion) = FusionMode::bidirectional;
  TORCH_ARG(bool, injection) = true;
  TORCH_ARG(int64_t, injection_heads) = 4;
};

// Per-forward tensors shared by every block.
struct BlockContext {
  TopologyTerm topology;         // skeletal attention terms, index [B, 1, 1, J, J]
  torch::Tensor joint_keys;      // [B, 1, 1, 1, J] bool: real joints as keys
  torch::Tensor temporal_mask;   // [B, 1, 1, L+1, L+1] bool: window, rest token, real frames
  torch::Tensor joint_features;  // [B, J, C] F_S
  torch::Tensor injection_keys;  // [B, 1, (L+1) J, J] bool
  TopologyTerm joint_patch;      // bias [B, 1, 1, J, P]: joints read the patches near them
  TopologyTerm patch_joint;      // bias [B, 1, 1, P, J]: patches read the joints near them
};

// The two streams a block reads and writes.
struct Streams {
  torch::Tensor joints;  // [B, L+1, J, C]
  torch::Tensor video;   // [B, L, P, C]
};

class DenoiserBlockImpl : public torch::nn::Module {
 public:
  explicit DenoiserBlockImpl(const DenoiserBlockOptions& options);
  Streams forward(const Streams& in, const BlockContext& context);

  // The parts, each callable alone (the benchmark times them one by one).
  // x [B, L+1, J, C] -> residual update of the same shape.
  torch::Tensor skeletal_update(const torch::Tensor& h, const BlockContext& context);
  torch::Tensor temporal_update(const torch::Tensor& h, const BlockContext& context);
  torch::Tensor injection_update(const torch::Tensor& h, const BlockContext& context);
  torch::Tensor mlp_update(const torch::Tensor& h);
  // frames [B, L, J, C] (the rest token excluded) and video [B, L, P, C] -> new streams.
  Streams fusion_update(const torch::Tensor& frames, const torch::Tensor& video,
                        const BlockContext& context);

  torch::nn::LayerNorm norm_skeletal{nullptr}, norm_temporal{nullptr}, norm_joints{nullptr},
      norm_video{nullptr}, norm_video_query{nullptr}, norm_video_mlp{nullptr}, norm_inject{nullptr},
      norm_mlp{nullptr};
  MultiHeadAttention skeletal{nullptr}, temporal{nullptr}, s_from_x{nullptr}, x_from_s{nullptr},
      inject{nullptr};
  Mlp mlp{nullptr}, video_mlp{nullptr};
  torch::nn::Linear video_pool{nullptr};

 private:
  DenoiserBlockOptions options_;
};
TORCH_MODULE(DenoiserBlock);

// What a sample's video loses in a forward pass (drop_video codes; a bool true is kDropVideo):
// nothing; all of it, video tokens, tracks and heading, for classifier-free guidance
// (diffusion.cond_dropout); or its patch tokens alone, the cues read by classical vision kept
// (diffusion.patch_dropout).
constexpr int64_t kKeepVideo = 0, kDropVideo = 1, kDropPatches = 2;

// The whole model; the only module that reads the config.
class SkelMoModelImpl : public torch::nn::Module {
 public:
  explicit SkelMoModelImpl(const ModelConfig& config);

  // Once per sample: video tokens, joint texture features, injection mask, parents, and what
  // window_condition() sets.
  Condition condition(const data::ModelInputs& in);
  // The part of condition() that holds for every window of one video: texture features,
  // injection mask, parents and rest pose (window_condition() then sets the rest).
  Condition character_condition(const data::ModelInputs& in);
  // What changes from window to window of one video, in place: the video tokens, the joints'
  // places, tracks, heading and origin.
  void window_condition(const data::ModelInputs& in, Condition& condition);

  // One denoising step. x_t [B, L, J, 3] in the model's representation, t [B] int64 diffusion
  // steps, drop_video [B] (optional): what each sample's video loses, kKeepVideo, kDropVideo or
  // kDropPatches (a bool true is kDropVideo). Returns the prediction [B, L, J, 3], zero on padding.
  torch::Tensor forward(const torch::Tensor& x_t, const torch::Tensor& t,
                        const data::ModelInputs& in, const Condition& condition,
                        const torch::Tensor& drop_video = {});

  // The two halves of condition(): the video encoder output [B, L, P, C], and a Condition with
  // only joint_features [B, J, C] and injection_mask [B, J, J] set.
  torch::Tensor video_condition(const data::ModelInputs& in);
  Condition texture_condition(const data::ModelInputs& in);

  // Backbone patch tokens of images [B, 3, H, W] -> [B, P, C_backbone] (what a dataset may store
  // for a frozen DINOv2). Runs without autograd when the backbone is frozen. The conv backbone
  // also sees `change` [B, 3, H, W], what moved in a video frame (video_change); undefined for a
  // still image, which has none.
  torch::Tensor backbone_features(const torch::Tensor& images, const torch::Tensor& change = {});

  // Global positions [B, L, J, 3] <-> the representation the model works in (model.representation).
  torch::Tensor encode_motion(const torch::Tensor& global, const Condition& condition) const;
  torch::Tensor decode_motion(const torch::Tensor& motion, const Condition& condition) const;

  // The real (frame, joint) entries: [B, L, J] bool.
  static torch::Tensor motion_mask(const data::ModelInputs& in);

  // Joint tokens of step t before the first block: [B, L+1, J, C]; and the per-forward context.
  torch::Tensor embed(const torch::Tensor& x_t, const torch::Tensor& t, const data::ModelInputs& in,
                      const Condition& condition);
  BlockContext context(const data::ModelInputs& in, const Condition& condition, int64_t frames);
  // `condition` with what drop_video [B] (optional, codes as in forward) takes away: the video
  // tokens replaced by the learned null token, and the tracks and heading by none
  // unless only the patches go.
  Condition without_video(const Condition& condition, const torch::Tensor& drop_video);

  const ModelConfig& config() const { return config_; }

  torch::nn::Linear motion_in{nullptr}, rest_in{nullptr}, video_in{nullptr}, view_in{nullptr},
      track_in{nullptr}, heading_in{nullptr}, out{nullptr};
  torch::nn::Sequential time_embed{nullptr};
  TopologyEmbedding topology{nullptr};
  ConvBackbone backbone{nullptr};  // model.video.backbone = conv
  DinoV2 dinov2{nullptr};          // model.video.backbone = dinov2 (registered as "backbone")
  VideoEncoder video_encoder{nullptr};
  torch::nn::ModuleList blocks{nullptr};
  torch::nn::LayerNorm norm_out{nullptr};
  torch::Tensor null_video, unskinned;  // [C] each

 private:
  ModelConfig config_;
};
TORCH_MODULE(SkelMoModel);

// Parameters of a module: all and trainable (requires_grad).
struct ParameterCount {
  int64_t total = 0, trainable = 0;
};
ParameterCount count_parameters(const torch::nn::Module& module);

}  // namespace skelmo::model
