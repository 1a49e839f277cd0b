// The reference's diagonal Gaussian head (docs/design.md §6.1): the mean comes from the
// actor network, the standard deviation is state-independent, s = y_coef sigmoid(p / x_coef)
// with a free parameter p per action dimension (y_coef 0.5, x_coef 1, p = 1 at init, so s0 =
// 0.3655 and s stays in (0, 0.5)). Log-probabilities are kept per dimension; batches are
// [act_dim x batch] like the networks'.
#pragma once

#include <Eigen/Dense>
#include <cmath>

namespace safehands::rl {

template <class S>
struct DiagGaussian {
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using ConstRef = Eigen::Ref<const Mat>;  // a matrix or a map of one (a rollout buffer slice), not copied

  explicit DiagGaussian(int act_dim, S p0 = S(1)) : p(Vec::Constant(act_dim, p0)), gp(Vec::Zero(act_dim)) {}

  Vec p, gp;  // std parameter and its gradient
  S y_coef = S(0.5), x_coef = S(1);

  Vec sigmoid() const { return (S(1) / (S(1) + (-p.array() / x_coef).exp())).matrix(); }
  Vec std() const { return y_coef * sigmoid(); }
  // ds/dp = y sigmoid (1 - sigmoid) / x
  Vec dstd_dp() const {
    const Vec sg = sigmoid();
    return (y_coef * sg.array() * (S(1) - sg.array()) / x_coef).matrix();
  }

  // log N(a; mean, s) per dimension: -(a - mean)^2 / (2 s^2) - log s - log(2 pi) / 2
  Mat log_prob(const Mat& mean, const ConstRef& a) const {
    const Vec s = std();
    const Mat z = (a - mean).array().colwise() / s.array();
    return ((-S(0.5) * z.array().square()).colwise() - (s.array().log() + S(0.5) * std::log(S(2) * S(M_PI)))).matrix();
  }
  // Entropy per dimension, averaged over dimensions: 1/2 + log(2 pi)/2 + log s
  S entropy() const { return S(0.5) + S(0.5) * std::log(S(2) * S(M_PI)) + std().array().log().mean(); }

  // Gradients of sum(w .* log_prob) with respect to the mean (returned) and to p (added to gp).
  Mat backward_log_prob(const Mat& mean, const ConstRef& a, const Mat& w) {
    const Vec s = std();
    const Mat d = a - mean;
    const Mat dmean = (d.array().colwise() / s.array().square()).matrix().cwiseProduct(w);
    // d logp / ds = d^2 / s^3 - 1 / s
    const Mat dlds = ((d.array().square().colwise() / s.array().cube()).colwise() - s.array().inverse()).matrix();
    gp += (dlds.cwiseProduct(w).rowwise().sum().array() * dstd_dp().array()).matrix();
    return dmean;
  }
  // Gradient of coef * entropy() with respect to p (added to gp): d/dp mean(log s) = (ds/dp / s) / n
  void backward_entropy(S coef) {
    gp += (coef * dstd_dp().array() / std().array() / S(p.size())).matrix();
  }
};

// KL(old || new) per dimension for diagonal Gaussians: log(s_n / s_o) + (s_o^2 + (m_o - m_n)^2) / (2 s_n^2) - 1/2
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> diag_gaussian_kl(const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& mean_old,
                                                                 const Eigen::Matrix<S, Eigen::Dynamic, 1>& std_old,
                                                                 const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& mean_new,
                                                                 const Eigen::Matrix<S, Eigen::Dynamic, 1>& std_new) {
  const Eigen::Array<S, Eigen::Dynamic, 1> so2 = std_old.array().square(), sn2 = std_new.array().square();
  const Eigen::Array<S, Eigen::Dynamic, Eigen::Dynamic> dm2 = (mean_old - mean_new).array().square();
  return (((dm2.colwise() + so2).colwise() / (S(2) * sn2)).colwise() + ((std_new.array() / std_old.array()).log() - S(0.5)))
      .matrix();
}

}  // namespace safehands::rl
