#pragma once
// The one attention of the model, and the multi-head module every attention layer is built from.
//
// Every attention in SkelMo (skeletal, temporal, video spatial/temporal, both fusion paths, texture
// injection, DINOv2) goes through `attention()`. Frames, joints and patches are folded into the
// leading (batch) dimensions so that each attention is a handful of large tensor operations, never
// a loop: on CPU, per-op overhead and not arithmetic bounds the step (DESIGN.md, "Training on 2 CPU
// cores").
#include <torch/torch.h>

#include <cstdint>

namespace skelmo::model {

// Additive topology terms of skeletal attention (AnyTop form, paper Sec. 4.1):
//   logit[i, j] += q_i . key_table[index_ij] + query_table[index_ij] . k_j   (embedding mode)
//   logit[i, j] += bias[..., h, i, j]  (scalar mode; added after the 1/sqrt(C) scaling)
// `index` holds one row of the tables per (query, key) pair: [B, 1, ..., 1, Q, K] int64 with q's
// rank and first dimension, broadcast over heads and q's other leading dimensions (frames); k must
// have q's leading dimensions. Tables are [E, C] (shared by all heads); `bias` is broadcastable to
// [..., H, Q, K]. Undefined members are skipped.
struct TopologyTerm {
  torch::Tensor index, key_table, query_table, bias;
};

// Scaled dot-product attention.
//   q [..., H, Q, C], k [..., H, K, C], v [..., H, K, C] -> [..., H, Q, C]
// `mask` (bool, true = may attend) broadcasts to [..., H, Q, K]. A query row whose keys are all
// masked gets zeros (never NaN, also in the backward pass).
torch::Tensor attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                        const torch::Tensor& mask = {}, const TopologyTerm* topology = nullptr);

struct MultiHeadAttentionOptions {
  MultiHeadAttentionOptions(int64_t dim, int64_t heads) : dim_(dim), heads_(heads) {}
  TORCH_ARG(int64_t, dim);
  TORCH_ARG(int64_t, heads);
  // Width of the key/value input for cross-attention; 0 = dim.
  TORCH_ARG(int64_t, kv_dim) = 0;
  // Self-attention projects q, k, v with one fused `qkv` Linear; cross-attention uses `q` and `kv`.
  TORCH_ARG(bool, cross) = false;
  TORCH_ARG(double, dropout) = 0.0;
};

// Multi-head attention over one axis of token tensors, without moving that axis first: the
// projections run on the tokens where they lie (one large GEMM), and only q/k/v are permuted.
// Parameter names follow timm/DINOv2 (`qkv`, `proj`).
class MultiHeadAttentionImpl : public torch::nn::Module {
 public:
  explicit MultiHeadAttentionImpl(const MultiHeadAttentionOptions& options);

  // Self-attention along dimension `seq_dim` of x [..., C]; every other dimension but the last is
  // a batch dimension. mask broadcasts to [batch..., H, S, S]. Returns x's shape.
  torch::Tensor forward(const torch::Tensor& x, int64_t seq_dim, const torch::Tensor& mask = {},
                        const TopologyTerm* topology = nullptr);

  // Cross-attention: queries along `seq_dim` of x [..., Q, C], keys/values along `seq_dim` of
  // context [..., K, kv_dim]; the batch dimensions of both must match or broadcast.
  // mask broadcasts to [batch..., H, Q, K]; `terms` as in attention(). Returns x's shape.
  torch::Tensor cross(const torch::Tensor& x, const torch::Tensor& context, int64_t seq_dim,
                      const torch::Tensor& mask = {}, const TopologyTerm* terms = nullptr);

  const MultiHeadAttentionOptions& options() const { return options_; }

  torch::nn::Linear qkv{nullptr}, q{nullptr}, kv{nullptr}, proj{nullptr};

 private:
  MultiHeadAttentionOptions options_;
};
TORCH_MODULE(MultiHeadAttention);

struct MlpOptions {
  MlpOptions(int64_t dim, int64_t hidden) : dim_(dim), hidden_(hidden) {}
  TORCH_ARG(int64_t, dim);
  TORCH_ARG(int64_t, hidden);
  TORCH_ARG(double, dropout) = 0.0;
};

// Linear -> GELU -> Linear (timm names fc1, fc2). x [..., C] -> [..., C].
class MlpImpl : public torch::nn::Module {
 public:
  explicit MlpImpl(const MlpOptions& options);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};

 private:
  double dropout_;
};
TORCH_MODULE(Mlp);

// Inverted dropout in training (x [...] -> same): x times dropout_keep_scale. Same contract as
// torch::dropout; LibTorch 1.13 without MKL draws its random numbers on one thread (uniform_
// and bernoulli_ were 10-20% of a small.yaml step).
torch::Tensor inverted_dropout(const torch::Tensor& x, double p, bool training);

// A dropout mask of `sizes`: 0 with probability p, else 1 / (1 - p), from a counter-based hash
// keyed by two draws of torch's generator (repeatable under torch::manual_seed, the same at any
// thread count), filled in parallel.
torch::Tensor dropout_keep_scale(torch::IntArrayRef sizes, double p,
                                 const torch::TensorOptions& options);

// Sinusoidal embedding of positions or timesteps: positions [N] (any dtype) -> [N, C] float.
torch::Tensor sinusoidal_embedding(const torch::Tensor& positions, int64_t dim);

}  // namespace skelmo::model
