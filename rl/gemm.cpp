#include "rl/gemm.hpp"

#include <oneapi/dnnl/dnnl.hpp>

#include <cstdint>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace safehands::rl {

const char* gemm_backend_name(GemmBackend b) {
  switch (b) {
    case GemmBackend::kOneDnn: return "onednn";
    case GemmBackend::kOneDnnBf16: return "onednn_bf16";
    case GemmBackend::kEigen: return "eigen";
  }
  return "?";
}

GemmBackend gemm_backend_from_name(const std::string& name) {
  for (GemmBackend b : {GemmBackend::kOneDnn, GemmBackend::kOneDnnBf16, GemmBackend::kEigen})
    if (name == gemm_backend_name(b)) return b;
  throw std::invalid_argument("unknown GEMM backend '" + name + "' (onednn, onednn_bf16, eigen)");
}

namespace {

using Map = Eigen::Map<Eigen::MatrixXf>;
using ConstMap = Eigen::Map<const Eigen::MatrixXf>;

void eigen_gemm(const GemmOperand& A, const GemmOperand& B, float* C, bool accumulate, const float* bias) {
  const ConstMap a(A.data, A.rows, A.cols), b(B.data, B.rows, B.cols);
  const int m = A.transposed ? A.cols : A.rows, n = B.transposed ? B.rows : B.cols;
  Map c(C, m, n);
  // the bias first, then the product accumulates onto it (no zero fill, no second pass)
  if (bias && accumulate) c.colwise() += Eigen::Map<const Eigen::VectorXf>(bias, m);
  else if (bias) c.colwise() = Eigen::Map<const Eigen::VectorXf>(bias, m);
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
  bool ta, tb, accumulate, bias, bf16;
  GemmActivation activation;
  auto tie() const { return std::tie(m, n, k, ta, tb, accumulate, bias, bf16, activation); }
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
                                 dnnl::memory::dim col_stride,
                                 dnnl::memory::data_type type = dnnl::memory::data_type::f32) {
    return dnnl::memory::desc({rows, cols}, type, dnnl::memory::dims{row_stride, col_stride});
  }

  const Primitive& get(const Key& key) {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = primitives.find(key);
    if (it != primitives.end()) return it->second;
    const dnnl::memory::dim m = key.m, n = key.n, k = key.k;
    // src op(B)^T [n x k]: B stored k x n (row stride k, col stride 1 as seen transposed) or,
    // when B is transposed, stored n x k column-major (row stride 1, col stride n)
    const auto in = key.bf16 ? dnnl::memory::data_type::bf16 : dnnl::memory::data_type::f32;
    const dnnl::memory::desc src = key.tb ? desc(n, k, 1, n, in) : desc(n, k, k, 1, in);
    // wei op(A)^T [k x m]: A stored m x k (strides m, 1) or, transposed, stored k x m (1, k)
    const dnnl::memory::desc wei = key.ta ? desc(k, m, 1, k, in) : desc(k, m, m, 1, in);
    const dnnl::memory::desc dst = desc(n, m, m, 1);
    dnnl::primitive_attr attr;
    // Our scratchpad, not the library's: Debian's oneDNN keeps one library scratchpad for all
    // primitives and lets a primitive run only on the thread that created it (its build option
    // DNNL_ENABLE_CONCURRENT_EXEC is off), while the two critics run primitives of the same
    // shapes on two threads at once. Each thread brings its own buffer (onednn_gemm).
    attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);
    dnnl::post_ops ops;
    if (key.accumulate) ops.append_sum(1.0f);
    switch (key.activation) {  // ELU with alpha 1: x for x > 0, exp(x) - 1 otherwise
      case GemmActivation::kNone: break;
      case GemmActivation::kElu: ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_elu, 1.0f, 0.0f); break;
      case GemmActivation::kRelu: ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_relu, 0.0f, 0.0f); break;
      case GemmActivation::kTanh: ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_tanh, 0.0f, 0.0f); break;
    }
    attr.set_post_ops(ops);
    dnnl::matmul::primitive_desc pd;
    try {
      pd = key.bias ? dnnl::matmul::primitive_desc(dnnl::matmul::desc(src, wei, desc(1, m, m, 1), dst), attr, engine)
                    : dnnl::matmul::primitive_desc(dnnl::matmul::desc(src, wei, dst), attr, engine);
    } catch (const dnnl::error& e) {
      throw std::runtime_error(std::string("oneDNN has no matmul for ") + (key.bf16 ? "bfloat16" : "float") +
                               " operands on this CPU (" + e.what() + ")" +
                               (key.bf16 ? "; network.gemm onednn_bf16 needs AVX512_BF16 or AVX512 (use onednn)" : ""));
    }
    return primitives.emplace(key, Primitive{pd, dnnl::matmul(pd)}).first->second;
  }
};

OneDnn& onednn() {
  static OneDnn instance;
  return instance;
}

}  // namespace

// float to bfloat16, rounding to nearest even (a NaN stays a NaN). Element by element, so the
// result does not depend on how the loop is split over threads; a batch of activations is
// large enough to split (outside the critics' sections, where regions do not nest).
void round_to_bf16(const float* x, size_t n, std::vector<std::uint16_t>& out) {
  out.resize(n);
  std::uint16_t* y = out.data();
  const auto count = std::ptrdiff_t(n);
#pragma omp parallel for simd schedule(static) if (count >= 65536)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    std::uint32_t u;
    std::memcpy(&u, x + i, 4);
    const bool nan = (u & 0x7fffffffu) > 0x7f800000u;
    y[i] = nan ? std::uint16_t((u >> 16) | 0x40) : std::uint16_t((u + 0x7fffu + ((u >> 16) & 1u)) >> 16);
  }
}

namespace {

// What one thread needs to run one primitive: the primitive and memory objects bound to its
// descriptors, whose data handles each call points at that call's operands. Creating them
// per call would cost allocations and descriptor queries every product; with them a product
// is a few pointer stores and the execution. Per thread, so no lock after the first call.
struct Bound {
  const Primitive* primitive;
  dnnl::memory src, wei, dst, bias, pad;
  size_t scratch_bytes;
};

Bound bind(OneDnn& dnn, const Key& key) {
  const Primitive& p = dnn.get(key);
  void* const none = DNNL_MEMORY_NONE;  // a handle is set before each execution
  Bound b{&p,
          dnnl::memory(p.pd.src_desc(), dnn.engine, none),
          dnnl::memory(p.pd.weights_desc(), dnn.engine, none),
          dnnl::memory(p.pd.dst_desc(), dnn.engine, none),
          key.bias ? dnnl::memory(p.pd.bias_desc(), dnn.engine, none) : dnnl::memory(),
          dnnl::memory(p.pd.scratchpad_desc(), dnn.engine, none),
          p.pd.scratchpad_desc().get_size()};
  return b;
}

void onednn_gemm(const GemmOperand& A, const GemmOperand& B, float* C, bool accumulate, const float* bias,
                 bool bf16, GemmActivation activation) {
  const int m = A.transposed ? A.cols : A.rows, k = A.transposed ? A.rows : A.cols;
  const int n = B.transposed ? B.rows : B.cols;
  OneDnn& dnn = onednn();
  const Key key{m, n, k, A.transposed, B.transposed, accumulate, bias != nullptr, bf16, activation};
  thread_local std::map<Key, Bound> bound;  // node-based: entries stay where they are
  auto it = bound.find(key);
  if (it == bound.end()) it = bound.emplace(key, bind(dnn, key)).first;
  const Bound& b = it->second;
  thread_local dnnl::stream stream(dnn.engine);
  thread_local std::vector<std::uint8_t> scratch;  // this thread's scratchpad, grown to the largest asked
  constexpr size_t kAlign = 64;
  if (scratch.size() < b.scratch_bytes + kAlign) scratch.resize(b.scratch_bytes + kAlign);
  void* aligned = scratch.data() + (kAlign - reinterpret_cast<std::uintptr_t>(scratch.data()) % kAlign) % kAlign;
  const void* b_data = B.data;
  const void* a_data = A.data;
  thread_local std::vector<std::uint16_t> a_bf16, b_bf16;  // this thread's rounded operands
  if (bf16) {
    if (!A.rounded) round_to_bf16(A.data, size_t(A.rows) * A.cols, a_bf16);
    if (!B.rounded) round_to_bf16(B.data, size_t(B.rows) * B.cols, b_bf16);
    a_data = A.rounded ? A.rounded : a_bf16.data();
    b_data = B.rounded ? B.rounded : b_bf16.data();
  }
  b.src.set_data_handle(const_cast<void*>(b_data));
  b.wei.set_data_handle(const_cast<void*>(a_data));
  b.dst.set_data_handle(C);
  b.pad.set_data_handle(aligned);
  dnnl_exec_arg_t args[5] = {{DNNL_ARG_SRC, b.src.get()},
                             {DNNL_ARG_WEIGHTS, b.wei.get()},
                             {DNNL_ARG_DST, b.dst.get()},
                             {DNNL_ARG_SCRATCHPAD, b.pad.get()},
                             {DNNL_ARG_BIAS, nullptr}};
  int nargs = 4;
  if (bias) {
    b.bias.set_data_handle(const_cast<float*>(bias));
    args[nargs++].memory = b.bias.get();
  }
  // the C API: the C++ execute() takes its arguments as an unordered_map, built per call
  dnnl::error::wrap_c_api(dnnl_primitive_execute(b.primitive->matmul.get(), stream.get(), nargs, args),
                          "could not execute a matmul");
  stream.wait();
}

}  // namespace

void gemm(GemmBackend backend, const GemmOperand& A, const GemmOperand& B, float* C, bool accumulate,
          const float* bias, GemmActivation activation) {
  const int k_a = A.transposed ? A.rows : A.cols, k_b = B.transposed ? B.cols : B.rows;
  if (k_a != k_b) throw std::invalid_argument("gemm: inner dimensions differ");
  if (backend == GemmBackend::kEigen) {
    if (activation != GemmActivation::kNone) throw std::invalid_argument("gemm: the Eigen backend has no fused activation");
    eigen_gemm(A, B, C, accumulate, bias);
  } else {
    onednn_gemm(A, B, C, accumulate, bias, backend == GemmBackend::kOneDnnBf16, activation);
  }
}

std::string onednn_version() {
  const dnnl_version_t* v = dnnl_version();
  return "oneDNN " + std::to_string(v->major) + "." + std::to_string(v->minor) + "." + std::to_string(v->patch);
}

}  // namespace safehands::rl
