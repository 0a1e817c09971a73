#pragma once
// Products of many small matrices, the attention's matmuls (model/attention.h).
//
// LibTorch 1.13's CPU bmm, built without MKL as Debian builds it, runs one GEMM call per matrix
// through the dispatcher (select, as_strided, resolve_conj, mm: microseconds each); attention over
// 24 joints or 17 frames multiplies thousands of 24 x 16 matrices per call, so that overhead, not
// arithmetic, was most of a denoising step (experiments/benchmark-speed). batched_matmul calls
// BLAS (cblas_sgemm) directly for each matrix, parallel over the batch.
#include <torch/torch.h>

namespace skelmo::model {

// a [..., M, K] x b [..., K, N] -> [..., M, N], the leading dimensions broadcast as in
// torch::matmul; differentiable (the backward products take the same path). Float CPU tensors of
// rank >= 3 with small matrices take it; anything else (other dtypes or devices, large matrices,
// where the dispatcher's cost per matrix is small) is torch::matmul.
torch::Tensor batched_matmul(const torch::Tensor& a, const torch::Tensor& b);

}  // namespace skelmo::model
