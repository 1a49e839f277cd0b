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

  explicit DiagGaussian(int act_dim, S p0 = S(1))
      : p(Vec::Constant(act_dim, p0)),
        gp(Vec::Zero(act_dim)),
        s_(act_dim),
        s2_(act_dim),
        s3_(act_dim),
        inv_s_(act_dim),
        log_norm_(act_dim),
        ds_dp_(act_dim),
        grad_s_(act_dim) {}

  Vec p, gp;  // std parameter and its gradient
  S y_coef = S(0.5), x_coef = S(1);

  // s and ds/dp at the current p, in vectors the head keeps: valid until its next call.
  const Vec& std() const {
    refresh();
    return s_;
  }
  const Vec& dstd_dp() const {
    refresh();
    return ds_dp_;
  }

  // log N(a; mean, s) per dimension: -(a - mean)^2 / (2 s^2) - log s - log(2 pi) / 2, into `out`
  // [act_dim x B] (sized by the caller: a rollout buffer's slice or a kept matrix).
  void log_prob(const ConstRef& mean, const ConstRef& a, Eigen::Ref<Mat> out) const {
    refresh();
    out = ((S(-0.5) * ((a - mean).array().colwise() / s_.array()).square()).colwise() - log_norm_.array()).matrix();
  }
  // Entropy per dimension, averaged over dimensions: 1/2 + log(2 pi)/2 + log s
  S entropy() const {
    refresh();
    return S(0.5) + log_norm_.mean();
  }

  // Gradients of sum(w .* log_prob) with respect to the mean (into dmean, resized) and to p
  // (added to gp).
  void backward_log_prob(const ConstRef& mean, const ConstRef& a, const ConstRef& w, Mat& dmean) {
    refresh();
    const auto d = (a - mean).array();
    dmean.resize(mean.rows(), mean.cols());
    dmean = ((d.colwise() / s2_.array()) * w.array()).matrix();
    // d logp / ds = d^2 / s^3 - 1 / s
    grad_s_ = (((d.square().colwise() / s3_.array()).colwise() - inv_s_.array()) * w.array()).rowwise().sum();
    gp.array() += grad_s_.array() * ds_dp_.array();
  }
  // Gradient of coef * entropy() with respect to p (added to gp): d/dp mean(log s) = (ds/dp / s) / n
  void backward_entropy(S coef) {
    refresh();
    gp.array() += coef * ds_dp_.array() / s_.array() / S(p.size());
  }

 private:
  // s = y sigmoid(p / x) and what the passes divide by (s^2, s^3, 1 / s, log s + log(2 pi) / 2),
  // and ds/dp = y sigmoid (1 - sigmoid) / x, at the current p, into vectors kept for them:
  // every pass reads p afresh (Adam and line searches change it) and allocates nothing (a
  // column-wise operation would evaluate an expression operand into a temporary).
  void refresh() const {
    s_ = (S(1) / (S(1) + (-p.array() / x_coef).exp())).matrix();  // the sigmoid first
    ds_dp_ = (y_coef * s_.array() * (S(1) - s_.array()) / x_coef).matrix();
    s_ *= y_coef;
    s2_ = s_.array().square().matrix();
    s3_ = s_.array().cube().matrix();
    inv_s_ = s_.array().inverse().matrix();
    log_norm_ = (s_.array().log() + S(0.5) * std::log(S(2) * S(M_PI))).matrix();
  }
  mutable Vec s_, s2_, s3_, inv_s_, log_norm_, ds_dp_;
  Vec grad_s_;  // d sum(w logp) / ds
};

// KL(old || new) per dimension for diagonal Gaussians: log(s_n / s_o) + (s_o^2 + (m_o - m_n)^2) / (2 s_n^2) - 1/2,
// into `out` [act_dim x B] (sized by the caller).
template <class S>
void diag_gaussian_kl(const Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>>& mean_old,
                      const Eigen::Matrix<S, Eigen::Dynamic, 1>& std_old,
                      const Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>>& mean_new,
                      const Eigen::Matrix<S, Eigen::Dynamic, 1>& std_new,
                      Eigen::Ref<Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>> out) {
  for (Eigen::Index d = 0; d < out.rows(); ++d) {  // a dimension's constants once, then its samples
    const S so2 = std_old[d] * std_old[d], two_sn2 = S(2) * std_new[d] * std_new[d];
    const S log_ratio = std::log(std_new[d] / std_old[d]) - S(0.5);
    for (Eigen::Index j = 0; j < out.cols(); ++j) {
      const S dm = mean_old(d, j) - mean_new(d, j);
      out(d, j) = log_ratio + (so2 + dm * dm) / two_sn2;
    }
  }
}

}  // namespace safehands::rl
