// The Fisher-vector product of the Gaussian policy (for MACPO's natural gradient) and conjugate
// gradient. For a diagonal Gaussian with mean mu(x; theta) and state-independent std s(p), the
// Fisher matrix is block diagonal: F_theta = E[J' diag(1 / s^2) J] over the batch (J the
// Jacobian of mu), and F_p = diag(2 (ds/dp / s)^2). Products use the network's exact forward-mode
// (jvp) and reverse-mode (backward) passes; the network must hold a forward pass of the batch.
#pragma once

#include <vector>

#include "rl/gaussian_policy.hpp"
#include "rl/mlp.hpp"

namespace safehands::rl {

template <class S>
struct PolicyVector {  // a vector in (network parameters, std parameters) space
  using Vec = typename Mlp<S>::Vec;
  std::vector<Vec> net;
  Vec p;
  // The values of a network's tensors (views) and the std parameters' (allocates only when this
  // vector does not hold those sizes yet).
  void assign(const std::vector<Eigen::Map<Vec>>& tensors, const Vec& std_part) {
    net.resize(tensors.size());
    for (size_t k = 0; k < tensors.size(); ++k) net[k] = tensors[k];
    p = std_part;
  }
  S dot(const PolicyVector& o) const {
    S d = p.dot(o.p);
    for (size_t k = 0; k < net.size(); ++k) d += net[k].dot(o.net[k]);
    return d;
  }
  void axpy(S a, const PolicyVector& x) {  // this += a x
    p += a * x.p;
    for (size_t k = 0; k < net.size(); ++k) net[k] += a * x.net[k];
  }
  void scale(S a) {
    p *= a;
    for (auto& v : net) v *= a;
  }
};

// F v + damping v into `out`, over a batch of `batch` samples the network is passed over by
// for_each_pass(f), which calls f() once per pass with the network holding it (the one-pass form
// below: the network's last forward pass). The network's gradient buffers are used for J' w and
// given back as they were; `saved` and `weighted` are the caller's kept scratch.
template <class S>
struct FisherProduct {
  using Mat = typename Mlp<S>::Mat;
  using Vec = typename Mlp<S>::Vec;
  std::vector<Vec> saved;
  Mat weighted;
  Vec variance;

  template <class ForEachPass>
  void operator()(Mlp<S>& actor, const DiagGaussian<S>& pi, const PolicyVector<S>& v, S damping, PolicyVector<S>& out,
                  Eigen::Index batch, ForEachPass&& for_each_pass) {
    variance = pi.std().array().square().matrix();
    // keep the caller's gradients: compute J' w in the gradient buffers, then restore them
    auto& grads = actor.gradients();
    saved.resize(grads.size());
    for (size_t k = 0; k < grads.size(); ++k) saved[k] = grads[k];
    actor.zero_grad();
    for_each_pass([&] {
      const Mat& jv = actor.jvp(v.net);
      weighted.resize(jv.rows(), jv.cols());
      weighted = (jv.array().colwise() / variance.array()).matrix() / static_cast<S>(batch);
      actor.backward(weighted);
    });
    out.net.resize(grads.size());
    for (size_t k = 0; k < grads.size(); ++k) {
      out.net[k] = grads[k] + damping * v.net[k];
      grads[k] = saved[k];
    }
    // F_p = diag(2 (ds/dp / s)^2)
    out.p = (2 * (pi.dstd_dp().array() / pi.std().array()).square() * v.p.array()).matrix() + damping * v.p;
  }
  // Over the batch of the network's last forward pass.
  void operator()(Mlp<S>& actor, const DiagGaussian<S>& pi, const PolicyVector<S>& v, S damping, PolicyVector<S>& out) {
    (*this)(actor, pi, v, damping, out, actor.layers.back().output.cols(), [](auto&& f) { f(); });
  }
};

// Solves A x = b for symmetric positive definite A given as a product A(d, out) (out = A d),
// `iterations` steps of conjugate gradient (Hestenes and Stiefel) or until the residual norm^2
// < tol. Its residual and directions are kept from solve to solve.
template <class V>
struct ConjugateGradient {
  V r, d, Ad;

  template <class Product>
  void solve(const Product& A, const V& b, int iterations, V& x, double tol = 1e-10) {
    x = b;
    x.scale(0);
    r = b, d = b;
    double rr = r.dot(r);
    for (int it = 0; it < iterations && rr > tol; ++it) {
      A(d, Ad);
      const double alpha = rr / d.dot(Ad);
      x.axpy(alpha, d);
      r.axpy(-alpha, Ad);
      const double rr_new = r.dot(r);
      d.scale(rr_new / rr);
      d.axpy(1, r);
      rr = rr_new;
    }
  }
};

}  // namespace safehands::rl
