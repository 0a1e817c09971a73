#include "skelmo/model/attention.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "skelmo/model/batched_matmul.h"

namespace skelmo::model {
namespace {

int64_t wrap_dim(int64_t dim, int64_t rank) {
  const int64_t d = dim < 0 ? dim + rank : dim;
  TORCH_CHECK(d >= 0 && d < rank, "sequence dimension ", dim, " out of range for rank ", rank);
  return d;
}

// t [d0, ..., d(n-1), parts * H * Ch] with the sequence at `seq` (< n)
//   -> `parts` tensors [batch..., H, S, Ch] (views; the matmuls that follow make them contiguous).
std::vector<torch::Tensor> to_heads(const torch::Tensor& t, int64_t seq, int64_t parts,
                                    int64_t heads) {
  const int64_t n = t.dim() - 1;
  std::vector<int64_t> sizes(t.sizes().begin(), t.sizes().end() - 1);
  const int64_t head_dim = t.size(-1) / (parts * heads);
  sizes.insert(sizes.end(), {parts, heads, head_dim});
  std::vector<int64_t> perm = {n};
  for (int64_t i = 0; i < n; ++i)
    if (i != seq) perm.push_back(i);
  perm.insert(perm.end(), {n + 1, seq, n + 2});
  return t.view(sizes).permute(perm).unbind(0);
}

// o [batch..., H, S, Ch] -> [d0, ..., d(n-1), H * Ch] with the sequence back at `seq`.
torch::Tensor from_heads(const torch::Tensor& o, int64_t seq, int64_t n) {
  std::vector<int64_t> perm;
  int64_t batch = 0;
  for (int64_t i = 0; i < n; ++i) perm.push_back(i == seq ? n : batch++);
  perm.insert(perm.end(), {n - 1, n + 1});
  auto moved = o.permute(perm);
  std::vector<int64_t> sizes(moved.sizes().begin(), moved.sizes().end() - 2);
  sizes.push_back(o.size(-3) * o.size(-1));
  return moved.reshape(sizes);
}

}  // namespace

torch::Tensor attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                        const torch::Tensor& mask, const TopologyTerm* topology) {
  TORCH_CHECK(q.dim() >= 3 && k.dim() == q.dim() && v.dim() == q.dim(),
              "attention: q, k, v must have the same rank >= 3, got q ", q.sizes(), " k ",
              k.sizes(), " v ", v.sizes());
  TORCH_CHECK(q.size(-1) == k.size(-1) && k.size(-2) == v.size(-2), "attention: q ", q.sizes(),
              " k ", k.sizes(), " v ", v.sizes(), " do not match");
  // The 1/sqrt(C) scale goes on q (and the query table), the smaller tensors, not on the logits.
  const double scale = 1.0 / std::sqrt(double(q.size(-1)));
  const auto qs = q * scale;
  auto logits = batched_matmul(qs, k.transpose(-2, -1));  // [..., H, Q, K]
  if (topology != nullptr) {
    if (topology->key_table.defined() || topology->query_table.defined()) {
      // The per-pair embeddings e[b, i, j] = table[index[b, i, j]] are small ([B, Q, K, C]); the
      // terms are then one batched matmul per sample and query (key) joint, over all frames and
      // heads at once. Gathering from q . table^T instead is 2x slower on CPU (scatter backward).
      const auto& index = topology->index;  // [B, 1, ..., 1, Q, K]
      const int64_t B = q.size(0), Q = q.size(-2), K = k.size(-2), C = q.size(-1);
      TORCH_CHECK(index.dim() == q.dim() && index.size(-2) == Q && index.size(-1) == K &&
                      index.numel() == index.size(0) * Q * K && index.size(0) == B,
                  "attention: topology index ", index.sizes(),
                  " must be [B, 1, ..., 1, Q, K] for q ", q.sizes());
      const auto flat = index.reshape({-1});
      const auto qm = qs.flatten(1, -3).transpose(1, 2);  // [B, Q, M, C], M = the middle dims
      const auto shape = logits.sizes().vec();
      const int64_t M = qm.size(2);
      logits = logits.reshape({B, M, Q, K});  // a view: the matmul output is contiguous
      if (topology->key_table.defined()) {
        const auto e = topology->key_table.index_select(0, flat).view({B, Q, K, C});
        const auto term = batched_matmul(qm, e.transpose(-2, -1));  // [B, Q, M, K]
        logits = logits + term.transpose(1, 2);
      }
      if (topology->query_table.defined()) {
        const auto e = (topology->query_table * scale).index_select(0, flat).view({B, Q, K, C});
        const auto km = k.flatten(1, -3).transpose(1, 2);               // [B, K, M, C]
        const auto term = batched_matmul(km, e.permute({0, 2, 3, 1}));  // [B, K, M, Q]
        logits = logits + term.permute({0, 2, 3, 1});                   // [B, M, Q, K]
      }
      logits = logits.view(shape);
    }
    if (topology->bias.defined()) logits = logits + topology->bias;
  }
  if (mask.defined()) {
    // An additive bias built on the small broadcast mask (cheaper than masked_fill on the logits),
    // with the lowest finite value, not -inf: a fully masked row becomes uniform instead of NaN.
    const auto bias = torch::zeros(mask.sizes(), logits.options())
                          .masked_fill(mask.logical_not(), std::numeric_limits<float>::lowest());
    logits = logits + bias;
  }
  auto out = batched_matmul(torch::softmax(logits, -1), v);  // [..., H, Q, C]
  if (mask.defined()) {
    const auto valid = mask.any(-1, /*keepdim=*/true);  // [..., Q, 1], small: mask is broadcast
    if (!valid.all().item<bool>()) out = out * valid.to(out.dtype());
  }
  return out;
}

MultiHeadAttentionImpl::MultiHeadAttentionImpl(const MultiHeadAttentionOptions& options)
    : options_(options) {
  const int64_t dim = options.dim();
  TORCH_CHECK(dim % options.heads() == 0, "attention: dim ", dim, " is not a multiple of heads ",
              options.heads());
  const int64_t kv_dim = options.kv_dim() > 0 ? options.kv_dim() : dim;
  if (options.cross()) {
    q = register_module("q", torch::nn::Linear(dim, dim));
    kv = register_module("kv", torch::nn::Linear(kv_dim, 2 * dim));
  } else {
    qkv = register_module("qkv", torch::nn::Linear(dim, 3 * dim));
  }
  proj = register_module("proj", torch::nn::Linear(dim, dim));
}

torch::Tensor MultiHeadAttentionImpl::forward(const torch::Tensor& x, int64_t seq_dim,
                                              const torch::Tensor& mask,
                                              const TopologyTerm* topology) {
  TORCH_CHECK(!options_.cross(), "attention: a cross-attention module called as self-attention");
  TORCH_CHECK(x.dim() >= 2 && x.size(-1) == options_.dim(), "attention: x ", x.sizes(),
              " does not end in dim ", options_.dim());
  const int64_t n = x.dim() - 1;
  const int64_t seq = wrap_dim(seq_dim, x.dim());
  TORCH_CHECK(seq < n, "attention: the sequence dimension cannot be the channel dimension");
  const auto heads = to_heads(qkv->forward(x), seq, 3, options_.heads());
  const auto out = attention(heads[0], heads[1], heads[2], mask, topology);
  return inverted_dropout(proj->forward(from_heads(out, seq, n)), options_.dropout(),
                          is_training());
}

torch::Tensor MultiHeadAttentionImpl::cross(const torch::Tensor& x, const torch::Tensor& context,
                                            int64_t seq_dim, const torch::Tensor& mask,
                                            const TopologyTerm* terms) {
  TORCH_CHECK(options_.cross(), "attention: a self-attention module called as cross-attention");
  TORCH_CHECK(x.dim() >= 2 && x.size(-1) == options_.dim() && context.dim() == x.dim(),
              "attention: x ", x.sizes(), " and context ", context.sizes(), " do not match");
  const int64_t n = x.dim() - 1;
  const int64_t seq = wrap_dim(seq_dim, x.dim());
  TORCH_CHECK(seq < n, "attention: the sequence dimension cannot be the channel dimension");
  const auto queries = to_heads(q->forward(x), seq, 1, options_.heads());
  const auto keys = to_heads(kv->forward(context), seq, 2, options_.heads());
  const auto out = attention(queries[0], keys[0], keys[1], mask, terms);
  return inverted_dropout(proj->forward(from_heads(out, seq, n)), options_.dropout(),
                          is_training());
}

MlpImpl::MlpImpl(const MlpOptions& options) : dropout_(options.dropout()) {
  fc1 = register_module("fc1", torch::nn::Linear(options.dim(), options.hidden()));
  fc2 = register_module("fc2", torch::nn::Linear(options.hidden(), options.dim()));
}

torch::Tensor MlpImpl::forward(const torch::Tensor& x) {
  const auto h = inverted_dropout(torch::gelu(fc1->forward(x)), dropout_, is_training());
  return inverted_dropout(fc2->forward(h), dropout_, is_training());
}

namespace {

// A keyed 32-bit hash (Wellons' "lowbias32", twice): a counter-based random stream that any thread
// can compute at any index, in 8-wide integer vector code.
inline uint32_t mix32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  return x ^ (x >> 16);
}

__attribute__((target_clones("avx2", "default"))) void fill_keep_scale(float* out, int64_t begin,
                                                                       int64_t end, uint32_t key0,
                                                                       uint32_t key1,
                                                                       uint32_t threshold,
                                                                       float scale) {
  for (int64_t i = begin; i < end; ++i)
    out[i] = mix32(mix32(uint32_t(i) ^ key0) ^ key1) >= threshold ? scale : 0.0f;
}

}  // namespace

torch::Tensor dropout_keep_scale(torch::IntArrayRef sizes, double p,
                                 const torch::TensorOptions& options) {
  TORCH_CHECK(p >= 0.0 && p < 1.0, "dropout: p ", p, " must be in [0, 1)");
  // The key comes from torch's generator, so torch::manual_seed makes the masks repeatable.
  const auto key = torch::randint(std::numeric_limits<int32_t>::max(), {2}, torch::kLong);
  const auto k = key.accessor<int64_t, 1>();
  auto keep = torch::empty(sizes, options.dtype(torch::kFloat));
  const int64_t n = keep.numel();
  TORCH_CHECK(n <= std::numeric_limits<uint32_t>::max(), "dropout: ", n, " values is too many");
  const auto threshold = uint32_t(std::min(p * 4294967296.0, 4294967295.0));
  const float scale = float(1.0 / (1.0 - p));
  float* out = keep.data_ptr<float>();
  at::parallel_for(0, n, 1 << 16, [&](int64_t begin, int64_t end) {
    fill_keep_scale(out, begin, end, uint32_t(k[0]), uint32_t(k[1]), threshold, scale);
  });
  return keep.to(options.dtype());
}

torch::Tensor inverted_dropout(const torch::Tensor& x, double p, bool training) {
  if (!training || p <= 0.0) return x;
  return x * dropout_keep_scale(x.sizes(), p, x.options());
}

torch::Tensor sinusoidal_embedding(const torch::Tensor& positions, int64_t dim) {
  const int64_t half = dim / 2;
  const auto options = torch::TensorOptions().dtype(torch::kFloat).device(positions.device());
  const auto freqs = torch::exp(torch::arange(half, options) *
                                (-std::log(10000.0) / double(std::max<int64_t>(half, 1))));
  const auto args = positions.to(torch::kFloat).unsqueeze(-1) * freqs;  // [N, C/2]
  auto emb = torch::cat({torch::cos(args), torch::sin(args)}, -1);
  if (dim % 2 == 1) emb = torch::cat({emb, torch::zeros({emb.size(0), 1}, options)}, -1);
  return emb;
}

}  // namespace skelmo::model
