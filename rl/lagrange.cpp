#include "rl/lagrange.hpp"

#include <algorithm>
#include <cmath>

namespace safehands::rl {

double adam_lambda_step(double lambda, LagrangeMemory& m, double lr, double ep_cost, double limit) {
  const double g = limit - ep_cost, beta1 = 0.9, beta2 = 0.999, eps = 1e-8;
  ++m.adam_t;
  m.adam_m = beta1 * m.adam_m + (1 - beta1) * g;
  m.adam_v = beta2 * m.adam_v + (1 - beta2) * g * g;
  const double m_hat = m.adam_m / (1 - std::pow(beta1, double(m.adam_t)));
  const double v_hat = m.adam_v / (1 - std::pow(beta2, double(m.adam_t)));
  return std::max(0.0, lambda - lr * m_hat / (std::sqrt(v_hat) + eps));
}

double pid_lambda_step(LagrangeMemory& m, const PidGains& k, double ep_cost, double limit) {
  const double error = ep_cost - limit;
  m.pid_integral = std::max(0.0, m.pid_integral + k.ki * error);
  if (m.pid_updates == 0) {
    m.pid_error_ema = error;
    m.pid_cost_ema = ep_cost;
  } else {
    m.pid_error_ema = k.ema_alpha * m.pid_error_ema + (1 - k.ema_alpha) * error;
    m.pid_cost_ema = k.ema_alpha * m.pid_cost_ema + (1 - k.ema_alpha) * ep_cost;
  }
  ++m.pid_updates;
  const double oldest = m.pid_cost_history.empty() ? m.pid_cost_ema : m.pid_cost_history.front();
  const double rise = std::max(0.0, m.pid_cost_ema - oldest);
  if (int(m.pid_cost_history.size()) >= std::max(1, k.delay)) m.pid_cost_history.erase(m.pid_cost_history.begin());
  m.pid_cost_history.push_back(m.pid_cost_ema);
  return std::max(0.0, k.kp * m.pid_error_ema + m.pid_integral + k.kd * rise);
}

}  // namespace safehands::rl
