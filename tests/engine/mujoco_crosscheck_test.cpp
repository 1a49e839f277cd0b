// Cross-check against MuJoCo 2.2.2: the same model (written out as MJCF from our Model) must
// give the same mass matrix, bias forces and forward accelerations at random states, to 1e-9
// relative in double.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <memory>

#include "robots/mjcf_export.hpp"
#include "support/mujoco_helpers.hpp"
#include "support/test_helpers.hpp"
#include "support/test_models.hpp"

namespace safehands {
namespace {

using testing::compile_mjcf;
using testing::MjDeleter;

class MujocoCrossCheck : public ::testing::TestWithParam<unsigned> {};

TEST_P(MujocoCrossCheck, MassMatrixBiasAndAccelerationsAgree) {
  const unsigned seed = GetParam();
  const Model m = testing::random_tree(seed, 6 + seed % 10);
  auto mj = compile_mjcf(to_mjcf(m));
  ASSERT_TRUE(mj);
  ASSERT_EQ(mj->nv, m.nv);
  ASSERT_EQ(mj->nq, m.nq);
  std::unique_ptr<mjData, MjDeleter> md(mj_makeData(mj.get()));
  // DoF and qpos maps by joint name (MuJoCo numbers bodies depth-first)
  std::vector<int> dof_map(m.nv), qpos_map(m.nq);
  for (int j = 0; j < m.njnt; ++j) {
    const int mj_j = mj_name2id(mj.get(), mjOBJ_JOINT, m.jnt_name[j].c_str());
    ASSERT_GE(mj_j, 0) << m.jnt_name[j];
    for (int k = 0; k < joint_nv(m.jnt_type[j]); ++k) dof_map[m.jnt_dofadr[j] + k] = mj->jnt_dofadr[mj_j] + k;
    for (int k = 0; k < joint_nq(m.jnt_type[j]); ++k) qpos_map[m.jnt_qposadr[j] + k] = mj->jnt_qposadr[mj_j] + k;
  }
  std::mt19937 rng(seed + 100);
  std::uniform_real_distribution<double> u(-1, 1);
  Data<double> d(m, 1);
  for (int trial = 0; trial < 5; ++trial) {
    const EnvState s = testing::random_state(m, rng);
    set_state(m, d, 0, s);
    for (int i = 0; i < m.nq; ++i) md->qpos[qpos_map[i]] = s.qpos[i];
    for (int i = 0; i < m.nv; ++i) md->qvel[dof_map[i]] = s.qvel[i];
    std::vector<double> tau(m.nv);
    for (int i = 0; i < m.nv; ++i) md->qfrc_applied[dof_map[i]] = tau[i] = u(rng);
    mj_forward(mj.get(), md.get());

    forward_kinematics(m, d, 0);
    mass_matrix(m, d, 0);
    bias_forces(m, d, 0);
    const Eigen::MatrixXd M = testing::dense_from_sparse(m, d.scratch(d.qM));
    std::vector<double> mjM(m.nv * m.nv);
    mj_fullM(mj.get(), mjM.data(), md->qM);
    const double Mscale = M.cwiseAbs().maxCoeff();
    for (int i = 0; i < m.nv; ++i)
      for (int j = 0; j < m.nv; ++j)
        EXPECT_NEAR(M(i, j), mjM[dof_map[i] * m.nv + dof_map[j]], 1e-9 * Mscale) << "M(" << i << "," << j << ")";
    double bscale = 1e-300;
    for (int i = 0; i < m.nv; ++i) bscale = std::max(bscale, std::abs(md->qfrc_bias[i]));
    for (int i = 0; i < m.nv; ++i)
      EXPECT_NEAR(d.scratch(d.qfrc_bias)[i], md->qfrc_bias[dof_map[i]], 1e-9 * bscale) << "bias " << i;
    // forward accelerations through ABA and through CRBA + L^T D L
    std::vector<double> qacc(m.nv), rhs(m.nv), H(d.scratch(d.qM), d.scratch(d.qM) + m.nM);
    aba(m, d, 0, tau.data(), static_cast<const double*>(nullptr), qacc.data());
    for (int i = 0; i < m.nv; ++i) rhs[i] = tau[i] - d.scratch(d.qfrc_bias)[i];
    factor_ltdl(m, H.data());
    solve_ltdl(m, H.data(), rhs.data());
    double ascale = 1e-300;
    for (int i = 0; i < m.nv; ++i) ascale = std::max(ascale, std::abs(md->qacc[i]));
    for (int i = 0; i < m.nv; ++i) {
      EXPECT_NEAR(qacc[i], md->qacc[dof_map[i]], 1e-9 * ascale) << "aba qacc " << i;
      EXPECT_NEAR(rhs[i], md->qacc[dof_map[i]], 1e-9 * ascale) << "crba qacc " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, MujocoCrossCheck, ::testing::Range(1u, 21u));

}  // namespace
}  // namespace safehands
