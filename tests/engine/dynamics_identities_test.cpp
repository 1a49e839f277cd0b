// Cross-checks of the dynamics algorithms against each other on random trees (double):
// RNEA, CRBA + L^T D L, ABA must describe the same M(q) and C(q, v) to 1e-10.
#include <gtest/gtest.h>

#include "engine/algorithms.hpp"
#include "engine/env_queries.hpp"
#include "support/test_helpers.hpp"
#include "support/test_models.hpp"

namespace safehands {
namespace {

using testing::dense_from_sparse;
using testing::to_eigen;

class RandomTree : public ::testing::TestWithParam<unsigned> {};

TEST_P(RandomTree, RneaCrbaAbaAgree) {
  const unsigned seed = GetParam();
  const Model m = testing::random_tree(seed, 4 + seed % 12);
  std::mt19937 rng(seed * 7919u + 1);
  Data<double> d(m, 1);
  for (int trial = 0; trial < 5; ++trial) {
    set_state(m, d, 0, testing::random_state(m, rng));
    // random external wrenches exercise that path too
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < 6 * m.nbody; ++i) d.xfrc_applied.block(0)[i] = u(rng);
    forward_kinematics(m, d, 0);
    mass_matrix(m, d, 0);
    bias_forces(m, d, 0);
    const Eigen::MatrixXd M = dense_from_sparse(m, d.scratch(d.qM));
    const Eigen::VectorXd bias = to_eigen(d.scratch(d.qfrc_bias), m.nv);

    // M symmetric positive definite
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);

    // RNEA(q, v, a) = M a + bias
    std::vector<double> a(m.nv), tau(m.nv), qacc(m.nv);
    for (double& x : a) x = u(rng);
    inverse_dynamics(m, d, 0, a.data(), tau.data());
    const Eigen::VectorXd tau_crba = M * to_eigen(a.data(), m.nv) + bias;
    const double scale = 1 + tau_crba.cwiseAbs().maxCoeff();
    for (int i = 0; i < m.nv; ++i) EXPECT_NEAR(tau[i], tau_crba[i], 1e-10 * scale) << "dof " << i;

    // ABA(q, v, RNEA(q, v, a)) = a
    aba(m, d, 0, tau.data(), static_cast<const double*>(nullptr), qacc.data());
    for (int i = 0; i < m.nv; ++i) EXPECT_NEAR(qacc[i], a[i], 1e-10 * (1 + std::abs(a[i]))) << "dof " << i;

    // the tree-sparse L^T D L solve equals a dense solve
    std::vector<double> H(d.scratch(d.qM), d.scratch(d.qM) + m.nM), x(tau);
    for (int i = 0; i < m.nv; ++i) x[i] -= bias[i];
    factor_ltdl(m, H.data());
    solve_ltdl(m, H.data(), x.data());
    for (int i = 0; i < m.nv; ++i) EXPECT_NEAR(x[i], a[i], 1e-10 * (1 + std::abs(a[i]))) << "dof " << i;

    // ABA with an extra diagonal equals the CRBA path with the same diagonal (implicit terms)
    std::vector<double> extra(m.nv);
    for (double& e : extra) e = 0.1 * (u(rng) + 1);
    Eigen::MatrixXd Mx = M;
    for (int i = 0; i < m.nv; ++i) Mx(i, i) += extra[i];
    const Eigen::VectorXd rhs = to_eigen(tau.data(), m.nv) - bias;
    const Eigen::VectorXd want = Mx.llt().solve(rhs);
    aba(m, d, 0, tau.data(), extra.data(), qacc.data());
    for (int i = 0; i < m.nv; ++i) EXPECT_NEAR(qacc[i], want[i], 1e-10 * (1 + std::abs(want[i])));
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, RandomTree, ::testing::Range(1u, 41u));

// M and the bias forces are a block's work arrays, not kept per env; the per-env queries must
// return the asked env's own lane of its own block, bit for bit what the scalar path gives for
// that state alone (the lanes equal the scalar path exactly: engine/lanes.hpp).
TEST(EnvQueries, MassMatrixAndBiasOfOneEnvOfABatch) {
  const Model m = testing::random_tree(11, 9, /*with_free=*/true);
  std::mt19937 rng(5);
  constexpr int W = lane_width_v<PackD>;
  const int nenv = 2 * W + 1;  // a partial last block
  Data<PackD> batch(m, nenv);
  std::vector<EnvState> states;
  for (int e = 0; e < nenv; ++e) {
    states.push_back(testing::random_state(m, rng));
    set_state(m, batch, e, states.back());
  }
  for (const int env : {0, W + 2, nenv - 1}) {
    Data<double> alone(m, 1);
    set_state(m, alone, 0, states[env]);
    forward_kinematics(m, alone, 0);
    mass_matrix(m, alone, 0);
    bias_forces(m, alone, 0);
    const Eigen::MatrixXd M_want = dense_from_sparse(m, alone.scratch(alone.qM));
    const std::vector<double> M = mass_matrix_of(m, batch, env);
    const std::vector<double> bias = bias_forces_of(m, batch, env);
    for (int i = 0; i < m.nv; ++i) {
      EXPECT_EQ(bias[i], alone.scratch(alone.qfrc_bias)[i]) << "env " << env << " dof " << i;
      for (int j = 0; j < m.nv; ++j) EXPECT_EQ(M[i * m.nv + j], M_want(i, j)) << "env " << env << " M(" << i << "," << j << ")";
    }
  }
  EXPECT_THROW(mass_matrix_of(m, batch, nenv), std::out_of_range);
  EXPECT_THROW(bias_forces_of(m, batch, -1), std::out_of_range);
}

// Kinetic energy from the body velocities equals 1/2 v^T M v with CRBA's M.
TEST(MassMatrix, KineticEnergyIsHalfVMV) {
  const Model m = testing::random_tree(99, 12);
  std::mt19937 rng(5);
  Data<double> d(m, 1);
  set_state(m, d, 0, testing::random_state(m, rng));
  forward_kinematics(m, d, 0);
  mass_matrix(m, d, 0);
  double T = 0, V = 0;
  energy(m, d, 0, T, V);
  const Eigen::VectorXd v = to_eigen(d.qvel.block(0), m.nv);
  EXPECT_NEAR(T, 0.5 * v.dot(dense_from_sparse(m, d.scratch(d.qM)) * v), 1e-12 * (1 + T));
}

// Power balance of the bias forces: bias = C(q, v) v + g(q) with v.(C v) = 1/2 v.Mdot.v (the
// skew-symmetry of Mdot - 2C) and v.g = dV/dt. Mdot and dV/dt come from central differences of
// M and V along the motion, so RNEA is checked against CRBA and the potential independently.
TEST(BiasForces, PowerBalanceByFiniteDifference) {
  const Model m = testing::random_tree(7, 10, /*with_free=*/true);
  std::mt19937 rng(11);
  Data<double> d(m, 1);
  const EnvState s = testing::random_state(m, rng);
  set_state(m, d, 0, s);
  forward_kinematics(m, d, 0);
  mass_matrix(m, d, 0);
  bias_forces(m, d, 0);
  const Eigen::MatrixXd M = dense_from_sparse(m, d.scratch(d.qM));
  const Eigen::VectorXd v = to_eigen(s.qvel.data(), m.nv);
  const double bias_power = v.dot(to_eigen(d.scratch(d.qfrc_bias), m.nv));
  // d/dt of the potential and of M along v, by central differences of a tiny exact motion step
  const double h = 1e-6;
  auto eval = [&](double t, Eigen::MatrixXd& Mt, double& Vt) {
    Model mm = m;
    mm.opt.timestep = t;
    Data<double> dd(mm, 1);
    EnvState st = s;
    set_state(mm, dd, 0, st);
    // zero acceleration: integrate positions only, by the engine's own integrator
    for (int i = 0; i < m.nv; ++i) dd.qacc.block(0)[i] = 0;
    integrate(mm, dd, 0);
    set_state(mm, dd, 0, {get_state(mm, dd, 0).qpos, s.qvel, s.ctrl, 0});
    forward_kinematics(mm, dd, 0);
    mass_matrix(mm, dd, 0);
    double Tt;
    energy(mm, dd, 0, Tt, Vt);
    Mt = dense_from_sparse(mm, dd.scratch(dd.qM));
  };
  Eigen::MatrixXd Mp, Mm;
  double Vp, Vm;
  eval(h, Mp, Vp);
  eval(-h, Mm, Vm);
  const double Mdot_term = 0.5 * v.dot((Mp - Mm) / (2 * h) * v);
  const double Vdot = (Vp - Vm) / (2 * h);
  // bias = C v + g(q): v.(C v) = 1/2 v.Mdot.v (skew-symmetry of Mdot - 2C), v.g = dV/dt
  EXPECT_NEAR(bias_power, Mdot_term + Vdot, 1e-6 * (1 + std::abs(bias_power)));
}

}  // namespace
}  // namespace safehands
