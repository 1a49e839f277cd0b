// The replay recorder reads the env's own buffers: every recorded frame is the env's body poses at
// that step (to the quantisation: 0.05 mm, 3e-5 in a quaternion component), rewards and costs
// are the env's, episodes are laid out one after another, and the page holds the recording.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "tasks/vec_env.hpp"
#include "tools/replay.hpp"

namespace safehands::tools {
namespace {

TEST(Replay, RecordsTheEnvsStatesStepByStep) {
  EnvConfig c;
  c.num_envs = 2;
  auto recorded = make_env(Task::kHandOver, c), twin = make_env(Task::kHandOver, c);
  auto policy = [](const VecEnv& env, std::vector<float>& a) {
    for (size_t i = 0; i < a.size(); ++i) a[i] = std::sin(0.1 * double(i) + env.episode_step[0]);
  };
  const Replay r = record_replay(*recorded, policy);
  ASSERT_EQ(r.episodes.size(), 2u);
  EXPECT_EQ(r.episodes[0].start, 0);
  EXPECT_EQ(r.episodes[1].start, r.episodes[0].length);
  EXPECT_EQ(r.frames, r.episodes[0].length + r.episodes[1].length);
  EXPECT_EQ(int(r.contact_offset.size()), r.frames + 1);
  // the twin steps alongside: frame k of env e is the twin's state before step k + 1
  const Model& m = twin->scene().model;
  twin->reset_all();
  std::vector<float> a(size_t(2) * 2 * twin->act_dim());
  double worst_pos = 0, worst_quat = 0;
  for (int k = 0; k < r.episodes[0].length; ++k) {
    for (int e = 0; e < 2; ++e) {
      if (k >= r.episodes[e].length) continue;
      const int frame = r.episodes[e].start + k;
      for (int b = 0; b < m.nbody; ++b) {
        for (int i = 0; i < 3; ++i)
          worst_pos = std::max(worst_pos, std::abs(r.positions[(size_t(frame) * m.nbody + b) * 3 + i] * 1e-4 -
                                                   double(twin->physics().xpos.get(e, 3 * b + i))));
        Eigen::Matrix3d R;
        for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = twin->physics().xmat.get(e, 9 * b + i);
        Eigen::Quaterniond q(R);
        if (q.w() < 0) q.coeffs() = -q.coeffs();
        const std::int16_t* rq = &r.quaternions[(size_t(frame) * m.nbody + b) * 4];
        const double wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
        for (int i = 0; i < 4; ++i) worst_quat = std::max(worst_quat, std::abs(rq[i] / 32767.0 - wxyz[i]));
      }
    }
    policy(*twin, a);
    twin->step(a);
    for (int e = 0; e < 2; ++e) {
      if (k >= r.episodes[e].length) continue;
      EXPECT_EQ(r.episodes[e].reward[k], twin->reward[e]) << "step " << k;
      EXPECT_EQ(r.episodes[e].cost[1][k], twin->cost[2 * e + 1]);
    }
  }
  EXPECT_LE(worst_pos, 0.5e-4 + 1e-9) << "positions to 0.1 mm";
  EXPECT_LE(worst_quat, 0.5 / 32767 + 1e-6) << "quaternions to 1/32767";
  const std::string page = replay_html(m, r);
  EXPECT_NE(page.find("\"frames\":" + std::to_string(r.frames)), std::string::npos);
  EXPECT_EQ(page.find("/*REPLAY_DATA*/"), std::string::npos) << "every marker filled";
  EXPECT_NE(page.find("three.js r111"), std::string::npos) << "three.js and its notice inlined";
}

}  // namespace
}  // namespace safehands::tools
