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
#include <cstdint>
#include <string>
#include <vector>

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
  // data rounded by round_to_bf16, when the caller keeps it (an operand of several products):
  // onednn_bf16 then reads it instead of rounding data again
  const std::uint16_t* rounded = nullptr;
};

// x [n] rounded to bfloat16 into out (resized), as onednn_bf16 rounds its operands.
void round_to_bf16(const float* x, size_t n, std::vector<std::uint16_t>& out);

// An elementwise function applied to the result in the same pass (oneDNN's eltwise post-op).
enum class GemmActivation { kNone, kElu, kRelu, kTanh };

// C [m x n] (column-major, m = rows of op(A), n = cols of op(B)) = f(op(A) op(B) (+ C when
// `accumulate`) (+ bias[i] on row i when bias is given)), f the activation (the identity by
// default; the oneDNN backends only: Eigen's has no fused form and throws std::invalid_argument).
void gemm(GemmBackend backend, const GemmOperand& A, const GemmOperand& B, float* C, bool accumulate,
          const float* bias = nullptr, GemmActivation activation = GemmActivation::kNone);

}  // namespace safehands::rl
