// Data-parallel training over MPI ranks, run by CTest as `mpirun -np 2 mpi_tests`: the ranks
// stay bit-identical for every learner, two ranks of N envs train as one process of 2 N envs
// up to the reductions' rounding, a checkpoint holds every rank and resumes bit for bit, and a
// rank that drifts is named.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "rl/checkpoint.hpp"
#include "rl/mpi_communicator.hpp"
#include "rl/trainer.hpp"
#include "tests/rl/point_masses.hpp"
#include "tests/support/training_fingerprint.hpp"

namespace safehands::rl {
namespace {

namespace fs = std::filesystem;

MpiCommunicator* g_comm = nullptr;
const Communicator& comm() { return *g_comm; }

TrainConfig config_for(const std::string& algorithm) {
  TrainConfig c;
  c.algorithm = algorithm_from_name(algorithm);
  c.rollout = 7;  // episodes of 20 steps straddle rollouts
  c.network.hidden = 16;
  c.network.blocks = 2;
  c.cost_limit = 3;
  c.seed = 5;
  return c;
}

// Rank 0's vector on every rank.
std::vector<double> rank0s(const std::vector<double>& v) {
  std::vector<std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(v.data()),
                                  reinterpret_cast<const std::uint8_t*>(v.data() + v.size()));
  comm().broadcast(bytes, 0);
  std::vector<double> out(bytes.size() / sizeof(double));
  std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

const char* kAlgorithms[] = {"happo", "mappo_l", "macpo", "macpao"};

TEST(DataParallel, RanksStayBitIdenticalForEveryAlgorithm) {
  ASSERT_EQ(comm().size(), 2);
  for (const char* algo : kAlgorithms) {
    testing::PointMasses env(6);
    Trainer t(env, config_for(algo), comm());
    std::vector<IterationStats> stats;
    for (int i = 0; i < 6; ++i) {
      stats.push_back(t.iterate());
      EXPECT_NO_THROW(t.check_ranks_agree()) << algo << ", iteration " << i;
    }
    const std::vector<double> mine = testing::fingerprint(t, stats);
    EXPECT_EQ(mine, rank0s(mine)) << algo << ": rank " << comm().rank() << " differs from rank 0";
    // and the ranks saw different data: their action noise is keyed by the global env index
    EXPECT_GT(stats.back().episodes, 6) << "both ranks' episodes are counted";
  }
}

// Two ranks of N envs are one process of 2 N envs: the same envs, the same noise (keyed by the
// global env index), the same batch; only the order of the sums differs (each rank sums its
// half, then the halves are added, and the GEMMs see batches of N instead of 2 N columns), so
// the runs agree to float rounding, which the updates carry forward. The first-order learners
// stay within 1e-3 relative (or 1e-5 absolute) in every statistic over 6 iterations, with
// parameters within 1e-5; MACPO's ten conjugate-gradient steps on a Fisher matrix of condition
// ~1e4 amplify the rounding about a hundredfold: 1e-2 relative or 1e-3 absolute, parameters
// within 1e-3.
TEST(DataParallel, TwoRanksOfNEqualOneProcessOf2N) {
  for (const char* algo : kAlgorithms) {
    const int n = 6, iterations = 6;
    testing::PointMasses env(n);
    Trainer ranked(env, config_for(algo), comm());
    std::vector<IterationStats> ranked_stats;
    for (int i = 0; i < iterations; ++i) ranked_stats.push_back(ranked.iterate());
    if (comm().rank() != 0) continue;
    testing::PointMasses env2(2 * n);
    Trainer alone(env2, config_for(algo));
    std::vector<IterationStats> alone_stats;
    for (int i = 0; i < iterations; ++i) alone_stats.push_back(alone.iterate());
    for (int i = 0; i < iterations; ++i) {
      const IterationStats &a = ranked_stats[i], &b = alone_stats[i];
      EXPECT_EQ(a.episodes, b.episodes) << algo;
      EXPECT_EQ(a.env_steps, b.env_steps) << algo;
      const bool cg = std::string(algo) == "macpo";
      const double rel = cg ? 1e-2 : 1e-3, abs = cg ? 1e-3 : 1e-5;
      auto near = [&](double x, double y, const char* what) {
        EXPECT_LE(std::abs(x - y), std::max(abs, rel * std::abs(y))) << algo << " iteration " << i << ": " << what;
      };
      near(a.ep_ret, b.ep_ret, "return");
      for (int k = 0; k < 2; ++k) {
        near(a.ep_cost[k], b.ep_cost[k], "cost");
        near(a.lambda[k], b.lambda[k], "lambda");
        near(a.agent[k].policy_loss, b.agent[k].policy_loss, "policy loss");
        near(a.agent[k].value_loss, b.agent[k].value_loss, "value loss");
        near(a.agent[k].entropy, b.agent[k].entropy, "entropy");
      }
    }
    double worst = 0;
    for (int k = 0; k < 2; ++k) {
      const auto pa = ranked.agents[k].actor.parameters(), pb = alone.agents[k].actor.parameters();
      for (size_t j = 0; j < pa.size(); ++j) worst = std::max(worst, double((pa[j] - pb[j]).cwiseAbs().maxCoeff()));
    }
    EXPECT_LT(worst, std::string(algo) == "macpo" ? 1e-3 : 1e-5) << algo << ": largest actor parameter difference";
    std::printf("%s: largest actor parameter difference after %d iterations %.2g\n", algo, iterations, worst);
  }
}

TEST(DataParallel, ACheckpointHoldsEveryRankAndResumesBitExactly) {
  const fs::path dir = fs::temp_directory_path() / "safehands_mpi_test";
  const std::string path = (dir / "ranks.ckpt").string();
  if (comm().rank() == 0) fs::create_directories(dir);
  for (const char* algo : {"mappo_l", "macpo"}) {
    testing::PointMasses env_a(6);
    Trainer straight(env_a, config_for(algo), comm());
    std::vector<IterationStats> all;
    for (int i = 0; i < 6; ++i) all.push_back(straight.iterate());
    const std::vector<double> expected = testing::fingerprint(straight, {all.begin() + 3, all.end()});
    {
      testing::PointMasses env_b(6);
      Trainer first(env_b, config_for(algo), comm());
      for (int i = 0; i < 3; ++i) first.iterate();
      write_checkpoint(path, first, "point_masses");
    }
    std::vector<std::uint8_t> written;  // a broadcast from rank 0: the file is on disk after it
    comm().broadcast(written, 0);
    const Checkpoint ckpt = read_checkpoint(path);
    EXPECT_EQ(ckpt.ranks(), 2);
    testing::PointMasses env_c(6);
    Trainer resumed(env_c, config_for(algo), comm());
    restore_trainer(ckpt, path, resumed, "point_masses");
    std::vector<IterationStats> rest;
    for (int i = 0; i < 3; ++i) rest.push_back(resumed.iterate());
    EXPECT_EQ(testing::fingerprint(resumed, rest), expected) << algo << " on rank " << comm().rank();
    // one process cannot continue a run of two ranks
    testing::PointMasses env_d(6);
    Trainer alone(env_d, config_for(algo));
    try {
      restore_trainer(ckpt, path, alone, "point_masses");
      ADD_FAILURE() << "a 2-rank checkpoint was restored into one process";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("2 rank(s), this one has 1 (resume it with mpirun -np 2)"), std::string::npos)
          << e.what();
    }
    std::vector<std::uint8_t> done;  // nobody reads the file any more
    comm().broadcast(done, 0);
  }
  if (comm().rank() == 0) fs::remove_all(dir);
}

// The agents every rank starts from are rank 0's, even where a rank would draw others (here:
// another seed on rank 1).
TEST(DataParallel, EveryRankStartsFromRankZerosAgents) {
  TrainConfig c = config_for("mappo_l");
  if (comm().rank() == 1) c.seed = 99;
  testing::PointMasses env(6);
  Trainer t(env, c, comm());
  EXPECT_NO_THROW(t.check_ranks_agree());
}

TEST(DataParallel, ARankThatDriftsIsNamed) {
  testing::PointMasses env(6);
  Trainer t(env, config_for("happo"), comm());
  t.iterate();
  if (comm().rank() == 1) t.agents[0].actor.parameters()[0][0] += 1e-6f;
  try {
    t.check_ranks_agree();
    ADD_FAILURE() << "a drifted rank went unnoticed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("rank(s) 1 differs from rank 0's"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace safehands::rl

// MPI around GoogleTest; only rank 0 prints, every rank's failures count in the exit code.
int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  auto comm = std::make_unique<safehands::rl::MpiCommunicator>();
  safehands::rl::g_comm = comm.get();
  if (comm->rank() != 0) delete testing::UnitTest::GetInstance()->listeners().Release(
      testing::UnitTest::GetInstance()->listeners().default_result_printer());
  int failed = RUN_ALL_TESTS();
  double any = failed != 0 ? 1 : 0;
  comm->sum(&any, 1);
  if (comm->rank() != 0 && failed) std::fprintf(stderr, "rank %d: %d test(s) failed\n", comm->rank(), failed);
  return any > 0 ? 1 : 0;
}
