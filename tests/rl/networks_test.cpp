// The learners' building blocks: finite-difference gradient checks of every layer kind and of a
// full trunk, orthogonal init, Adam and clipping against hand-computed numbers, GAE and the
// value normaliser against hand-computed numbers, the Gaussian head's log-prob, entropy and KL.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rl/adam.hpp"
#include "rl/advantage.hpp"
#include "rl/fisher.hpp"
#include "rl/gaussian_policy.hpp"
#include "rl/mlp.hpp"
#include "rl/surrogate.hpp"

namespace safehands::rl {
namespace {

using MatD = Eigen::MatrixXd;
using VecD = Eigen::VectorXd;

// Loss = sum(C .* f(x)); checks d loss / d params and d loss / d x by central differences.
void check_gradients(Mlp<double>& net, const MatD& x, double tol) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  const MatD y0 = net.forward(x);
  MatD C(y0.rows(), y0.cols());
  for (int i = 0; i < C.size(); ++i) C.data()[i] = n(rng);
  net.zero_grad();
  net.forward(x);
  const MatD dx = net.backward_to_input(C);
  auto loss = [&](const MatD& in) { return net.forward(in).cwiseProduct(C).sum(); };
  const double h = 1e-6;
  // parameters
  auto params = net.parameters();
  auto grads = net.gradients();
  for (size_t k = 0; k < params.size(); ++k)
    for (int i = 0; i < params[k].size(); i += std::max<int>(1, static_cast<int>(params[k].size()) / 7)) {
      const double saved = params[k][i];
      params[k][i] = saved + h;
      const double lp = loss(x);
      params[k][i] = saved - h;
      const double lm = loss(x);
      params[k][i] = saved;
      const double fd = (lp - lm) / (2 * h);
      EXPECT_NEAR(grads[k][i], fd, tol * (1 + std::abs(fd))) << "param block " << k << " entry " << i;
    }
  // input
  for (int i = 0; i < x.size(); i += 3) {
    MatD xp = x, xm = x;
    xp.data()[i] += h;
    xm.data()[i] -= h;
    const double fd = (loss(xp) - loss(xm)) / (2 * h);
    EXPECT_NEAR(dx.data()[i], fd, tol * (1 + std::abs(fd))) << "input " << i;
  }
}

MatD random_batch(int rows, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  MatD x(rows, cols);
  for (int i = 0; i < x.size(); ++i) x.data()[i] = n(rng);
  return x;
}

TEST(Mlp, EveryLayerKindPassesFiniteDifferences) {
  std::mt19937_64 rng(1);
  for (Activation a : {Activation::kElu, Activation::kRelu, Activation::kTanh}) {
    Mlp<double> net;
    net.add_linear(5, 7, 1.3, rng);
    net.add_activation(a);
    net.add_layer_norm(7);
    for (auto& l : net.layers)  // non-trivial layer-norm parameters
      if (l.kind == Mlp<double>::Layer::kLayerNorm) l.gamma = VecD::LinSpaced(7, 0.5, 1.5), l.b = VecD::LinSpaced(7, -0.2, 0.3);
    net.add_linear(7, 3, 0.7, rng);
    check_gradients(net, random_batch(5, 6, 2), 1e-6);
  }
}

TEST(Mlp, ReferenceTrunkPassesFiniteDifferences) {
  std::mt19937_64 rng(2);
  Mlp<double> net = Mlp<double>::make(9, 16, 3, 4, Activation::kElu, true, 0.5, rng);
  EXPECT_EQ(net.in_dim(), 9);
  EXPECT_EQ(net.out_dim(), 4);
  EXPECT_EQ(net.num_parameters(), 2 * 9 + (9 * 16 + 16) + 2 * 16 + 2 * (16 * 16 + 16 + 2 * 16) + 16 * 4 + 4);
  check_gradients(net, random_batch(9, 5, 3), 1e-6);
}

// backward() skips the network's input gradient (a GEMM or a LayerNorm pass) and, behind an
// input LayerNorm, takes the LayerNorm's and the first Linear's gradients from one product (see
// backward_through); the parameter gradients must be backward_to_input()'s, whose are checked
// by finite differences above, to rounding (double), whatever the first layer is.
TEST(Mlp, ParameterOnlyBackwardGivesTheSameParameterGradients) {
  for (bool feature_norm : {true, false}) {
    std::mt19937_64 rng(4);
    Mlp<double> net = Mlp<double>::make(9, 16, 2, 3, Activation::kElu, feature_norm, 0.5, rng);
    for (auto& l : net.layers)  // non-trivial layer-norm parameters, so every term of the fused form counts
      if (l.kind == Mlp<double>::Layer::kLayerNorm)
        l.gamma = VecD::LinSpaced(l.gamma.size(), 0.5, 1.5), l.b = VecD::LinSpaced(l.b.size(), -0.2, 0.3);
    const MatD x = random_batch(9, 6, 5), dy = random_batch(3, 6, 6);
    auto gradients_of = [&](bool to_input) {
      net.zero_grad();
      net.forward(x);
      if (to_input)
        EXPECT_EQ(net.backward_to_input(dy).rows(), 9);
      else
        net.backward(dy);
      std::vector<VecD> g;
      for (const auto& v : net.gradients()) g.emplace_back(v);
      return g;
    };
    const auto full = gradients_of(true), params_only = gradients_of(false);
    ASSERT_EQ(full.size(), params_only.size());
    for (size_t k = 0; k < full.size(); ++k) {
      EXPECT_GT(full[k].norm(), 0) << "block " << k;
      EXPECT_LE((full[k] - params_only[k]).norm(), 1e-13 * full[k].norm())
          << "feature_norm " << feature_norm << ", block " << k;
    }
  }
}

// The float network trains on oneDNN, whose product applies the activation in the same pass
// and reads a LayerNorm's xhat through weights with gamma and beta folded in; the double network
// of the finite-difference checks above runs each layer on Eigen. Same parameters, same batch:
// the outputs and every gradient must agree to float's rounding (to bfloat16's for onednn_bf16).
TEST(Mlp, FloatNetworkOnEveryBackendMatchesTheDoubleNetwork) {
  for (Activation a : {Activation::kElu, Activation::kRelu, Activation::kTanh})
    for (bool feature_norm : {true, false})
      for (GemmBackend backend : {GemmBackend::kOneDnn, GemmBackend::kOneDnnBf16, GemmBackend::kEigen}) {
        std::mt19937_64 rng(7);
        Mlp<double> ref = Mlp<double>::make(11, 24, 2, 3, a, feature_norm, 0.8, rng);
        for (auto& l : ref.layers)
          if (l.kind == Mlp<double>::Layer::kLayerNorm)
            l.gamma = VecD::LinSpaced(l.gamma.size(), 0.5, 1.5), l.b = VecD::LinSpaced(l.b.size(), -0.2, 0.3);
        Mlp<float> net = Mlp<float>::make(11, 24, 2, 3, a, feature_norm, 0.8f, rng);
        net.gemm_backend = backend;
        {
          auto to = net.parameters();
          const auto from = ref.parameters();
          for (size_t k = 0; k < to.size(); ++k) to[k] = from[k].cast<float>();
        }
        const MatD x = random_batch(11, 300, 8), dy = random_batch(3, 300, 9);
        // bfloat16's operand rounding moves pre-activations by ~2^-8 of their scale; under ReLU
        // that switches the units nearest 0 on or off, a larger change of the gradients
        const double tol = backend != GemmBackend::kOneDnnBf16 ? 2e-5 : a == Activation::kRelu ? 1e-1 : 3e-2;
        const std::string what = std::string(gemm_backend_name(backend)) + ", activation " +
                                 std::to_string(int(a)) + ", feature_norm " + std::to_string(feature_norm);
        auto relative = [](const MatD& got, const MatD& want) { return (got - want).norm() / want.norm(); };
        for (bool to_input : {false, true}) {
          ref.zero_grad();
          net.zero_grad();
          const MatD y_ref = ref.forward(x);
          const MatD y = net.forward(x.cast<float>()).cast<double>();
          EXPECT_LE(relative(y, y_ref), tol) << what << ": output";
          if (to_input) {
            const MatD dx_ref = ref.backward_to_input(dy);
            const MatD dx = net.backward_to_input(dy.cast<float>()).cast<double>();
            EXPECT_LE(relative(dx, dx_ref), tol) << what << ": input gradient";
          } else {
            ref.backward(dy);
            net.backward(dy.cast<float>());
          }
          const auto g_ref = ref.gradients();
          const auto g = net.gradients();
          for (size_t k = 0; k < g.size(); ++k)
            EXPECT_LE(relative(g[k].cast<double>(), g_ref[k]), tol) << what << ": gradient block " << k;
        }
      }
}

// A first LayerNorm reads the batch where the caller keeps it (a rollout buffer, a NumPy
// array): the bits of the pass must not depend on that memory's alignment (Eigen's reductions
// start at the first aligned element), or a run would change with the allocator's history.
TEST(Mlp, SameBitsWhereverTheBatchLies) {
  std::mt19937_64 rng(5);
  Mlp<float> net = Mlp<float>::make(37, 32, 2, 4, Activation::kElu, true, 0.5f, rng);
  const Eigen::MatrixXf x = random_batch(37, 200, 6).cast<float>(), dy = random_batch(4, 200, 7).cast<float>();
  std::vector<float> storage(x.size() + 16);
  Eigen::MatrixXf y0, g0;
  for (int offset = 0; offset < 16; ++offset) {  // every alignment of the first column within 64 bytes
    std::copy(x.data(), x.data() + x.size(), storage.begin() + offset);
    const Eigen::Map<const Eigen::MatrixXf> batch(storage.data() + offset, x.rows(), x.cols());
    net.zero_grad();
    const Eigen::MatrixXf y = net.forward(batch);
    net.backward(dy);
    const Eigen::MatrixXf g = net.gradients()[0];  // the first LayerNorm's gamma gradient
    if (offset == 0) {
      y0 = y, g0 = g;
      continue;
    }
    EXPECT_TRUE(y == y0) << "offset " << offset << " floats: output";
    EXPECT_TRUE(g == g0) << "offset " << offset << " floats: gradient";
  }
}

// Training alternates the update's batch with a rollout step's smaller one (and a critic's
// bootstrap of a few envs): the large batch's buffers stay allocated through the small passes
// (the same memory when it returns), and a pass gives the same bits whatever ran before it.
TEST(Mlp, BatchSizesAlternateWithoutReallocatingOrChangingResults) {
  std::mt19937_64 rng(8);
  const Mlp<float> initial = Mlp<float>::make(23, 32, 2, 4, Activation::kElu, true, 0.5f, rng);
  const Eigen::MatrixXf big = random_batch(23, 512, 9).cast<float>(), small = random_batch(23, 64, 10).cast<float>(),
                        few = random_batch(23, 5, 11).cast<float>(), dy = random_batch(4, 512, 12).cast<float>();
  auto pass = [&](Mlp<float>& net) {
    net.zero_grad();
    const Eigen::MatrixXf y = net.forward(big);
    net.backward(dy);
    return std::make_pair(y, Eigen::MatrixXf(net.gradients()[2]));  // the first Linear's weight gradient
  };
  Mlp<float> fresh = initial, alternating = initial;
  const auto want = pass(fresh);
  pass(alternating);
  const float* buffer = alternating.forward(big).data();
  for (const Eigen::MatrixXf* other : {&small, &few, &small}) {
    alternating.forward(*other);
    const auto got = pass(alternating);
    EXPECT_TRUE(got.first == want.first && got.second == want.second) << "after a batch of " << other->cols();
    EXPECT_EQ(alternating.forward(big).data(), buffer) << "the large batch's buffers were reallocated";
  }
}

TEST(Mlp, OrthogonalInitHasOrthonormalRowsOrColumnsTimesGain) {
  std::mt19937_64 rng(4);
  Mlp<double> net;
  net.add_linear(8, 5, 2.0, rng);  // wide: rows orthonormal
  net.add_linear(5, 12, 0.5, rng);  // tall: columns orthonormal
  const MatD& A = net.layers[0].W;
  const MatD& B = net.layers[1].W;
  EXPECT_LT((A * A.transpose() - 4.0 * MatD::Identity(5, 5)).norm(), 1e-12);
  EXPECT_LT((B.transpose() * B - 0.25 * MatD::Identity(5, 5)).norm(), 1e-12);
  Mlp<double> zero;
  zero.add_linear(4, 1, 0.0, rng);  // the critics' head: gain 0, output 0 at init
  EXPECT_EQ(zero.forward(random_batch(4, 3, 5)).norm(), 0.0);
}

TEST(Adam, MatchesHandComputedSteps) {
  VecD p(2);
  p << 1.0, -2.0;
  VecD g(2);
  std::vector<Eigen::Map<VecD>> params{Eigen::Map<VecD>(p.data(), 2)};
  std::vector<Eigen::Map<VecD>> grads{Eigen::Map<VecD>(g.data(), 2)};
  Adam<double> adam(params, 0.1, 1e-5);
  // step 1: m = 0.1 g, v = 0.001 g^2, m_hat = g, v_hat = g^2: p -= 0.1 g / (|g| + 1e-5)
  g << 0.5, -4.0;
  adam.step(params, grads);
  EXPECT_NEAR(p[0], 1.0 - 0.1 * 0.5 / (0.5 + 1e-5), 1e-15);
  EXPECT_NEAR(p[1], -2.0 + 0.1 * 4.0 / (4.0 + 1e-5), 1e-15);
  // step 2 with g = (1, 1): m = 0.9 * 0.05 + 0.1 = 0.145 (first), v = 0.999 * 0.00025 + 0.001
  const double p0 = p[0];
  g << 1.0, 1.0;
  adam.step(params, grads);
  const double m = 0.9 * 0.05 + 0.1, v = 0.999 * 0.00025 + 0.001;
  const double mh = m / (1 - 0.81), vh = v / (1 - 0.999 * 0.999);
  EXPECT_NEAR(p[0], p0 - 0.1 * mh / (std::sqrt(vh) + 1e-5), 1e-14);
}

TEST(Adam, GlobalNormClippingScalesAllNetworksGradientsTogether) {
  VecD a(2), b(1);
  a << 3.0, 0.0;
  b << 4.0;
  std::vector<Eigen::Map<VecD>> g{Eigen::Map<VecD>(a.data(), 2), Eigen::Map<VecD>(b.data(), 1)};
  EXPECT_DOUBLE_EQ(clip_grad_norm<double>(g, 10.0), 5.0);
  EXPECT_DOUBLE_EQ(a[0], 3.0) << "below the bound: untouched";
  EXPECT_DOUBLE_EQ(clip_grad_norm<double>(g, 1.0), 5.0);
  EXPECT_NEAR(std::sqrt(a.squaredNorm() + b.squaredNorm()), 5.0 / (5.0 + 1e-6), 1e-12);
  EXPECT_NEAR(a[0] / b[0], 0.75, 1e-15) << "direction kept";
}

TEST(Gae, MatchesHandComputedReturnsWithAnEpisodeEnd) {
  // T = 3, N = 1; the episode ends after step 1 (mask[2] = 0)
  const double r[3] = {1.0, 2.0, 3.0};
  const double v[4] = {0.5, 0.4, 0.3, 0.2};
  const double mask[4] = {1, 1, 0, 1};
  double adv[3], ret[3];
  const double g = 0.9, l = 0.8;
  gae(3, 1, r, v, mask, g, l, adv, ret);
  const double d2 = 3.0 + g * 0.2 - 0.3;         // step 2 bootstraps from V_3
  const double d1 = 2.0 + g * 0.3 * 0 - 0.4;     // the episode ended after step 1
  const double d0 = 1.0 + g * 0.4 - 0.5;
  EXPECT_NEAR(adv[2], d2, 1e-15);
  EXPECT_NEAR(adv[1], d1, 1e-15) << "no credit flows back across the end";
  EXPECT_NEAR(adv[0], d0 + g * l * d1, 1e-15);
  EXPECT_NEAR(ret[0], adv[0] + 0.5, 1e-15);
}

TEST(ValueNormalizer, MatchesHandComputedStatistics) {
  ValueNormalizer n;
  EXPECT_DOUBLE_EQ(n.mean(), 0.0);
  EXPECT_DOUBLE_EQ(n.var(), 1e-2) << "at init: denormalise is x 0.1";
  EXPECT_DOUBLE_EQ(n.denormalize(1.0), 0.1);
  const double x[4] = {1, 2, 3, 4};
  n.update(x, 4);
  // one batch: debiased mean 2.5, E[x^2] 7.5, var 7.5 - 6.25
  EXPECT_NEAR(n.mean(), 2.5, 1e-9);
  EXPECT_NEAR(n.var(), 1.25, 1e-8);
  EXPECT_NEAR(n.normalize(2.5 + std::sqrt(1.25)), 1.0, 1e-8);
  EXPECT_NEAR(n.denormalize(n.normalize(3.7)), 3.7, 1e-12);
  const double y[2] = {10, 10};
  n.update(y, 2);
  // two batches weigh almost equally (beta ~ 1): mean ~ (2.5 + 10) / 2
  EXPECT_NEAR(n.mean(), 6.25, 1e-4);
}

TEST(DiagGaussian, LogProbEntropyKlAndTheirGradients) {
  DiagGaussian<double> pi(3);
  EXPECT_NEAR(pi.std()[0], 0.5 / (1 + std::exp(-1.0)), 1e-15) << "s0 = 0.3655";
  MatD mean = random_batch(3, 4, 6), a = random_batch(3, 4, 7);
  const auto log_prob = [&a](const DiagGaussian<double>& g, const MatD& m) {
    MatD out(m.rows(), m.cols());
    g.log_prob(m, a, out);
    return out;
  };
  const MatD lp = log_prob(pi, mean);
  const double s = pi.std()[1];
  EXPECT_NEAR(lp(1, 2), -0.5 * std::pow((a(1, 2) - mean(1, 2)) / s, 2) - std::log(s) - 0.5 * std::log(2 * M_PI), 1e-12);
  EXPECT_NEAR(pi.entropy(), 0.5 + 0.5 * std::log(2 * M_PI) + std::log(s), 1e-12);
  // gradients of sum(w .* logp) by central differences, w.r.t. the mean and p
  const MatD w = random_batch(3, 4, 8);
  pi.gp.setZero();
  MatD dmean;
  pi.backward_log_prob(mean, a, w, dmean);
  const double h = 1e-6;
  for (int i = 0; i < mean.size(); ++i) {
    MatD mp = mean, mm = mean;
    mp.data()[i] += h;
    mm.data()[i] -= h;
    const double fd = (log_prob(pi, mp).cwiseProduct(w).sum() - log_prob(pi, mm).cwiseProduct(w).sum()) / (2 * h);
    EXPECT_NEAR(dmean.data()[i], fd, 1e-6);
  }
  for (int k = 0; k < 3; ++k) {
    DiagGaussian<double> q = pi;
    q.p[k] += h;
    const double up = log_prob(q, mean).cwiseProduct(w).sum();
    q.p[k] -= 2 * h;
    const double down = log_prob(q, mean).cwiseProduct(w).sum();
    EXPECT_NEAR(pi.gp[k], (up - down) / (2 * h), 1e-6) << "std parameter " << k;
  }
  pi.gp.setZero();
  pi.backward_entropy(1.0);
  DiagGaussian<double> q = pi;
  q.p[0] += h;
  const double e_up = q.entropy();
  q.p[0] -= 2 * h;
  EXPECT_NEAR(pi.gp[0], (e_up - q.entropy()) / (2 * h), 1e-8);
  // KL: zero for identical distributions, the closed form otherwise
  const VecD s_old = pi.std();
  MatD kl(mean.rows(), mean.cols());
  diag_gaussian_kl<double>(mean, s_old, mean, s_old, kl);
  EXPECT_LT(kl.norm(), 1e-15);
  const VecD s_new = s_old * 1.3;
  diag_gaussian_kl<double>(mean, s_old, a, s_new, kl);
  const double expect = std::log(1.3) + (s_old[0] * s_old[0] + std::pow(mean(0, 0) - a(0, 0), 2)) / (2 * s_new[0] * s_new[0]) - 0.5;
  EXPECT_NEAR(kl(0, 0), expect, 1e-12);
}

}  // namespace
}  // namespace safehands::rl

namespace safehands::rl {
namespace {

// Central differences of a per-sample loss function against its analytic gradient, at random
// points away from the kinks.
template <class F>
void check_loss(F loss, int n, const std::vector<double>& x0, double tol) {
  std::vector<double> grad(n), scratch(n);
  loss(x0.data(), grad.data());
  const double h = 1e-7;
  for (int i = 0; i < n; ++i) {
    std::vector<double> xp = x0, xm = x0;
    xp[i] += h;
    xm[i] -= h;
    const double fd = (loss(xp.data(), scratch.data()) - loss(xm.data(), scratch.data())) / (2 * h);
    EXPECT_NEAR(grad[i], fd, tol) << "sample " << i;
  }
}

TEST(Surrogates, RewardAndCostSurrogatesPassFiniteDifferences) {
  const int n = 40;
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> log_ratio(n), h(n), adv(n);
  for (int i = 0; i < n; ++i) {
    log_ratio[i] = 0.4 * u(rng);        // ratios from 0.67 to 1.5: both sides of the clip
    h[i] = 1 + 0.08 * u(rng);           // a clipped earlier-agents factor
    adv[i] = u(rng);
  }
  const double eps = 0.2;
  auto reward = [&](const double* lr, double* g) { return clipped_surrogate(lr, h.data(), adv.data(), n, eps, g); };
  auto cost = [&](const double* lr, double* g) { return clipped_cost_surrogate(lr, h.data(), adv.data(), n, eps, g); };
  check_loss(reward, n, log_ratio, 1e-6);
  check_loss(cost, n, log_ratio, 1e-6);
  // at rho = h = 1 both equal mean(A), and the cost surrogate bounds the reward one from above
  std::vector<double> zero(n, 0.0), ones(n, 1.0), g(n);
  double mean_adv = 0;
  for (double a : adv) mean_adv += a / n;
  EXPECT_NEAR(clipped_surrogate(zero.data(), ones.data(), adv.data(), n, eps, g.data()), mean_adv, 1e-15);
  EXPECT_GE(clipped_cost_surrogate(log_ratio.data(), h.data(), adv.data(), n, eps, g.data()),
            clipped_surrogate(log_ratio.data(), h.data(), adv.data(), n, eps, g.data()));
}

TEST(Surrogates, ClippedValueLossWithCorrectAndReferenceHuber) {
  const int n = 30;
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> v(n), v_old(n), y(n);
  for (int i = 0; i < n; ++i) {
    v_old[i] = u(rng);
    v[i] = v_old[i] + 0.5 * u(rng);  // some beyond the 0.2 clip
    y[i] = 30 * u(rng);              // errors on both sides of the Huber threshold
  }
  for (bool bug : {false, true}) {
    auto loss = [&](const double* vv, double* g) {
      return clipped_value_loss(vv, v_old.data(), y.data(), n, 0.2, 10.0, bug, g);
    };
    check_loss(loss, n, v, 1e-6);
  }
  double d;
  EXPECT_DOUBLE_EQ(huber(-15.0, 10.0, false, d), 100.0);
  EXPECT_DOUBLE_EQ(d, -10.0);
  EXPECT_DOUBLE_EQ(huber(-15.0, 10.0, true, d), 0.0) << "the reference's bug, on request";
  EXPECT_DOUBLE_EQ(huber(3.0, 10.0, false, d), 4.5);
}

}  // namespace
}  // namespace safehands::rl

namespace safehands::rl {
namespace {

TEST(Fisher, ProductMatchesTheExplicitFisherOfATinyPolicy) {
  std::mt19937_64 rng(21);
  Mlp<double> net = Mlp<double>::make(3, 4, 1, 2, Activation::kElu, true, 0.7, rng);
  DiagGaussian<double> pi(2);
  pi.p << 0.3, -0.4;
  const MatD x = random_batch(3, 5, 22);
  const int B = 5, A = 2, P = net.num_parameters();
  net.forward(x);
  // explicit Jacobian rows d mu(a, b) / d theta, one backward pass per output entry
  MatD J(A * B, P);
  for (int b = 0; b < B; ++b)
    for (int a = 0; a < A; ++a) {
      MatD e = MatD::Zero(A, B);
      e(a, b) = 1;
      net.zero_grad();
      net.forward(x);
      net.backward(e);
      int col = 0;
      for (const auto& g : net.gradients())
        for (int i = 0; i < g.size(); ++i) J(b * A + a, col++) = g[i];
    }
  const VecD s = pi.std();
  MatD W = MatD::Zero(A * B, A * B);
  for (int b = 0; b < B; ++b)
    for (int a = 0; a < A; ++a) W(b * A + a, b * A + a) = 1 / (s[a] * s[a]) / B;
  const MatD F = J.transpose() * W * J;
  // a random direction
  PolicyVector<double> v;
  std::normal_distribution<double> n(0, 1);
  VecD flat(P);
  for (int i = 0; i < P; ++i) flat[i] = n(rng);
  int col = 0;
  for (const auto& g : net.gradients()) {
    v.net.emplace_back(flat.segment(col, g.size()));
    col += static_cast<int>(g.size());
  }
  v.p = VecD::Random(2);
  net.forward(x);
  net.zero_grad();
  PolicyVector<double> Fv;
  FisherProduct<double>()(net, pi, v, 0.1, Fv);
  const VecD expect = F * flat + 0.1 * flat;
  col = 0;
  for (const auto& block : Fv.net)
    for (int i = 0; i < block.size(); ++i, ++col) EXPECT_NEAR(block[i], expect[col], 1e-10 * (1 + std::abs(expect[col])));
  for (int k = 0; k < 2; ++k) {
    const double r = pi.dstd_dp()[k] / s[k];
    EXPECT_NEAR(Fv.p[k], 2 * r * r * v.p[k] + 0.1 * v.p[k], 1e-14) << "std block";
  }
  for (const auto& g : net.gradients()) EXPECT_EQ(g.norm(), 0.0) << "the caller's gradients are kept";
}

struct PlainVector {  // the interface ConjugateGradient needs, over Eigen
  VecD x;
  double dot(const PlainVector& o) const { return x.dot(o.x); }
  void axpy(double a, const PlainVector& o) { x += a * o.x; }
  void scale(double a) { x *= a; }
};

TEST(ConjugateGradient, SolvesRandomSpdSystems) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const MatD R = random_batch(20, 20, seed);
    const MatD A = R * R.transpose() + 0.5 * MatD::Identity(20, 20);
    const PlainVector b{random_batch(20, 1, seed + 10).col(0)};
    PlainVector x;
    ConjugateGradient<PlainVector>().solve([&](const PlainVector& d, PlainVector& out) { out.x = A * d.x; }, b, 60, x,
                                           1e-24);
    EXPECT_LT((A * x.x - b.x).norm(), 1e-8 * b.x.norm()) << "seed " << seed;
  }
}

}  // namespace
}  // namespace safehands::rl

#include "rl/cpo.hpp"

namespace safehands::rl {
namespace {

// The step's effect in scalars: b'x = (r - nu s) / lambda, x'Fx = (q - 2 nu r + nu^2 s) / lambda^2.
TEST(Cpo, EveryCaseGivesItsAnalyticStep) {
  const double delta = 0.01;
  // case 4: no cost gradient, feasible: the trust-region step, x'Fx / 2 = delta
  CpoDual d = cpo_dual(2.0, 0, 0, -1, delta, false);
  EXPECT_EQ(d.which_case, 4);
  EXPECT_NEAR(2.0 / (d.lambda * d.lambda) / 2, delta, 1e-15);
  // case 3: far inside the constraint (c^2 / s > 2 delta, c < 0): the same step, nu = 0
  d = cpo_dual(2.0, 0.5, 1.0, -1.0, delta, true);
  EXPECT_EQ(d.which_case, 3);
  EXPECT_EQ(d.nu, 0.0);
  EXPECT_NEAR(2.0 / (d.lambda * d.lambda) / 2, delta, 1e-15);
  // case 0: infeasible beyond reach (c > 0, c^2 / s > 2 delta): recovery along -v_b at the edge
  d = cpo_dual(2.0, 0.5, 1.0, 1.0, delta, true);
  EXPECT_EQ(d.which_case, 0);
  EXPECT_NEAR(d.nu * d.nu * 1.0 / 2, delta, 1e-15);
  // cases 2 and 1: near the constraint, both sides; when nu > 0 the step lands on both boundaries
  for (double c : {-0.05, 0.05}) {
    const double q = 2.0, r = 0.8, s = 1.0;
    d = cpo_dual(q, r, s, c, delta, true);
    EXPECT_EQ(d.which_case, c < 0 ? 2 : 1);
    const double bx = (r - d.nu * s) / d.lambda, xFx = (q - 2 * d.nu * r + d.nu * d.nu * s) / (d.lambda * d.lambda);
    EXPECT_LE(xFx / 2, delta * (1 + 1e-9)) << "inside the trust region, c = " << c;
    EXPECT_LE(c + bx, 1e-9) << "the linearized constraint holds, c = " << c;
    if (d.nu > 0) {
      EXPECT_NEAR(c + bx, 0, 1e-9) << "active constraint";
      EXPECT_NEAR(xFx / 2, delta, 1e-9) << "active trust region";
    }
  }
  // the optimum of the linearized problem by brute force, cases 2 and 1: best g'x = (q - nu r) / lambda
  for (double c : {-0.05, 0.05}) {
    const double q = 2.0, r = 0.8, s = 1.0;
    d = cpo_dual(q, r, s, c, delta, true);
    const double gx = (q - d.nu * r) / d.lambda;
    // parametrize x = a v_g + b v_b: scan (a, b) for the best feasible g'x
    double best = -1e9;
    for (int i = -1000; i <= 1000; ++i)
      for (int j = -1000; j <= 1000; ++j) {
        const double a = i * 5e-4, b = j * 5e-4;
        const double xFx = a * a * q + 2 * a * b * r + b * b * s, bxx = a * r + b * s;
        if (xFx / 2 <= delta && c + bxx <= 0) best = std::max(best, a * q + b * r);
      }
    EXPECT_NEAR(gx, best, 2e-3) << "the dual's step is the constrained optimum, c = " << c;
  }
}

}  // namespace
}  // namespace safehands::rl
