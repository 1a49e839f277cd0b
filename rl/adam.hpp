// Adam (Kingma & Ba 2015) over a network's flat parameter views, and global gradient-norm
// clipping (PyTorch's clip_grad_norm_: scale by max / (norm + 1e-6) when norm > max).
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace safehands::rl {

template <class S>
class Adam {
 public:
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using Views = std::vector<Eigen::Map<Vec>>;

  explicit Adam(const Views& params, S lr, S eps = S(1e-5), S beta1 = S(0.9), S beta2 = S(0.999))
      : lr(lr), eps(eps), beta1(beta1), beta2(beta2) {
    for (const auto& p : params) {
      m.push_back(Vec::Zero(p.size()));
      v.push_back(Vec::Zero(p.size()));
    }
  }

  void step(Views& params, const Views& grads) {
    ++t;
    const S c1 = S(1) - std::pow(beta1, S(t)), c2 = S(1) - std::pow(beta2, S(t));
    for (size_t k = 0; k < params.size(); ++k) {
      m[k] = beta1 * m[k] + (S(1) - beta1) * grads[k];
      v[k] = beta2 * v[k] + (S(1) - beta2) * grads[k].cwiseAbs2();
      // p -= lr * m_hat / (sqrt(v_hat) + eps), as PyTorch orders the terms
      params[k].array() -= lr * (m[k].array() / c1) / ((v[k].array() / c2).sqrt() + eps);
    }
  }

  S lr, eps, beta1, beta2;
  long t = 0;
  std::vector<Vec> m, v;
};

// Returns the norm before clipping.
template <class S>
S clip_grad_norm(std::vector<Eigen::Map<Eigen::Matrix<S, Eigen::Dynamic, 1>>>& grads, S max_norm) {
  S sq = 0;
  for (const auto& g : grads) sq += g.squaredNorm();
  const S norm = std::sqrt(sq);
  if (norm > max_norm) {
    const S scale = max_norm / (norm + S(1e-6));
    for (auto& g : grads) g *= scale;
  }
  return norm;
}

}  // namespace safehands::rl
