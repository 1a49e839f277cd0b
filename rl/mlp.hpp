// Multi-layer perceptrons with forward and backward passes over batches, written for the
// learners: Linear, ELU / ReLU / Tanh, LayerNorm, in any order. A batch is a matrix with one
// sample per column (features x batch), so every layer is one GEMM. Forward caches what
// backward needs; backward accumulates parameter gradients (zero_grad() clears them) and
// returns, when asked, the gradient with respect to the input. Templated on the scalar: float
// for training (its products on `gemm_backend`, rl/gemm.hpp), double for the finite-difference
// tests (Eigen).
#pragma once

#include <Eigen/Dense>
#include <random>

#include "rl/gemm.hpp"
#include <string>
#include <vector>

namespace safehands::rl {

enum class Activation { kElu, kRelu, kTanh };

// Flat views over a set of tensors, built once and kept, so that the optimizer, the clipping and
// the reductions of every step read them without building a list. A copy starts empty (its
// views would point into the original) and its owner builds its own; a move keeps them (the
// tensors' storage moves with it).
template <class Vec>
struct TensorViews {
  TensorViews() = default;
  TensorViews(const TensorViews&) {}
  TensorViews& operator=(const TensorViews&) {
    views.clear();
    return *this;
  }
  TensorViews(TensorViews&&) = default;
  TensorViews& operator=(TensorViews&&) = default;
  std::vector<Eigen::Map<Vec>> views;
};

template <class S>
class Mlp {
 public:
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using ConstRef = Eigen::Ref<const Mat>;  // a matrix or a map of one (a rollout buffer slice), not copied

  struct Layer {
    using Scalar = S;
    enum Kind { kLinear, kActivation, kLayerNorm } kind;
    Activation activation = Activation::kElu;
    Mat W, gW;            // kLinear: [out x in]
    Vec b, gb;            // kLinear: [out]; kLayerNorm: beta [n]
    Vec gamma, ggamma;    // kLayerNorm: scale [n]
    S eps = S(1e-5);
    Mat input;            // cached by forward for a first layer that is not a LayerNorm (see input_of)
    Mat output;           // cached by forward (not for a LayerNorm behind which a Linear sits, see below)
    Mat grad;             // backward: the gradient w.r.t. this layer's input
    Mat xhat;             // kLayerNorm: normalized input
    Vec inv_std;          // kLayerNorm: per sample
    // kLinear behind a LayerNorm: the norm's gamma and beta folded into the weights, so the
    // product reads xhat and the norm's output is never stored: W diag(gamma), b + W beta
    Mat W_folded;
    Vec b_folded;
    Mat outer;            // kLinear behind a LayerNorm, backward: g xhat^T
    Vec g_sum;            // kLinear behind a LayerNorm, backward: g 1
    // kLinear of a float network on onednn_bf16: its input and weights as forward rounded them
    // to bfloat16, and backward's g, each rounded once for all the products that read it
    std::vector<std::uint16_t> input_rounded, weight_rounded, grad_rounded;
    // the per-sample buffers above (input, output, grad, xhat, inv_std) for the other batch
    // size (see Mlp::use_buffers_for)
    struct Spare {
      Mat input, output, grad, xhat;
      Vec inv_std;
    } spare;
    void swap_spare() {
      input.swap(spare.input), output.swap(spare.output), grad.swap(spare.grad), xhat.swap(spare.xhat);
      inv_std.swap(spare.inv_std);
    }
  };

  Mlp() = default;
  int in_dim() const { return in_; }
  int out_dim() const { return out_; }

  // Builders. Linear layers use orthogonal weights scaled by `gain` and zero biases.
  void add_linear(int in, int out, S gain, std::mt19937_64& rng);
  void add_activation(Activation a);
  void add_layer_norm(int n);

  // The reference trunk (docs/design.md §6.1): [LayerNorm(in)], then `blocks` times
  // Linear -> activation -> LayerNorm(hidden) (gain sqrt 2), then a Linear head (head_gain).
  static Mlp make(int in, int hidden, int blocks, int out, Activation a, bool feature_norm, S head_gain,
                  std::mt19937_64& rng);

  const Mat& forward(const ConstRef& x);
  long passes() const { return passes_; }  // forward() calls so far: tells a caller whose pass the caches hold
  // dy: gradient of the loss w.r.t. the last forward output. backward() accumulates the
  // parameter gradients only; backward_to_input() also returns the gradient w.r.t. the input
  // (valid until the next backward), which costs one more GEMM (or LayerNorm pass) per batch.
  void backward(const Mat& dy);
  const Mat& backward_to_input(const Mat& dy);
  // Forward-mode derivative at the last forward input: the change of the output for parameter
  // tangents laid out as parameters() (the input held fixed), valid until the next jvp(). With
  // backward() it gives exact Jacobian-vector and vector-Jacobian products, hence the
  // Fisher-vector product.
  const Mat& jvp(const std::vector<Vec>& tangent);
  void zero_grad();

  // Flat views over parameters and gradients, in a fixed order (for Adam, clipping, checkpoints),
  // kept by the network (TensorViews).
  std::vector<Eigen::Map<Vec>>& parameters();
  std::vector<Eigen::Map<Vec>>& gradients();
  int num_parameters() const;
  // Bytes of the buffers that grow with the batch (forward caches, gradients, the spare set,
  // forward-mode tangents): what a pass of B samples keeps, for footprints.
  size_t batch_bytes() const;

  std::vector<Layer> layers;
  GemmBackend gemm_backend = GemmBackend::kOneDnn;  // the float network's products

 private:
  // Two layer pairs run as one:
  // - a Linear behind a LayerNorm multiplies the norm's xhat by W diag(gamma) and adds
  //   b + W beta, the same affine map as W (gamma . xhat + beta) + b without storing the norm's
  //   output; backward takes W's, gamma's and beta's gradients from the one product g xhat^T;
  // - an activation behind a Linear is applied by the float network's oneDNN product in the
  //   same pass (its backward needs only the activation's output, so the Linear's is not kept).
  bool behind_norm(size_t i) const {
    return i > 0 && layers[i].kind == Layer::kLinear && layers[i - 1].kind == Layer::kLayerNorm;
  }
  bool activation_in_product(size_t i) const;
  // What layer i read in the last forward pass: the network input, layer i-1's output or, for
  // a Linear behind a LayerNorm, the norm's xhat. Not kept for a first layer that is a LayerNorm.
  const Mat& input_of(size_t i) const {
    if (i == 0) return layers.front().input;
    return behind_norm(i) ? layers[i - 1].xhat : layers[i - 1].output;
  }
  const Mat& backward_through(const Mat& dy, bool to_input);
  // The networks see batches of two kinds: the update's T x N samples and a rollout step's N
  // envs (or fewer, a critic's bootstrap of the episodes a step cut). Each layer keeps buffers
  // for two sizes and a change of batch swaps them, so the largest batch's (megabytes per
  // layer) stay allocated through the rollout instead of being freed and allocated again every
  // iteration; only a third size reallocates the smaller set.
  void use_buffers_for(Eigen::Index batch);
  int in_ = 0, out_ = 0;
  long passes_ = 0;
  TensorViews<Vec> parameter_views_, gradient_views_;
  // jvp()'s two tangent buffers (Eigen's aligned storage: its reductions' packets start at the
  // first aligned element, so a buffer's alignment must not vary from run to run), each
  // Linear's folded weight tangent and bias term, and its result, kept from call to call
  struct JvpScratch {
    Vec buffers[2];
    std::vector<Mat> folded;
    std::vector<Vec> bias;
    Eigen::Matrix<S, 1, Eigen::Dynamic> m1, m2;
    Mat out;
  } jvp_;
  Eigen::Index batch_ = 0;        // samples in the last forward pass (the buffers in use)
  Eigen::Index spare_batch_ = 0;  // the size the spare buffers hold
};

}  // namespace safehands::rl
