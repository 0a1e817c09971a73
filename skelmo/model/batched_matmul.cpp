#include "skelmo/model/batched_matmul.h"

#include <ATen/Parallel.h>
#include <cblas.h>

#include <vector>

namespace skelmo::model {
namespace {

// Matrices up to this many multiply-adds take the loop below (an attention's 24 x 16 x 24 is
// 9,216; the injection's 408 x 16 x 24 is 156,672); above it the dispatcher's cost per matrix is
// small beside the arithmetic.
constexpr int64_t kLargestProduct = int64_t(1) << 18;

// a [B, M, K] x b [B, K, N] -> [B, M, N] (a transposed: a [B, K, M]; b transposed: b [B, N, K]),
// contiguous float: one cblas_sgemm per matrix, without the dispatcher (OpenBLAS's small-matrix
// path: ~0.35 us for 24 x 16 x 24 here), parallel over the batch (OpenBLAS runs single-threaded
// inside a parallel region).
torch::Tensor products(const torch::Tensor& a, const torch::Tensor& b, bool transpose_a = false,
                       bool transpose_b = false) {
  const int64_t B = a.size(0), M = a.size(transpose_a ? 2 : 1), K = a.size(transpose_a ? 1 : 2),
                N = b.size(transpose_b ? 1 : 2);
  torch::Tensor c = torch::empty({B, M, N}, a.options());
  const float* ad = a.data_ptr<float>();
  const float* bd = b.data_ptr<float>();
  float* cd = c.data_ptr<float>();
  // Chunks of at least ~64k multiply-adds, so that a thread's work outweighs its start.
  const int64_t grain = std::max<int64_t>(1, (int64_t(1) << 16) / std::max<int64_t>(1, M * K * N));
  at::parallel_for(0, B, grain, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i)
      cblas_sgemm(CblasRowMajor, transpose_a ? CblasTrans : CblasNoTrans,
                  transpose_b ? CblasTrans : CblasNoTrans, int(M), int(N), int(K), 1.0f,
                  ad + i * M * K, int(transpose_a ? M : K), bd + i * K * N,
                  int(transpose_b ? K : N), 0.0f, cd + i * M * N, int(N));
  });
  return c;
}

class BatchedMatmul : public torch::autograd::Function<BatchedMatmul> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& a,
                               const torch::Tensor& b) {
    ctx->save_for_backward({a, b});
    return products(a, b);
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor g = grads[0].contiguous();  // [B, M, N]
    torch::Tensor grad_a, grad_b;
    if (ctx->needs_input_grad(0)) grad_a = products(g, saved[1], false, true);  // g b^T
    if (ctx->needs_input_grad(1)) grad_b = products(saved[0], g, true, false);  // a^T g
    return {grad_a, grad_b};
  }
};

}  // namespace

torch::Tensor batched_matmul(const torch::Tensor& a, const torch::Tensor& b) {
  if (a.dim() < 3 || b.dim() < 3 || !a.device().is_cpu() || !b.device().is_cpu() ||
      a.scalar_type() != torch::kFloat || b.scalar_type() != torch::kFloat)
    return torch::matmul(a, b);
  const int64_t M = a.size(-2), K = a.size(-1), N = b.size(-1);
  TORCH_CHECK(b.size(-2) == K, "batched_matmul: a ", a.sizes(), " and b ", b.sizes(),
              " do not multiply");
  if (M * K * N == 0 || M * K * N > kLargestProduct) return torch::matmul(a, b);
  std::vector<int64_t> batch =
      at::infer_size(a.sizes().slice(0, a.dim() - 2), b.sizes().slice(0, b.dim() - 2));
  std::vector<int64_t> a_shape = batch, b_shape = batch;
  a_shape.insert(a_shape.end(), {M, K});
  b_shape.insert(b_shape.end(), {K, N});
  // Broadcast leading dimensions are materialized (autograd sums their gradients back).
  const torch::Tensor a3 = a.expand(a_shape).reshape({-1, M, K}).contiguous();
  const torch::Tensor b3 = b.expand(b_shape).reshape({-1, K, N}).contiguous();
  batch.insert(batch.end(), {M, N});
  return BatchedMatmul::apply(a3, b3).view(batch);
}

}  // namespace skelmo::model
