// The learners' matrix products on every backend against a double-precision product: every
// transpose, accumulation and bias combination; exact where the inputs make the exact result
// representable; within float's rounding for the float backends and within bfloat16's bound
// 2^-8 sum_k |a_ik b_kj| (both operands rounded to 8 significant bits) for onednn_bf16, which
// must also really round (its error exceeds float's).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "rl/gemm.hpp"

namespace safehands::rl {
namespace {

struct Case {
  int m = 37, n = 53, k = 29;
  bool ta = false, tb = false, accumulate = false, bias = false;
};

// a stored column-major matrix of r x c drawn values
std::vector<float> operand(int r, int c, const std::function<float()>& draw) {
  std::vector<float> x(size_t(r) * c);
  for (float& v : x) v = draw();
  return x;
}

// op(X)(i, j) of a stored column-major matrix with `rows` rows
float at(const std::vector<float>& x, int rows, bool transposed, int i, int j) {
  return transposed ? x[size_t(i) * rows + j] : x[size_t(j) * rows + i];
}

struct Result {
  double max_error = 0, max_ratio = 0;  // the largest |C - exact| and its ratio to the bound
};

Result run(GemmBackend backend, const Case& c, const std::function<float()>& draw, double bound_factor) {
  const int a_rows = c.ta ? c.k : c.m, a_cols = c.ta ? c.m : c.k;
  const int b_rows = c.tb ? c.n : c.k, b_cols = c.tb ? c.k : c.n;
  const std::vector<float> A = operand(a_rows, a_cols, draw), B = operand(b_rows, b_cols, draw);
  std::vector<float> bias(size_t(c.m)), C(size_t(c.m) * c.n);
  for (float& v : bias) v = draw();
  for (float& v : C) v = draw();
  const std::vector<float> C0 = C;
  gemm(backend, {A.data(), a_rows, a_cols, c.ta}, {B.data(), b_rows, b_cols, c.tb}, C.data(), c.accumulate,
       c.bias ? bias.data() : nullptr);
  Result r;
  for (int j = 0; j < c.n; ++j)
    for (int i = 0; i < c.m; ++i) {
      double exact = (c.accumulate ? C0[size_t(j) * c.m + i] : 0.0) + (c.bias ? bias[i] : 0.0), magnitude = 0;
      for (int p = 0; p < c.k; ++p) {
        const double ab = double(at(A, a_rows, c.ta, i, p)) * at(B, b_rows, c.tb, p, j);
        exact += ab;
        magnitude += std::abs(ab);
      }
      const double error = std::abs(C[size_t(j) * c.m + i] - exact);
      // float's own rounding of the sum, and the operands' rounding for bfloat16
      const double bound = (bound_factor + 1e-5) * magnitude + 1e-6 * std::abs(exact) + 1e-30;
      r.max_error = std::max(r.max_error, error);
      r.max_ratio = std::max(r.max_ratio, error / bound);
    }
  return r;
}

std::vector<Case> every_case() {
  std::vector<Case> out;
  for (int mask = 0; mask < 16; ++mask) {
    Case c;
    c.ta = mask & 1;
    c.tb = mask & 2;
    c.accumulate = mask & 4;
    c.bias = mask & 8;
    out.push_back(c);
  }
  return out;
}

const GemmBackend kBackends[] = {GemmBackend::kOneDnn, GemmBackend::kOneDnnBf16, GemmBackend::kEigen};

TEST(Gemm, ExactWhereTheExactResultIsRepresentable) {
  // multiples of 1/8 in [-2, 2] have at most 5 significant bits: exact in bfloat16, and their
  // products and sums of 29 are exact in float
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> eighths(-16, 16);
  const auto draw = [&] { return float(eighths(rng)) / 8.0f; };
  for (GemmBackend b : kBackends)
    for (const Case& c : every_case()) {
      const Result r = run(b, c, draw, 0.0);
      EXPECT_EQ(r.max_error, 0.0) << gemm_backend_name(b) << " ta " << c.ta << " tb " << c.tb << " acc "
                                  << c.accumulate << " bias " << c.bias;
    }
}

TEST(Gemm, WithinFloatRoundingAndBfloat16sBound) {
  std::mt19937 rng(11);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  const auto draw = [&] { return normal(rng); };
  for (GemmBackend b : kBackends) {
    const bool bf16 = b == GemmBackend::kOneDnnBf16;
    double largest = 0;
    for (const Case& c : every_case()) {
      const Result r = run(b, c, draw, bf16 ? std::ldexp(1.0, -8) : 0.0);
      EXPECT_LE(r.max_ratio, 1.0) << gemm_backend_name(b) << " ta " << c.ta << " tb " << c.tb << " acc "
                                  << c.accumulate << " bias " << c.bias << ": error " << r.max_error;
      largest = std::max(largest, run(b, c, draw, 0.0).max_ratio);
    }
    // onednn_bf16 really rounds its operands: its error exceeds what float's rounding allows
    if (bf16) {
      EXPECT_GT(largest, 1.0) << "onednn_bf16 computed in float";
    }
  }
}

TEST(Gemm, BackendsByName) {
  for (GemmBackend b : kBackends) EXPECT_EQ(gemm_backend_from_name(gemm_backend_name(b)), b);
  EXPECT_THROW(gemm_backend_from_name("mkl"), std::invalid_argument);
}

}  // namespace
}  // namespace safehands::rl
