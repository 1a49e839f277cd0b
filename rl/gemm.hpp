// The learners' matrix products, C = op(A) op(B) (+ C) (+ bias per row of C), on column-major
// Eigen matrices (features x batch), by oneDNN's matmul (the machine's best GEMM kernels: 1.5-2x
// Eigen 3.4 on our shapes, docs/performance.md) or by Eigen. A primitive is created once per
// shape and kept; the operands are described by their strides, so transposes cost no copy.
// onednn_bf16 rounds both operands to bfloat16 (8 significant bits, round to nearest even) and
// accumulates in float, the mixed precision of GPU training (AMP): on CPUs with AVX512_BF16
// oneDNN's kernels for it run about twice its float rate. Weights, gradients, Adam and
// everything outside the products stay float.
// Results depend on the backend and the thread count, not on anything else: a run is
// deterministic for a given seed, backend and thread count.
#pragma once

#include <Eigen/Dense>
#include <string>

namespace safehands::rl {

enum class GemmBackend { kOneDnn, kOneDnnBf16, kEigen };
const char* gemm_backend_name(GemmBackend b);
GemmBackend gemm_backend_from_name(const std::string& name);  // throws std::invalid_argument
// "oneDNN 2.6.x", the version of the library the learner runs on (for --version and meta.json).
std::string onednn_version();

struct GemmOperand {
  const float* data;
  int rows, cols;          // of the stored column-major matrix
  bool transposed = false; // use its transpose
};

// C [m x n] (column-major, m = rows of op(A), n = cols of op(B)) = op(A) op(B), plus C when
// `accumulate`, plus bias[i] on row i when bias is given.
void gemm(GemmBackend backend, const GemmOperand& A, const GemmOperand& B, float* C, bool accumulate,
          const float* bias = nullptr);

}  // namespace safehands::rl
