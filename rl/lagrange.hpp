#pragma once
// The once-per-iteration rules that move an agent's Lagrange multiplier from its measured mean
// episode cost J_c against the limit d (MAPPO-L and MACPAO; the reference's per-actor-step rule
// is lagrange_step in trainer.hpp). Each rule keeps its memory here, saved in checkpoints.
#include <cstdint>
#include <vector>

namespace safehands::rl {

// The PID Lagrangian (Stooke, Achiam and Abbeel 2020, "Responsive Safety in Reinforcement
// Learning by PID Lagrangian Methods", Algorithm 2; OmniSafe's PIDLagrangian):
//   e_k = J_c,k - d
//   I_k = max(0, I_{k-1} + ki e_k)                       (integral, projected; I_0 = lambda_init)
//   P_k = EMA_alpha(e)_k                                  (smoothed error)
//   D_k = max(0, EMA_alpha(J_c)_k - EMA_alpha(J_c)_{k-delay})   (only a rising cost)
//   lambda_k = max(0, kp P_k + I_k + kd D_k)
// The integral term alone is dual ascent (lambda moves with the error); the proportional term
// answers at once and is gone when the error is; the derivative term pushes back while the cost
// rises, before it crosses the limit: the two damp the oscillation of plain dual ascent. Our
// EMAs start at their first sample (OmniSafe's start at 0), and D reads the oldest smoothed cost
// held until `delay` are held.
constexpr int kMaxPidDelay = 1000;

struct PidGains {
  double kp = 0.1, ki = 0.001, kd = 0.05;  // the gains measured best on Hand Over (docs/results/lambda)
  double ema_alpha = 0.95;  // weight of the past in both EMAs
  int delay = 10;           // iterations over which the cost's rise is measured, 1..kMaxPidDelay
};

struct LagrangeMemory {
  // Adam on the loss -lambda (J_c - d)
  double adam_m = 0, adam_v = 0;
  std::int64_t adam_t = 0;
  // PID
  double pid_integral = 0, pid_error_ema = 0, pid_cost_ema = 0;
  std::int64_t pid_updates = 0;
  std::vector<double> pid_cost_history;  // the smoothed cost of the last `delay` updates, oldest first
};

// Adam (PyTorch's betas 0.9, 0.999 and order) with step size lr on the gradient d - J_c of
// -lambda (J_c - d), projected at 0 (OmniSafe's Lagrange multiplier). Returns the new lambda.
double adam_lambda_step(double lambda, LagrangeMemory& memory, double lr, double ep_cost, double limit);
// One PID update; returns the new lambda. `memory.pid_integral` holds lambda_init before the first.
double pid_lambda_step(LagrangeMemory& memory, const PidGains& gains, double ep_cost, double limit);

}  // namespace safehands::rl
