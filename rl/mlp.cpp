#include "rl/mlp.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace safehands::rl {

template <class S>
void Mlp<S>::add_linear(int in, int out, S gain, std::mt19937_64& rng) {
  if (!layers.empty() && out_ != in) throw std::invalid_argument("Mlp: layer sizes do not chain");
  Layer l;
  l.kind = Layer::kLinear;
  // orthogonal init (Saxe et al. 2014): Q of a Gaussian matrix, signs fixed by R's diagonal
  std::normal_distribution<double> n(0, 1);
  const int rows = std::max(in, out), cols = std::min(in, out);
  Eigen::MatrixXd g(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) g(i, j) = n(rng);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(rows, cols);
  const Eigen::MatrixXd r = qr.matrixQR();
  for (int j = 0; j < cols; ++j)
    if (r(j, j) < 0) q.col(j) = -q.col(j);
  const Eigen::MatrixXd w = out >= in ? q : Eigen::MatrixXd(q.transpose());
  l.W = (static_cast<double>(gain) * w).cast<S>();
  l.b = Vec::Zero(out);
  l.gW = Mat::Zero(out, in);
  l.gb = Vec::Zero(out);
  if (layers.empty()) in_ = in;
  out_ = out;
  layers.push_back(std::move(l));
  parameter_views_.views.clear(), gradient_views_.views.clear();  // a new layer: views are built again
}

template <class S>
void Mlp<S>::add_activation(Activation a) {
  Layer l;
  l.kind = Layer::kActivation;
  l.activation = a;
  layers.push_back(std::move(l));
}

template <class S>
void Mlp<S>::add_layer_norm(int n) {
  if (!layers.empty() && out_ != n) throw std::invalid_argument("Mlp: layer norm size does not chain");
  Layer l;
  l.kind = Layer::kLayerNorm;
  l.gamma = Vec::Ones(n);
  l.b = Vec::Zero(n);
  l.ggamma = Vec::Zero(n);
  l.gb = Vec::Zero(n);
  if (layers.empty()) in_ = n;
  out_ = n;
  layers.push_back(std::move(l));
  parameter_views_.views.clear(), gradient_views_.views.clear();
}

template <class S>
Mlp<S> Mlp<S>::make(int in, int hidden, int blocks, int out, Activation a, bool feature_norm, S head_gain,
                    std::mt19937_64& rng) {
  Mlp m;
  if (feature_norm) m.add_layer_norm(in);
  int width = in;
  for (int k = 0; k < blocks; ++k) {
    m.add_linear(width, hidden, static_cast<S>(std::sqrt(2.0)), rng);
    m.add_activation(a);
    m.add_layer_norm(hidden);
    width = hidden;
  }
  m.add_linear(width, out, head_gain, rng);
  m.in_ = in;
  return m;
}

namespace {
// The three products of a Linear layer, on the float network's GEMM backend (rl/gemm.hpp) or,
// for the double network of the tests, on Eigen:
//   out = f(W in + b),  gW (+)= g in^T,  grad = W^T g
// (f an activation the float product applies in the same pass, or the identity)
// W_r, in_r, g_r, x_r: the operands already rounded to bfloat16 (round_to_bf16) or null.
template <class S, class M, class V>
void product_forward(GemmBackend be, const M& W, const V& b, const M& in, M& out,
                     GemmActivation f = GemmActivation::kNone, const std::uint16_t* W_r = nullptr,
                     const std::uint16_t* in_r = nullptr) {
  out.resize(W.rows(), in.cols());
  if constexpr (std::is_same_v<S, float>) {
    gemm(be, {W.data(), int(W.rows()), int(W.cols()), false, W_r}, {in.data(), int(in.rows()), int(in.cols()), false, in_r},
         out.data(), false, b.data(), f);
  } else {
    out.colwise() = b;
    out.noalias() += W * in;
  }
}
template <class S, class M>
void product_outer(GemmBackend be, const M& g, const M& x, M& out, bool accumulate, const std::uint16_t* g_r,
                   const std::uint16_t* x_r) {  // out (+)= g x^T
  if (!accumulate) out.resize(g.rows(), x.rows());
  if constexpr (std::is_same_v<S, float>) {
    gemm(be, {g.data(), int(g.rows()), int(g.cols()), false, g_r}, {x.data(), int(x.rows()), int(x.cols()), true, x_r},
         out.data(), accumulate);
  } else {
    if (accumulate) out.noalias() += g * x.transpose();
    else out.noalias() = g * x.transpose();
  }
}
template <class S, class M>
void product_transposed(GemmBackend be, const M& W, const M& g, M& out, const std::uint16_t* W_r,
                        const std::uint16_t* g_r) {  // out = W^T g
  out.resize(W.cols(), g.cols());
  if constexpr (std::is_same_v<S, float>) {
    gemm(be, {W.data(), int(W.rows()), int(W.cols()), true, W_r}, {g.data(), int(g.rows()), int(g.cols()), false, g_r},
         out.data(), false);
  } else {
    out.noalias() = W.transpose() * g;
  }
}

// x rounded to bfloat16 into `out` when `round` (a float network on onednn_bf16), else null: an
// operand of several products is rounded once.
template <class M>
const std::uint16_t* rounded(const M& x, std::vector<std::uint16_t>& out, bool round) {
  if constexpr (std::is_same_v<typename M::Scalar, float>) {
    if (round) {
      round_to_bf16(x.data(), size_t(x.size()), out);
      return out.data();
    }
  }
  return nullptr;
}

GemmActivation gemm_activation(Activation a) {
  switch (a) {
    case Activation::kElu: return GemmActivation::kElu;
    case Activation::kRelu: return GemmActivation::kRelu;
    case Activation::kTanh: return GemmActivation::kTanh;
  }
  return GemmActivation::kNone;
}

// out = g * (d activation / d input) for the samples [c0, c0 + n), elementwise, from the
// layer's cached output y alone (`g` and `out` are those columns already): ELU's slope is 1
// where y > 0 and y + 1 (= exp x) elsewhere, ReLU's 1 where y > 0, tanh's 1 - y^2. The input
// is not needed: y > 0 exactly where x > 0.
template <class Layer, class G, class Out>
void multiply_by_activation_slope(const Layer& l, Eigen::Index c0, Eigen::Index n, const G& g, Out& out) {
  using S = typename Layer::Scalar;
  const auto y = l.output.middleCols(c0, n).array();
  if (l.activation == Activation::kElu)  // branch-free
    out.array() = g.array() * (y - y.max(S(0)) + S(1));
  else if (l.activation == Activation::kRelu)
    out.array() = g.array() * (y > S(0)).template cast<S>();
  else
    out.array() = g.array() * (S(1) - y.square());
}

// fn(first, count) over blocks of 128 samples, spread over the OpenMP threads when the layer
// is big enough to pay for waking them (a team costs microseconds, and far more when other
// processes hold the cores). The blocks do not depend on the thread count and each sample is
// computed alone, so results are the same for any number of threads.
template <class F>
void for_column_blocks(Eigen::Index rows, Eigen::Index cols, const F& fn) {
  constexpr Eigen::Index kBlock = 128, kParallelValues = Eigen::Index(1) << 18;
  const Eigen::Index nblock = (cols + kBlock - 1) / kBlock;
#pragma omp parallel for schedule(static) if (nblock > 1 && rows * cols >= kParallelValues)
  for (Eigen::Index b = 0; b < nblock; ++b) fn(b * kBlock, std::min(kBlock, cols - b * kBlock));
}

// sum_k f(x_k), k < n, in an order fixed by k alone: 16 partial sums by k mod 16, added up
// in a fixed tree. Eigen's reductions start their packets at the first aligned element, so
// their bits depend on where x lies in memory, which for a first LayerNorm reading the caller's
// batch in place (a rollout buffer, a Python array) changes from run to run.
template <class S, class F>
S sum_in_fixed_order(const S* x, Eigen::Index n, const F& f) {
  constexpr int kLanes = 16;
  // the partial sums as one vector (GCC's vector extension), so they stay in registers; f maps a
  // vector of 16 values lane by lane
  typedef S Vec __attribute__((vector_size(kLanes * sizeof(S))));
  Vec part = {};
  Eigen::Index k = 0;
  for (; k + kLanes <= n; k += kLanes) {
    Vec v;
    std::memcpy(&v, x + k, sizeof v);
    part += f(v);
  }
  if (k < n) {  // the tail adds to its lanes only: a lane past it keeps its sum, signed zero too
    Vec v = {}, lane;
    std::memcpy(&v, x + k, size_t(n - k) * sizeof(S));
    for (int l = 0; l < kLanes; ++l) lane[l] = S(l);
    part = lane < S(n - k) ? part + f(v) : part;
  }
  // the fixed tree: lanes l and l + width, for width 8, 4, 2, 1
  typedef S Half __attribute__((vector_size(8 * sizeof(S))));
  typedef S Quarter __attribute__((vector_size(4 * sizeof(S))));
  const Half h = __builtin_shufflevector(part, part, 0, 1, 2, 3, 4, 5, 6, 7) +
                 __builtin_shufflevector(part, part, 8, 9, 10, 11, 12, 13, 14, 15);
  const Quarter q = __builtin_shufflevector(h, h, 0, 1, 2, 3) + __builtin_shufflevector(h, h, 4, 5, 6, 7);
  return (q[0] + q[2]) + (q[1] + q[3]);
}

// LayerNorm forward, per sample over features (Ba et al. 2016): xhat = (x - mean) / sqrt(var +
// eps) and, when `with_output`, y = gamma . xhat + beta.
template <class Layer, class In>
void normalize(Layer& l, const In& in, bool with_output) {
  using S = typename Layer::Scalar;
  const Eigen::Index rows = in.rows(), cols = in.cols();
  const S n = static_cast<S>(rows);
  l.xhat.resize(rows, cols);
  if (with_output) l.output.resize(rows, cols);
  l.inv_std.resize(cols);
  for_column_blocks(rows, cols, [&](Eigen::Index c0, Eigen::Index count) {
    for (Eigen::Index j = c0; j < c0 + count; ++j) {
      const S* x = in.col(j).data();  // features are contiguous (inner stride 1)
      const S mean = sum_in_fixed_order(x, rows, [](auto v) { return v; }) / n;
      const S var = sum_in_fixed_order(x, rows, [mean](auto v) { return (v - mean) * (v - mean); }) / n;
      const S inv_std = S(1) / std::sqrt(var + l.eps);
      l.inv_std[j] = inv_std;
      l.xhat.col(j).array() = (in.col(j).array() - mean) * inv_std;
      if (with_output) l.output.col(j) = l.gamma.cwiseProduct(l.xhat.col(j)) + l.b;
    }
  });
}

// LayerNorm backward to its input, per sample: dx = inv_std / n (n dxhat - sum dxhat - xhat
// sum(dxhat xhat)), with dxhat = dxhat_of(j) for sample j; and, when the norm's input is the
// output of an activation layer `act`, on through it in the same pass (dx times its slope).
template <class Layer, class M, class DxhatOf>
void normalize_backward(const Layer& l, const DxhatOf& dxhat_of, M& dx, const Layer* act = nullptr) {
  using S = typename Layer::Scalar;
  const Eigen::Index rows = l.xhat.rows(), cols = l.xhat.cols();
  const S n = static_cast<S>(rows);
  dx.resize(rows, cols);
  for_column_blocks(rows, cols, [&](Eigen::Index c0, Eigen::Index count) {
    for (Eigen::Index j = c0; j < c0 + count; ++j) {
      auto d = dx.col(j).array();
      d = dxhat_of(j);
      const auto xhat = l.xhat.col(j).array();
      const S s1 = d.sum(), s2 = (d * xhat).sum();
      d = (l.inv_std[j] / n) * (n * d - s1 - xhat * s2);
      if (act) {
        auto column = dx.middleCols(j, 1);
        multiply_by_activation_slope(*act, j, 1, column, column);
      }
    }
  });
}
}  // namespace

template <class S>
bool Mlp<S>::activation_in_product(size_t i) const {
  return std::is_same_v<S, float> && gemm_backend != GemmBackend::kEigen && i > 0 &&
         layers[i].kind == Layer::kActivation && layers[i - 1].kind == Layer::kLinear;
}

template <class S>
void Mlp<S>::use_buffers_for(Eigen::Index batch) {
  if (batch == batch_) return;
  if (batch == spare_batch_ || batch_ > spare_batch_) {  // back to the spare size, or keep the larger set
    for (Layer& l : layers) l.swap_spare();
    std::swap(batch_, spare_batch_);
  }
  batch_ = batch;  // the buffers in use are resized by the pass if they hold another size
}

template <class S>
const typename Mlp<S>::Mat& Mlp<S>::forward(const ConstRef& x) {
  use_buffers_for(x.cols());
  // A first LayerNorm reads x where it is (its backward needs only xhat); any other first
  // layer keeps a copy for its weight gradient.
  if (layers.front().kind != Layer::kLayerNorm) layers.front().input = x;
  ++passes_;
  for (size_t i = 0; i < layers.size(); ++i) {
    Layer& l = layers[i];
    const bool feeds_linear = i + 1 < layers.size() && behind_norm(i + 1);
    switch (l.kind) {
      case Layer::kLinear: {
        const Mat* W = &l.W;
        const Vec* b = &l.b;
        if (behind_norm(i)) {
          const Layer& norm = layers[i - 1];
          l.W_folded.noalias() = l.W * norm.gamma.asDiagonal();
          l.b_folded.noalias() = l.W * norm.b;
          l.b_folded += l.b;
          W = &l.W_folded, b = &l.b_folded;
        }
        // the product is spread over the threads by the GEMM
        const bool round = gemm_backend == GemmBackend::kOneDnnBf16;  // kept for backward's products
        const std::uint16_t* W_r = rounded(*W, l.weight_rounded, round);
        const std::uint16_t* in_r = rounded(input_of(i), l.input_rounded, round);
        if (i + 1 < layers.size() && activation_in_product(i + 1)) {
          Layer& act = layers[i + 1];
          product_forward<S>(gemm_backend, *W, *b, input_of(i), act.output, gemm_activation(act.activation), W_r, in_r);
          ++i;  // the activation is done
        } else {
          product_forward<S>(gemm_backend, *W, *b, input_of(i), l.output, GemmActivation::kNone, W_r, in_r);
        }
        break;
      }
      case Layer::kActivation: {
        const Mat& in = input_of(i);
        l.output.resize(in.rows(), in.cols());
        for_column_blocks(in.rows(), in.cols(), [&](Eigen::Index c, Eigen::Index n) {
          const auto x_ = in.middleCols(c, n).array();
          auto y = l.output.middleCols(c, n).array();
          // ELU branch-free (a select would not vectorize); exp - 1 and not expm1, whose
          // vectorized form goes through a logarithm and is several times slower; the
          // difference is below one ulp of 1, the scale of the values around it
          if (l.activation == Activation::kElu)
            y = x_.max(S(0)) + (x_.min(S(0)).exp() - S(1));
          else if (l.activation == Activation::kRelu)
            y = x_.max(S(0));
          else
            y = x_.tanh();
        });
        break;
      }
      case Layer::kLayerNorm:
        if (i == 0) normalize(l, x, !feeds_linear);
        else normalize(l, input_of(i), !feeds_linear);
        break;
    }
  }
  return layers.back().output;
}

template <class S>
void Mlp<S>::backward(const Mat& dy) {
  backward_through(dy, false);
}

template <class S>
const typename Mlp<S>::Mat& Mlp<S>::backward_to_input(const Mat& dy) {
  return backward_through(dy, true);
}

template <class S>
const typename Mlp<S>::Mat& Mlp<S>::backward_through(const Mat& dy, bool to_input) {
  // each layer writes the gradient w.r.t. its input into its own `grad`, which keeps its size
  // from call to call: no allocation after the first pass (fresh multi-megabyte temporaries
  // cost more in page faults than the GEMMs cost in flops)
  const Mat* g = &dy;
  // on onednn_bf16 each Linear's input and weights were rounded by forward; g is rounded once
  // for both of its products
  const bool round = gemm_backend == GemmBackend::kOneDnnBf16;
  for (int i = static_cast<int>(layers.size()) - 1; i >= 0; --i) {
    Layer& l = layers[i];
    // the first layer's input gradient is the network's, which training never reads
    const bool input_gradient = i > 0 || to_input;
    if (behind_norm(size_t(i))) {
      // The norm's output y = gamma . xhat + beta feeds W. With P = g xhat^T and g 1,
      //   dL/dW = g y^T = P diag(gamma) + (g 1) beta^T,  dL/db = g 1,
      //   dL/dgamma_k = sum_j (W^T g)_kj xhat_kj = sum_r W_rk P_rk,  dL/dbeta = W^T (g 1),
      //   dL/dxhat = diag(gamma) W^T g = (W diag(gamma))^T g:
      // one product for the parameters of both layers, one more for the gradient below them.
      Layer& norm = layers[i - 1];
      l.g_sum.noalias() = g->rowwise().sum();
      const std::uint16_t* g_r = rounded(*g, l.grad_rounded, round);
      product_outer<S>(gemm_backend, *g, norm.xhat, l.outer, false, g_r, round ? l.input_rounded.data() : nullptr);
      l.gW.noalias() += l.outer * norm.gamma.asDiagonal();
      l.gW.noalias() += l.g_sum * norm.b.transpose();
      l.gb.noalias() += l.g_sum;
      norm.ggamma.noalias() += l.W.cwiseProduct(l.outer).colwise().sum().transpose();
      norm.gb.noalias() += l.W.transpose() * l.g_sum;
      if (!(i - 1 > 0 || to_input)) break;
      product_transposed<S>(gemm_backend, l.W_folded, *g, l.grad, round ? l.weight_rounded.data() : nullptr, g_r);
      const auto dxhat = [&](Eigen::Index j) { return l.grad.col(j).array(); };
      // an activation below the norm (not the network's first layer) is passed in the same sweep
      if (i >= 3 && layers[i - 2].kind == Layer::kActivation) {
        Layer& act = layers[i - 2];
        normalize_backward(norm, dxhat, act.grad, &act);
        g = &act.grad;
        i -= 2;  // the norm and the activation are done
      } else {
        normalize_backward(norm, dxhat, norm.grad);
        g = &norm.grad;
        --i;  // the norm is done
      }
      continue;
    }
    switch (l.kind) {
      case Layer::kLinear: {
        const std::uint16_t* g_r = rounded(*g, l.grad_rounded, round);
        product_outer<S>(gemm_backend, *g, input_of(size_t(i)), l.gW, true, g_r,
                         round ? l.input_rounded.data() : nullptr);
        l.gb.noalias() += g->rowwise().sum();
        if (input_gradient)
          product_transposed<S>(gemm_backend, l.W, *g, l.grad, round ? l.weight_rounded.data() : nullptr, g_r);
        break;
      }
      case Layer::kActivation:
        if (!input_gradient) break;
        l.grad.resize(g->rows(), g->cols());
        for_column_blocks(g->rows(), g->cols(), [&](Eigen::Index c, Eigen::Index n) {
          auto out = l.grad.middleCols(c, n);
          multiply_by_activation_slope(l, c, n, g->middleCols(c, n), out);
        });
        break;
      case Layer::kLayerNorm:
        // the parameter gradients sum over samples: kept serial, so the order never changes
        l.ggamma.noalias() += g->cwiseProduct(l.xhat).rowwise().sum();
        l.gb.noalias() += g->rowwise().sum();
        if (!input_gradient) break;
        normalize_backward(l, [&](Eigen::Index j) { return l.gamma.array() * g->col(j).array(); }, l.grad);
        break;
    }
    g = &l.grad;
  }
  return *g;
}

template <class S>
const typename Mlp<S>::Mat& Mlp<S>::jvp(const std::vector<Vec>& tangent) {
  // The tangent of the current layer's input lives in one of two buffers sized for the widest
  // layer (so they keep their size from call to call), the layer's output tangent goes to the
  // other; activations and LayerNorms' d xhat work in place. Two buffers, not one per layer:
  // the working set stays in cache.
  const Eigen::Index cols = batch_;
  Eigen::Index widest = in_;
  for (const Layer& l : layers)
    if (l.kind == Layer::kLinear) widest = std::max<Eigen::Index>(widest, l.W.rows());
  for (Vec& buffer : jvp_.buffers) buffer.resize(widest * cols);
  jvp_.folded.resize(layers.size());
  jvp_.bias.resize(layers.size());
  int current = 0;
  Eigen::Index rows = in_;
  Eigen::Map<Mat>(jvp_.buffers[0].data(), rows, cols).setZero();
  size_t k = 0;
  for (size_t i = 0; i < layers.size(); ++i) {
    const Layer& l = layers[i];
    Eigen::Map<Mat> t(jvp_.buffers[current].data(), rows, cols);
    switch (l.kind) {
      case Layer::kLinear: {
        // behind a LayerNorm the layer's input, gamma . xhat + beta, is not stored and enters
        // through xhat
        const Eigen::Map<const Mat> dW(tangent[k].data(), l.W.rows(), l.W.cols());
        Eigen::Map<Mat> next(jvp_.buffers[1 - current].data(), l.W.rows(), cols);
        next.noalias() = l.W * t;
        if (behind_norm(i)) {
          const Layer& norm = layers[i - 1];
          Mat& folded = jvp_.folded[i];
          folded.noalias() = dW * norm.gamma.asDiagonal();
          next.noalias() += folded * norm.xhat;
          jvp_.bias[i].noalias() = dW * norm.b;
          next.colwise() += jvp_.bias[i];
        } else {
          next.noalias() += dW * input_of(i);
        }
        next.colwise() += tangent[k + 1];
        current = 1 - current, rows = l.W.rows();
        k += 2;
        break;
      }
      case Layer::kActivation:
        multiply_by_activation_slope(l, 0, cols, t, t);
        break;
      case Layer::kLayerNorm: {
        // d xhat = inv_std (dx - mean(dx) - xhat mean(xhat dx)), in place of dx;
        // dy = dgamma xhat + gamma dxhat + dbeta
        jvp_.m1.noalias() = t.colwise().mean();
        jvp_.m2.noalias() = t.cwiseProduct(l.xhat).colwise().mean();
        t.rowwise() -= jvp_.m1;
        t.noalias() -= l.xhat * jvp_.m2.asDiagonal();
        t.array().rowwise() *= l.inv_std.transpose().array();
        Eigen::Map<Mat> next(jvp_.buffers[1 - current].data(), rows, cols);
        next.noalias() = tangent[k].asDiagonal() * l.xhat + l.gamma.asDiagonal() * t;
        next.colwise() += tangent[k + 1];
        current = 1 - current;
        k += 2;
        break;
      }
    }
  }
  jvp_.out = Eigen::Map<const Mat>(jvp_.buffers[current].data(), rows, cols);
  return jvp_.out;
}

template <class S>
void Mlp<S>::zero_grad() {
  for (Layer& l : layers) {
    if (l.kind == Layer::kLinear) l.gW.setZero(), l.gb.setZero();
    if (l.kind == Layer::kLayerNorm) l.ggamma.setZero(), l.gb.setZero();
  }
}

template <class S>
std::vector<Eigen::Map<typename Mlp<S>::Vec>>& Mlp<S>::parameters() {
  std::vector<Eigen::Map<Vec>>& p = parameter_views_.views;
  if (!p.empty()) return p;
  for (Layer& l : layers) {
    if (l.kind == Layer::kLinear) {
      p.emplace_back(l.W.data(), l.W.size());
      p.emplace_back(l.b.data(), l.b.size());
    } else if (l.kind == Layer::kLayerNorm) {
      p.emplace_back(l.gamma.data(), l.gamma.size());
      p.emplace_back(l.b.data(), l.b.size());
    }
  }
  return p;
}

template <class S>
std::vector<Eigen::Map<typename Mlp<S>::Vec>>& Mlp<S>::gradients() {
  std::vector<Eigen::Map<Vec>>& g = gradient_views_.views;
  if (!g.empty()) return g;
  for (Layer& l : layers) {
    if (l.kind == Layer::kLinear) {
      g.emplace_back(l.gW.data(), l.gW.size());
      g.emplace_back(l.gb.data(), l.gb.size());
    } else if (l.kind == Layer::kLayerNorm) {
      g.emplace_back(l.ggamma.data(), l.ggamma.size());
      g.emplace_back(l.gb.data(), l.gb.size());
    }
  }
  return g;
}

template <class S>
size_t Mlp<S>::batch_bytes() const {
  size_t n = 0, rounded = 0;
  for (const Layer& l : layers) {
    n += size_t(l.input.size() + l.output.size() + l.grad.size() + l.xhat.size() + l.inv_std.size());
    n += size_t(l.spare.input.size() + l.spare.output.size() + l.spare.grad.size() + l.spare.xhat.size() +
                l.spare.inv_std.size());
    rounded += l.input_rounded.size() + l.grad_rounded.size();
  }
  n += size_t(jvp_.buffers[0].size() + jvp_.buffers[1].size() + jvp_.out.size());
  return n * sizeof(S) + rounded * sizeof(std::uint16_t);
}

template <class S>
int Mlp<S>::num_parameters() const {
  int n = 0;
  for (const Layer& l : layers) {
    if (l.kind == Layer::kLinear) n += static_cast<int>(l.W.size() + l.b.size());
    if (l.kind == Layer::kLayerNorm) n += static_cast<int>(l.gamma.size() + l.b.size());
  }
  return n;
}

template class Mlp<float>;
template class Mlp<double>;

}  // namespace safehands::rl
