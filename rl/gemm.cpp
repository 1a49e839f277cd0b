#include "rl/gemm.hpp"

#include <oneapi/dnnl/dnnl.hpp>

#include <cstdint>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>
#include <vector>

namespace safehands::rl {

const char* gemm_backend_name(GemmBackend b) { return b == GemmBackend::kOneDnn ? "onednn" : "eigen"; }

GemmBackend gemm_backend_from_name(const std::string& name) {
  if (name == "onednn") return GemmBackend::kOneDnn;
  if (name == "eigen") return GemmBackend::kEigen;
  throw std::invalid_argument("unknown GEMM backend '" + name + "' (onednn, eigen)");
}

namespace {

using Map = Eigen::Map<Eigen::MatrixXf>;
using ConstMap = Eigen::Map<const Eigen::MatrixXf>;

void eigen_gemm(const GemmOperand& A, const GemmOperand& B, float* C, bool accumulate, const float* bias) {
  const ConstMap a(A.data, A.rows, A.cols), b(B.data, B.rows, B.cols);
  const int m = A.transposed ? A.cols : A.rows, n = B.transposed ? B.rows : B.cols;
  Map c(C, m, n);
  // the bias first, then the product accumulates onto it (no zero fill, no second pass)
  if (bias) c.colwise() = Eigen::Map<const Eigen::VectorXf>(bias, m);
  else if (!accumulate) c.setZero();
  if (A.transposed && B.transposed) c.noalias() += a.transpose() * b.transpose();
  else if (A.transposed) c.noalias() += a.transpose() * b;
  else if (B.transposed) c.noalias() += a * b.transpose();
  else c.noalias() += a * b;
}

// oneDNN's matmul computes a row-major dst [M x N] = src [M x K] wei [K x N]. A column-major
// C [m x n] is a row-major C^T [n x m], and C = op(A) op(B) is C^T = op(B)^T op(A)^T: src is
// op(B)^T [n x k], wei op(A)^T [k x m], dst C^T [n x m], each described by the strides of the
// stored column-major matrix, so a transpose is a different stride and not a copy.
struct Key {
  int m, n, k;
  bool ta, tb, accumulate, bias;
  auto tie() const { return std::tie(m, n, k, ta, tb, accumulate, bias); }
  bool operator<(const Key& o) const { return tie() < o.tie(); }
};

struct Primitive {
  dnnl::matmul::primitive_desc pd;
  dnnl::matmul matmul;
};

struct OneDnn {
  dnnl::engine engine{dnnl::engine::kind::cpu, 0};
  std::mutex mutex;
  std::map<Key, Primitive> primitives;  // node-based: references stay valid as it grows

  static dnnl::memory::desc desc(dnnl::memory::dim rows, dnnl::memory::dim cols, dnnl::memory::dim row_stride,
                                 dnnl::memory::dim col_stride) {
    return dnnl::memory::desc({rows, cols}, dnnl::memory::data_type::f32, dnnl::memory::dims{row_stride, col_stride});
  }

  const Primitive& get(const Key& key) {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = primitives.find(key);
    if (it != primitives.end()) return it->second;
    const dnnl::memory::dim m = key.m, n = key.n, k = key.k;
    // src op(B)^T [n x k]: B stored k x n (row stride k, col stride 1 as seen transposed) or,
    // when B is transposed, stored n x k column-major (row stride 1, col stride n)
    const dnnl::memory::desc src = key.tb ? desc(n, k, 1, n) : desc(n, k, k, 1);
    // wei op(A)^T [k x m]: A stored m x k (strides m, 1) or, transposed, stored k x m (1, k)
    const dnnl::memory::desc wei = key.ta ? desc(k, m, 1, k) : desc(k, m, m, 1);
    const dnnl::memory::desc dst = desc(n, m, m, 1);
    dnnl::primitive_attr attr;
    // Our scratchpad, not the library's: Debian's oneDNN keeps one library scratchpad for all
    // primitives and lets a primitive run only on the thread that created it (its build option
    // DNNL_ENABLE_CONCURRENT_EXEC is off), while the two critics run primitives of the same
    // shapes on two threads at once. Each thread brings its own buffer (onednn_gemm).
    attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);
    if (key.accumulate) {
      dnnl::post_ops ops;
      ops.append_sum(1.0f);
      attr.set_post_ops(ops);
    }
    dnnl::matmul::primitive_desc pd =
        key.bias ? dnnl::matmul::primitive_desc(
                       dnnl::matmul::desc(src, wei, desc(1, m, m, 1), dst), attr, engine)
                 : dnnl::matmul::primitive_desc(dnnl::matmul::desc(src, wei, dst), attr, engine);
    return primitives.emplace(key, Primitive{pd, dnnl::matmul(pd)}).first->second;
  }
};

OneDnn& onednn() {
  static OneDnn instance;
  return instance;
}

void onednn_gemm(const GemmOperand& A, const GemmOperand& B, float* C, bool accumulate, const float* bias) {
  const int m = A.transposed ? A.cols : A.rows, k = A.transposed ? A.rows : A.cols;
  const int n = B.transposed ? B.rows : B.cols;
  OneDnn& dnn = onednn();
  const Key key{m, n, k, A.transposed, B.transposed, accumulate, bias != nullptr};
  const Primitive& p = dnn.get(key);
  const dnnl::matmul::primitive_desc& pd = p.pd;
  const dnnl::matmul& mm = p.matmul;
  thread_local dnnl::stream stream(onednn().engine);
  thread_local std::vector<std::uint8_t> scratch;  // this thread's scratchpad, grown to the largest asked
  const dnnl::memory::desc scratch_desc = pd.scratchpad_desc();
  constexpr size_t kAlign = 64;
  if (scratch.size() < scratch_desc.get_size() + kAlign) scratch.resize(scratch_desc.get_size() + kAlign);
  void* aligned = scratch.data() + (kAlign - reinterpret_cast<std::uintptr_t>(scratch.data()) % kAlign) % kAlign;
  dnnl::memory src(pd.src_desc(), dnn.engine, const_cast<float*>(B.data));
  dnnl::memory wei(pd.weights_desc(), dnn.engine, const_cast<float*>(A.data));
  dnnl::memory dst(pd.dst_desc(), dnn.engine, C);
  dnnl::memory pad(scratch_desc, dnn.engine, aligned);
  std::unordered_map<int, dnnl::memory> args = {
      {DNNL_ARG_SRC, src}, {DNNL_ARG_WEIGHTS, wei}, {DNNL_ARG_DST, dst}, {DNNL_ARG_SCRATCHPAD, pad}};
  if (bias) args.emplace(DNNL_ARG_BIAS, dnnl::memory(pd.bias_desc(), dnn.engine, const_cast<float*>(bias)));
  mm.execute(stream, args);
  stream.wait();
}

}  // namespace

void gemm(GemmBackend backend, const GemmOperand& A, const GemmOperand& B, float* C, bool accumulate,
          const float* bias) {
  const int k_a = A.transposed ? A.rows : A.cols, k_b = B.transposed ? B.cols : B.rows;
  if (k_a != k_b) throw std::invalid_argument("gemm: inner dimensions differ");
  if (backend == GemmBackend::kEigen) eigen_gemm(A, B, C, accumulate, bias);
  else onednn_gemm(A, B, C, accumulate, bias);
}

}  // namespace safehands::rl
