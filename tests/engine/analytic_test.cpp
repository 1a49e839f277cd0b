// Analytic cases: pendulum periods, energy behaviour of chains, free fall, torque-free rotation,
// and the integrator's convergence order. All in double, one env (scalar path).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/algorithms.hpp"
#include "engine/body_inertia.hpp"
#include "engine/spatial.hpp"
#include "constraint/step.hpp"
#include "support/test_models.hpp"

namespace safehands {
namespace {

constexpr double kG = 9.81;

// Period from upward zero crossings of q (linear interpolation), averaged over the run.
double measure_period(const Model& m, double q0, double duration) {
  Data<double> d(m, 1);
  d.qpos.set(0, 0, q0);
  double prev = q0, t = 0;
  std::vector<double> crossings;
  const double dt = m.opt.timestep;
  while (t < duration) {
    step(m, d);
    t += dt;
    const double q = d.qpos.get(0, 0);
    if (prev < 0 && q >= 0) crossings.push_back(t - dt * q / (q - prev));
    prev = q;
  }
  return (crossings.back() - crossings.front()) / (crossings.size() - 1);
}

// Complete elliptic integral of the first kind by the arithmetic-geometric mean.
double elliptic_K(double k) {
  double a = 1, b = std::sqrt(1 - k * k);
  for (int i = 0; i < 40; ++i) {
    const double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
  }
  return std::numbers::pi / (2 * a);
}

TEST(Pendulum, SmallAmplitudePeriod) {
  const double L = 1.0;
  const Model m = testing::pendulum(L, 1.0, 1e-9);
  const double T = measure_period(m, 0.01, 30.0);
  const double T0 = 2 * std::numbers::pi * std::sqrt(L / kG);
  EXPECT_NEAR(T / T0, 1.0, 1e-3);
}

TEST(Pendulum, LargeAmplitudePeriodMatchesEllipticIntegral) {
  const double L = 1.0, theta0 = 2.0;
  const Model m = testing::pendulum(L, 1.0, 1e-9);
  const double T = measure_period(m, theta0, 40.0);
  const double T_exact = 4 * std::sqrt(L / kG) * elliptic_K(std::sin(theta0 / 2));
  EXPECT_NEAR(T / T_exact, 1.0, 1e-3);
}

// Max |E(t) - E(0)| over a run, relative to the system's energy scale m_total g L_total.
double max_energy_error(const Model& m, const EnvState& s, double duration, double scale) {
  Data<double> d(m, 1);
  set_state(m, d, 0, s);
  auto total = [&] {
    forward_kinematics(m, d, 0);
    double T, V;
    energy(m, d, 0, T, V);
    return T + V;
  };
  const double E0 = total();
  double worst = 0;
  for (int k = 0; k < std::lround(duration / m.opt.timestep); ++k) {
    step(m, d);
    worst = std::max(worst, std::abs(total() - E0));
  }
  return worst / scale;
}

// Our semi-implicit Euler (velocities first, then positions with the new velocities) is
// first order and, since M depends on q, not exactly symplectic: the energy error grows like
// c * dt. The constant c, measured where the error is asymptotic (960 Hz), extrapolates to
// 0.33% (double pendulum) and 0.37% (10-link chain) of m g L at 120 Hz; the bound is 1%, about
// 2.7x that. Large chaotic swings (1.2 rad) give 9% at 120 Hz and also converge at first order.
constexpr double kEnergyBound = 0.01;

TEST(Energy, DoublePendulumDriftIsBounded) {
  const Model m = testing::chain(2, 0.5, 1.0);
  const EnvState s{{0.5, -0.3}, {0, 0}, {}, 0};
  const double err = max_energy_error(m, s, 10.0, 2 * kG * 1.0);
  RecordProperty("relative_energy_error", std::to_string(err));
  EXPECT_LT(err, kEnergyBound);
}

TEST(Energy, TenLinkChainDriftIsBounded) {
  const Model m = testing::chain(10, 0.25, 0.1);
  EnvState s;
  s.qpos.assign(10, 0.1);
  s.qvel.assign(10, 0.0);
  const double err = max_energy_error(m, s, 10.0, 1.0 * kG * 2.5);
  RecordProperty("relative_energy_error", std::to_string(err));
  EXPECT_LT(err, kEnergyBound);
}

TEST(Energy, HalvingDtHalvesTheError) {
  const EnvState s{{1.2, -0.8}, {0, 0}, {}, 0};
  const double e1 = max_energy_error(testing::chain(2, 0.5, 1.0, 1.0 / 120), s, 3.0, 2 * kG);
  const double e2 = max_energy_error(testing::chain(2, 0.5, 1.0, 1.0 / 240), s, 3.0, 2 * kG);
  const double e4 = max_energy_error(testing::chain(2, 0.5, 1.0, 1.0 / 480), s, 3.0, 2 * kG);
  EXPECT_NEAR(e1 / e2, 2.0, 0.5);
  EXPECT_NEAR(e2 / e4, 2.0, 0.5);
}

Model free_body(double dt, bool gravity, std::array<double, 6> inertia = {0.01, 0.02, 0.03, 0, 0, 0}) {
  ModelBuilder b;
  b.options().timestep = dt;
  BodySpec s;
  s.name = "body";
  s.pos = {0, 0, 1};
  s.joint.name = "free";
  s.joint.type = JointType::kFree;
  s.mass = 1.0;
  s.inertia = inertia;
  s.gravity = gravity;
  b.add_body(s);
  return b.compile();
}

TEST(FreeBody, FreeFallMatchesClosedForm) {
  const double dt = 1.0 / 120;
  const Model m = free_body(dt, true);
  Data<double> d(m, 1);
  d.qvel.set(0, 0, 0.5);  // horizontal throw
  const int n = 240;
  for (int k = 0; k < n; ++k) step(m, d);
  // semi-implicit Euler: v_n = v0 + g n dt, z_n = z0 - g dt^2 n (n + 1) / 2 exactly
  EXPECT_NEAR(d.qvel.get(0, 2), -kG * n * dt, 1e-12);
  EXPECT_NEAR(d.qpos.get(0, 2), 1.0 - kG * dt * dt * n * (n + 1) / 2, 1e-12);
  EXPECT_NEAR(d.qpos.get(0, 0), 0.5 * n * dt, 1e-12);
  // and the continuous solution up to the method's O(dt) offset g t dt / 2
  const double t = n * dt;
  EXPECT_NEAR(d.qpos.get(0, 2), 1.0 - 0.5 * kG * t * t, 0.5 * kG * t * dt + 1e-12);
  EXPECT_NEAR(d.qpos.get(0, 3), 1.0, 1e-15);  // no rotation
}

// World angular momentum L = R I w_body of a torque-free body.
Vec3d world_momentum(const Model& m, Data<double>& d) {
  forward_kinematics(m, d, 0);
  const Vec3<double> com = load3(d.scratch(d.xipos) + 3);
  const Inertia<double> I = body_world_inertia(m, 1, load_mat3(d.xmat.block(0) + 9), com);
  const Force<double> h = I * motion_from(d.cvel.block(0) + 6);
  // moment about the COM: n_O - c x p
  const Vec3<double> L = h.n - cross(com, h.f);
  return {L.x, L.y, L.z};
}

double momentum_drift(double dt, double duration, double* L_norm) {
  const Model m = free_body(dt, false);
  Data<double> d(m, 1);
  d.qvel.set(0, 3, 1.0);
  d.qvel.set(0, 4, 0.1);
  d.qvel.set(0, 5, 2.0);
  const Vec3d L0 = world_momentum(m, d);
  double worst = 0;
  for (int k = 0; k < std::lround(duration / dt); ++k) {
    step(m, d);
    const Vec3d L = world_momentum(m, d);
    worst = std::max(worst, std::hypot(L[0] - L0[0], L[1] - L0[1], L[2] - L0[2]));
  }
  if (L_norm) *L_norm = std::hypot(L0[0], L0[1], L0[2]);
  return worst;
}

// Explicit Euler on Euler's equations makes a local error of (dt^2 / 2) |dL/dt error| per step,
// where the neglected term is I dw/dt's derivative ~ |I| |w|^3. Over T: |dL| <= T dt |I| |w|^3 / 2.
// Here |I| = 0.03, |w| = 2.24, T = 10 s, dt = 1/120: bound 0.0140.
TEST(FreeBody, TorqueFreeMomentumDriftUnderDerivedBoundAndFirstOrder) {
  double L_norm = 0;
  const double w = std::sqrt(1.0 + 0.01 + 4.0);
  const double bound = 10.0 * (1.0 / 120) * 0.03 * w * w * w / 2;
  const double drift = momentum_drift(1.0 / 120, 10.0, &L_norm);
  EXPECT_LT(drift, bound);
  const double drift2 = momentum_drift(1.0 / 240, 10.0, nullptr);
  const double drift4 = momentum_drift(1.0 / 480, 10.0, nullptr);
  EXPECT_NEAR(drift / drift2, 2.0, 0.5);
  EXPECT_NEAR(drift2 / drift4, 2.0, 0.5);
}

TEST(FreeBody, SpinningBodyRotationConvergesFirstOrder) {
  // final orientation error against a fine-step reference halves with dt
  auto final_quat = [](double dt) {
    const Model m = free_body(dt, false);
    Data<double> d(m, 1);
    d.qvel.set(0, 3, 1.0);
    d.qvel.set(0, 4, 0.1);
    d.qvel.set(0, 5, 2.0);
    for (int k = 0; k < std::lround(2.0 / dt); ++k) step(m, d);
    return std::array<double, 4>{d.qpos.get(0, 3), d.qpos.get(0, 4), d.qpos.get(0, 5), d.qpos.get(0, 6)};
  };
  const auto ref = final_quat(1.0 / 15360);
  auto err = [&](double dt) {
    const auto q = final_quat(dt);
    const double dotp = std::abs(q[0] * ref[0] + q[1] * ref[1] + q[2] * ref[2] + q[3] * ref[3]);
    return 2 * std::acos(std::min(1.0, dotp));
  };
  const double e1 = err(1.0 / 120), e2 = err(1.0 / 240), e4 = err(1.0 / 480);
  EXPECT_NEAR(e1 / e2, 2.0, 0.5);
  EXPECT_NEAR(e2 / e4, 2.0, 0.5);
}

TEST(Pendulum, LargeAmplitudePeriodConvergesSecondOrder) {
  // symplectic Euler's phase error is second order in dt
  const double L = 1.0, theta0 = 2.0;
  const double T_exact = 4 * std::sqrt(L / kG) * elliptic_K(std::sin(theta0 / 2));
  const double e1 = std::abs(measure_period(testing::pendulum(L, 1, 1e-9, 1.0 / 60), theta0, 40) - T_exact);
  const double e2 = std::abs(measure_period(testing::pendulum(L, 1, 1e-9, 1.0 / 120), theta0, 40) - T_exact);
  EXPECT_GT(e1 / e2, 3.0);
  EXPECT_LT(e1 / e2, 5.0);
}

TEST(FreeBody, IntermediateAxisFlips) {
  const Model m = free_body(1.0 / 120, false, {0.01, 0.02, 0.03, 0, 0, 0});
  Data<double> d(m, 1);
  d.qvel.set(0, 3, 0.01);
  d.qvel.set(0, 4, 2.0);
  d.qvel.set(0, 5, 0.01);
  double min_wy = 2.0;
  for (int k = 0; k < 1200; ++k) {
    step(m, d);
    min_wy = std::min(min_wy, d.qvel.get(0, 4));
  }
  EXPECT_LT(min_wy, -1.9);  // spin about the middle axis reverses
}

}  // namespace
}  // namespace safehands
