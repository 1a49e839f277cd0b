#include "rl/mlp.hpp"

#include <algorithm>
#include <cmath>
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
//   out = W in + b,  gW (+)= g in^T,  grad = W^T g
template <class S, class M, class V>
void product_forward(GemmBackend be, const M& W, const V& b, const M& in, M& out) {
  out.resize(W.rows(), in.cols());
  if constexpr (std::is_same_v<S, float>) {
    gemm(be, {W.data(), int(W.rows()), int(W.cols())}, {in.data(), int(in.rows()), int(in.cols())}, out.data(), false,
         b.data());
  } else {
    out.colwise() = b;
    out.noalias() += W * in;
  }
}
template <class S, class M>
void product_outer(GemmBackend be, const M& g, const M& x, M& out, bool accumulate) {  // out (+)= g x^T
  if (!accumulate) out.resize(g.rows(), x.rows());
  if constexpr (std::is_same_v<S, float>) {
    gemm(be, {g.data(), int(g.rows()), int(g.cols())}, {x.data(), int(x.rows()), int(x.cols()), true}, out.data(),
         accumulate);
  } else {
    if (accumulate) out.noalias() += g * x.transpose();
    else out.noalias() = g * x.transpose();
  }
}
template <class S, class M>
void product_transposed(GemmBackend be, const M& W, const M& g, M& out) {  // out = W^T g
  out.resize(W.cols(), g.cols());
  if constexpr (std::is_same_v<S, float>) {
    gemm(be, {W.data(), int(W.rows()), int(W.cols()), true}, {g.data(), int(g.rows()), int(g.cols())}, out.data(),
         false);
  } else {
    out.noalias() = W.transpose() * g;
  }
}

// d activation / d input at the cached input and output of an activation layer
// out = g * (d activation / d input) for the samples [c0, c0 + n), elementwise, at the cached
// input and output of the layer (`input`, `g` and `out` are those columns already)
template <class Layer, class In, class G, class Out>
void multiply_by_activation_slope(const Layer& l, Eigen::Index c0, Eigen::Index n, const In& input, const G& g,
                                  Out& out) {
  using S = typename Layer::Scalar;
  const auto y = l.output.middleCols(c0, n).array();
  if (l.activation == Activation::kElu)  // slope 1 for x > 0, else y + 1 (= exp x); branch-free
    out.array() = g.array() * (y - input.array().max(S(0)) + S(1));
  else if (l.activation == Activation::kRelu)
    out.array() = g.array() * (input.array() > S(0)).template cast<S>();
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
}  // namespace

template <class S>
const typename Mlp<S>::Mat& Mlp<S>::forward(const ConstRef& x) {
  // only the first layer keeps a copy of its input; the others read the previous layer's output
  layers.front().input = x;
  ++passes_;
  for (size_t i = 0; i < layers.size(); ++i) {
    Layer& l = layers[i];
    const Mat& in = input_of(i);
    const Eigen::Index cols = in.cols();
    switch (l.kind) {
      case Layer::kLinear:
        product_forward<S>(gemm_backend, l.W, l.b, in, l.output);  // spread over the threads by the GEMM
        break;
      case Layer::kActivation:
        l.output.resize(in.rows(), cols);
        for_column_blocks(in.rows(), cols, [&](Eigen::Index c, Eigen::Index n) {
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
      case Layer::kLayerNorm: {
        // per sample over features (Ba et al. 2016)
        const S n = static_cast<S>(in.rows());
        l.xhat.resize(in.rows(), cols);
        l.output.resize(in.rows(), cols);
        l.inv_std.resize(cols);
        for_column_blocks(in.rows(), cols, [&](Eigen::Index c0, Eigen::Index count) {
          for (Eigen::Index j = c0; j < c0 + count; ++j) {
            auto xhat = l.xhat.col(j);
            xhat = in.col(j).array() - in.col(j).mean();
            const S inv_std = S(1) / std::sqrt(xhat.squaredNorm() / n + l.eps);
            l.inv_std[j] = inv_std;
            xhat *= inv_std;
            l.output.col(j) = l.gamma.cwiseProduct(xhat) + l.b;
          }
        });
        break;
      }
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
  // An input LayerNorm feeding a Linear, without the input gradient: the Linear's gradient
  // w.r.t. its input (a GEMM as big as its weight gradient) is only needed for the LayerNorm's
  // gamma and beta, and those follow from P = g xhat^T instead. With y = gamma . xhat + beta,
  //   dL/dW = g y^T = P diag(gamma) + (g 1) beta^T,  dL/db = g 1,
  //   dL/dgamma_i = sum_j (W^T g)_ij xhat_ij = sum_k W_ki P_ki,  dL/dbeta = W^T (g 1),
  // one GEMM for both layers instead of two (for the critics, whose input is the widest, a
  // large share of their backward's flops).
  const bool fuse_input_norm =
      !to_input && layers.size() > 1 && layers[0].kind == Layer::kLayerNorm && layers[1].kind == Layer::kLinear;
  for (int i = static_cast<int>(layers.size()) - 1; i >= 0; --i) {
    Layer& l = layers[i];
    const Mat& in = input_of(size_t(i));
    if (fuse_input_norm && i == 1) {
      Layer& norm = layers[0];
      const Vec g_sum = g->rowwise().sum();
      product_outer<S>(gemm_backend, *g, norm.xhat, fused_product_, false);
      l.gW.noalias() += fused_product_ * norm.gamma.asDiagonal();
      l.gW.noalias() += g_sum * norm.b.transpose();
      l.gb.noalias() += g_sum;
      norm.ggamma.noalias() += l.W.cwiseProduct(fused_product_).colwise().sum().transpose();
      norm.gb.noalias() += l.W.transpose() * g_sum;
      break;
    }
    // the first layer's input gradient is the network's, which training never reads
    const bool input_gradient = i > 0 || to_input;
    switch (l.kind) {
      case Layer::kLinear:
        product_outer<S>(gemm_backend, *g, in, l.gW, true);
        l.gb.noalias() += g->rowwise().sum();
        if (input_gradient) product_transposed<S>(gemm_backend, l.W, *g, l.grad);
        break;
      case Layer::kActivation:
        if (!input_gradient) break;
        l.grad.resize(g->rows(), g->cols());
        for_column_blocks(g->rows(), g->cols(), [&](Eigen::Index c, Eigen::Index n) {
          auto out = l.grad.middleCols(c, n);
          multiply_by_activation_slope(l, c, n, in.middleCols(c, n), g->middleCols(c, n), out);
        });
        break;
      case Layer::kLayerNorm: {
        const S n = static_cast<S>(in.rows());
        // the parameter gradients sum over samples: kept serial, so the order never changes
        l.ggamma.noalias() += g->cwiseProduct(l.xhat).rowwise().sum();
        l.gb.noalias() += g->rowwise().sum();
        if (!input_gradient) break;
        // per sample: dx = inv_std / n (n dxhat - sum dxhat - xhat sum(dxhat xhat)), dxhat = gamma dy
        l.grad.resize(g->rows(), g->cols());
        for_column_blocks(g->rows(), g->cols(), [&](Eigen::Index c0, Eigen::Index count) {
          for (Eigen::Index j = c0; j < c0 + count; ++j) {
            auto dx = l.grad.col(j).array();
            dx = l.gamma.array() * g->col(j).array();
            const auto xhat = l.xhat.col(j).array();
            const S s1 = dx.sum(), s2 = (dx * xhat).sum();
            dx = (l.inv_std[j] / n) * (n * dx - s1 - xhat * s2);
          }
        });
        break;
      }
    }
    g = &l.grad;
  }
  return *g;
}

template <class S>
typename Mlp<S>::Mat Mlp<S>::jvp(const std::vector<Vec>& tangent) const {
  Mat t = Mat::Zero(in_, layers.empty() ? 0 : layers.front().input.cols());
  size_t k = 0;
  for (size_t i = 0; i < layers.size(); ++i) {
    const Layer& l = layers[i];
    switch (l.kind) {
      case Layer::kLinear: {
        const Eigen::Map<const Mat> dW(tangent[k].data(), l.W.rows(), l.W.cols());
        Mat next = l.W * t + dW * input_of(i);
        next.colwise() += tangent[k + 1];
        t = std::move(next);
        k += 2;
        break;
      }
      case Layer::kActivation:
        multiply_by_activation_slope(l, 0, t.cols(), input_of(i), t, t);
        break;
      case Layer::kLayerNorm: {
        // d xhat = inv_std (dx - mean(dx) - xhat mean(xhat dx)); dy = dgamma xhat + gamma dxhat + dbeta
        const Eigen::Matrix<S, 1, Eigen::Dynamic> m1 = t.colwise().mean();
        const Eigen::Matrix<S, 1, Eigen::Dynamic> m2 = t.cwiseProduct(l.xhat).colwise().mean();
        Mat dxhat = t.rowwise() - m1;
        dxhat -= l.xhat * m2.asDiagonal();
        dxhat = dxhat * l.inv_std.asDiagonal();
        Mat next = tangent[k].asDiagonal() * l.xhat + l.gamma.asDiagonal() * dxhat;
        next.colwise() += tangent[k + 1];
        t = std::move(next);
        k += 2;
        break;
      }
    }
  }
  return t;
}

template <class S>
void Mlp<S>::zero_grad() {
  for (Layer& l : layers) {
    if (l.kind == Layer::kLinear) l.gW.setZero(), l.gb.setZero();
    if (l.kind == Layer::kLayerNorm) l.ggamma.setZero(), l.gb.setZero();
  }
}

template <class S>
std::vector<Eigen::Map<typename Mlp<S>::Vec>> Mlp<S>::parameters() {
  std::vector<Eigen::Map<Vec>> p;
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
std::vector<Eigen::Map<typename Mlp<S>::Vec>> Mlp<S>::gradients() {
  std::vector<Eigen::Map<Vec>> g;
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
