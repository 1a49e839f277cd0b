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
  std::vector<typename Mlp<S>::Vec> net;
  typename Mlp<S>::Vec p;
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

// F v + damping v, over the batch of the network's last forward pass.
template <class S>
PolicyVector<S> fisher_vector_product(Mlp<S>& actor, const DiagGaussian<S>& pi, const PolicyVector<S>& v, S damping) {
  using Mat = typename Mlp<S>::Mat;
  const Mat jv = actor.jvp(v.net);
  const S batch = static_cast<S>(jv.cols());
  using Vec = typename Mlp<S>::Vec;
  // Vec, not auto: an Eigen expression over the temporaries std() and dstd_dp() return would
  // outlive them
  const Vec s = pi.std();
  const Mat weighted = (jv.array().colwise() / s.array().square()).matrix() / batch;
  // keep the caller's gradients: compute J' w in the gradient buffers, then restore them
  std::vector<typename Mlp<S>::Vec> saved;
  for (auto& g : actor.gradients()) saved.emplace_back(g);
  actor.zero_grad();
  actor.backward(weighted);
  PolicyVector<S> out;
  auto grads = actor.gradients();
  for (size_t k = 0; k < grads.size(); ++k) {
    out.net.emplace_back(grads[k] + damping * v.net[k]);
    grads[k] = saved[k];
  }
  const Vec ratio = (pi.dstd_dp().array() / s.array()).matrix();
  out.p = (2 * ratio.array().square() * v.p.array()).matrix() + damping * v.p;
  return out;
}

// Solves A x = b for symmetric positive definite A given as a product, `iterations` steps of
// conjugate gradient (Hestenes and Stiefel) or until the residual norm^2 < tol.
template <class V, class Product>
V conjugate_gradient(const Product& A, const V& b, int iterations, double tol = 1e-10) {
  V x = b;
  x.scale(0);
  V r = b, d = b;
  double rr = r.dot(r);
  for (int it = 0; it < iterations && rr > tol; ++it) {
    const V Ad = A(d);
    const double alpha = rr / d.dot(Ad);
    x.axpy(alpha, d);
    r.axpy(-alpha, Ad);
    const double rr_new = r.dot(r);
    d.scale(rr_new / rr);
    d.axpy(1, r);
    rr = rr_new;
  }
  return x;
}

}  // namespace safehands::rl
