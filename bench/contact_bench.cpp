// Contact-rich throughput: the capsule hand grasping a ball (bench/fixtures/capsule_grasp_scene.hpp,
// 3 to 10 active contacts), full steps for env and thread counts given as arguments, the
// collision and constraint stages alone, and MuJoCo 2.2.2's mj_step on the same scene exported
// with its contacts, timed just before and after each of our runs: ratio_vs_mujoco = ours per core / MuJoCo per
// core. Also the broad phase: our static pair list with sphere culling against FCL's dynamic
// AABB tree manager on the same geoms.
//   contact_bench --benchmark_format=json
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <fcl/fcl.h>
#include <random>

#include "bench/stage_timer.hpp"
#include "collision/collide.hpp"
#include "constraint/constraint_solver.hpp"
#include "constraint/step.hpp"
#include "engine/algorithms.hpp"
#include "engine/parallel.hpp"
#include "bench/fixtures/capsule_grasp_scene.hpp"
#ifdef SAFEHANDS_WITH_MUJOCO
#include <mujoco/mujoco.h>

#include "bench/side_by_side.hpp"
#include "robots/mujoco_model.hpp"
#endif

namespace safehands {
namespace {

const Model& scene() {
  static const Model m = capsule_grasp_scene();
  return m;
}
const ContactModel& contact_scene() {
  static const ContactModel cm(scene());
  return cm;
}

constexpr int kSettleSteps = 120;  // the fingers close on the ball first

// Closing targets with a per-env jitter, a ball offset, then the settle steps.
template <class T>
void prepare(const Model& m, const ContactModel& cm, Data<T>& d, ContactData& c) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1, 1);
  using S = lane_scalar_t<T>;
  for (int e = 0; e < d.nenv; ++e) {
    for (int a = 0; a < m.nu; ++a) d.ctrl.set(e, a, static_cast<S>(capsule_grasp_curl(a / 3, a % 3) + 0.05 * u(rng)));
    const int qa = m.jnt_qposadr[m.joint_id("ball_free")];
    d.qpos.set(e, qa, static_cast<S>(0.002 * u(rng)));
    d.qpos.set(e, qa + 1, static_cast<S>(0.002 * u(rng)));
  }
  for (int i = 0; i < kSettleSteps; ++i) step(m, cm, d, c);
}

double mean_contacts(const ContactData& c) {
  double n = 0;
  for (int e = 0; e < c.nenv; ++e) n += static_cast<double>(c.contacts(e).size());
  return n / c.nenv;
}

#ifdef SAFEHANDS_WITH_MUJOCO
mjModel* load_mujoco(char* err, int size) {
  std::string error;
  mjModel* mm = load_into_mujoco(scene(), {.contacts = true}, error);
  std::snprintf(err, size, "%s", error.c_str());
  return mm;
}

void mujoco_prepare(const mjModel* mm, mjData* md) {
  for (int a = 0; a < mm->nu; ++a) md->ctrl[a] = capsule_grasp_curl(a / 3, a % 3);
  for (int i = 0; i < kSettleSteps; ++i) mj_step(mm, md);
}

// MuJoCo's steps per second on one core over ~0.25 s and its mean contact count, from the scene
// loaded and settled once per process.
struct MujocoRate {
  double steps_per_s = 0, contacts = 0;
};
MujocoRate mujoco_rate() {
  static const bench::MujocoScene scene = [] {
    char err[1000] = "";
    return bench::make_mujoco_scene(load_mujoco(err, sizeof(err)), mujoco_prepare);
  }();
  MujocoRate r;
  if (!scene) return r;
  long calls = 0;
  double ncon = 0;
  r.steps_per_s = bench::calls_per_second([&] {
    mj_step(scene.model, scene.data);
    ncon += scene.data->ncon;
    ++calls;
  });
  r.contacts = ncon / static_cast<double>(calls);
  return r;
}

void BM_MujocoContactStep(benchmark::State& state) {
  char err[1000] = "";
  mjModel* mm = load_mujoco(err, sizeof(err));
  if (!mm) {
    state.SkipWithError(err);
    return;
  }
  mjData* md = mj_makeData(mm);
  mujoco_prepare(mm, md);
  double ncon = 0, nefc = 0;
  for (auto _ : state) {
    mj_step(mm, md);
    ncon += md->ncon;
    nefc += md->nefc;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["contacts"] = ncon / state.iterations();
  state.counters["rows"] = nefc / state.iterations();
  state.counters["nv"] = mm->nv;
  mj_deleteData(md);
  mj_deleteModel(mm);
}
BENCHMARK(BM_MujocoContactStep);
#endif

template <class T>
void BM_ContactStep(benchmark::State& state) {
  const Model& m = scene();
  const ContactModel& cm = contact_scene();
  const int nenv = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  Data<T> d(m, nenv);
  ContactData c(m, cm, nenv);
  const int saved = engine_threads();
  set_engine_threads(threads);
  prepare(m, cm, d, c);
  double contacts = 0, rows = 0, sweeps = 0, residual = 0;
#ifdef SAFEHANDS_WITH_MUJOCO
  const MujocoRate before = mujoco_rate();
#endif
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    step(m, cm, d, c);
    contacts += mean_contacts(c);
    rows += c.stats[0].rows;
    sweeps += c.stats[0].sweeps;
    residual += c.stats[0].residual;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  set_engine_threads(saved);
  state.SetItemsProcessed(state.iterations() * nenv);
  state.counters["threads"] = threads;
  state.counters["contacts"] = contacts / state.iterations();
  state.counters["rows_env0"] = rows / state.iterations();
  state.counters["sweeps_env0"] = sweeps / state.iterations();
  state.counters["residual_env0"] = residual / state.iterations();  // m/s, the solver's final row velocity error
  state.counters["faults"] = static_cast<double>(c.total_faults());
#ifdef SAFEHANDS_WITH_MUJOCO
  const MujocoRate after = mujoco_rate();
  const bench::SideBySide mujoco{before.steps_per_s, after.steps_per_s};
  const double ours_per_core = static_cast<double>(state.iterations()) * nenv / seconds / threads;
  state.counters["mujoco_steps_per_s"] = mujoco.rate();
  state.counters["mujoco_contacts"] = after.contacts;
  state.counters["ratio_vs_mujoco"] = ours_per_core / mujoco.rate();
#endif
}

// One stage, timed inside the block pipeline on one thread (bench/stage_timer.hpp; items =
// env-steps): 0 kinematics, 1 collision, 2 smooth dynamics, 3 constraint solve. The state is
// not integrated, so every iteration solves the same contacts.
template <class T, int kStage>
void BM_ContactStage(benchmark::State& state) {
  const Model& m = scene();
  const ContactModel& cm = contact_scene();
  const int nenv = static_cast<int>(state.range(0));
  Data<T> d(m, nenv);
  ContactData c(m, cm, nenv);
  const int saved = engine_threads();
  set_engine_threads(1);
  prepare(m, cm, d, c);
  enable_flush_to_zero();
  ConstraintWorkspace& ws = c.workspace[0];
  bench::StageTimer timer(kStage);
  for (auto _ : state) {
    for (int b = 0; b < d.nblock; ++b) {
      timer.start();
      forward_kinematics(m, d, b);
      timer.lap(0);
      collide(m, cm, d, c, ws, b);
      timer.lap(1);
      bias_forces(m, d, b);
      mass_matrix(m, d, b);
      smooth_dynamics(m, d, b);
      timer.lap(2);
      solve_constraints(m, cm, d, c, ws, b);
      timer.lap(3);
    }
    benchmark::ClobberMemory();
    state.SetIterationTime(timer.take_seconds());
  }
  set_engine_threads(saved);
  state.SetItemsProcessed(state.iterations() * nenv);
  state.counters["contacts"] = mean_contacts(c);
}

// Broad phase alone, per env: ours (static candidate pairs, bounding spheres) vs FCL's
// DynamicAABBTreeCollisionManager (update the objects' poses, then its self-collide query with
// a callback that only counts the pairs it proposes).
void BM_Broadphase(benchmark::State& state) {
  const Model& m = scene();
  const ContactModel& cm = contact_scene();
  const bool use_fcl = state.range(0) == 1;
  Data<double> d(m, 1);
  ContactData c(m, cm, 1);
  prepare(m, cm, d, c);
  forward_kinematics(m, d, 0);
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  for (int g = 0; g < m.ngeom; ++g) objects.push_back(std::make_unique<fcl::CollisionObjectd>(cm.geom_shape[g]));
  for (auto& o : objects) manager.registerObject(o.get());
  manager.setup();
  long candidates = 0;
  for (auto _ : state) {
    for (int g = 0; g < m.ngeom; ++g) {
      const int b = m.geom_body[g];
      Eigen::Matrix3d R;
      for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = d.xmat.block(0)[9 * b + i];
      const Eigen::Vector3d p(d.xpos.block(0)[3 * b], d.xpos.block(0)[3 * b + 1], d.xpos.block(0)[3 * b + 2]);
      const Eigen::Vector3d gp = p + R * Eigen::Vector3d(m.geom_pos[g][0], m.geom_pos[g][1], m.geom_pos[g][2]);
      if (use_fcl) {
        objects[g]->setTransform(R * cm.geom_local_rot[g], gp);
        objects[g]->computeAABB();
      } else {
        c.workspace[0].geom_pose[g] = {gp, R * cm.geom_local_rot[g]};
      }
    }
    if (use_fcl) {
      manager.update();
      struct Count {
        long n = 0;
      } count;
      manager.collide(&count, [](fcl::CollisionObjectd*, fcl::CollisionObjectd*, void* data) {
        ++static_cast<Count*>(data)->n;
        return false;
      });
      candidates += count.n;
    } else {
      for (const GeomPair& p : cm.pairs) {
        const GeomPose &a = c.workspace[0].geom_pose[p.geom[0]], &b = c.workspace[0].geom_pose[p.geom[1]];
        candidates += (b.pos - a.pos).norm() - cm.geom_rbound[p.geom[0]] - cm.geom_rbound[p.geom[1]] < 0.002;
      }
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["candidates"] = static_cast<double>(candidates) / state.iterations();
  state.SetLabel(use_fcl ? "fcl_dynamic_aabb_tree (all geom pairs, no filter)" : "static_pairs_sphere_cull");
}
BENCHMARK(BM_Broadphase)->Arg(0)->Arg(1);

void step_args(benchmark::internal::Benchmark* b) {
  for (int nenv : {1, 64, 1024})
    for (int threads : {1, 2}) b->Args({nenv, threads});
  b->UseRealTime();
}

BENCHMARK(BM_ContactStep<PackF>)->Apply(step_args)->Name("BM_ContactStep/simd_float");
BENCHMARK(BM_ContactStep<double>)->Args({64, 1})->UseRealTime()->Name("BM_ContactStep/scalar_double");
BENCHMARK(BM_ContactStage<PackF, 0>)->Arg(256)->UseManualTime()->Name("BM_ContactStage/kinematics");
BENCHMARK(BM_ContactStage<PackF, 1>)->Arg(256)->UseManualTime()->Name("BM_ContactStage/collision");
BENCHMARK(BM_ContactStage<PackF, 2>)->Arg(256)->UseManualTime()->Name("BM_ContactStage/smooth_dynamics");
BENCHMARK(BM_ContactStage<PackF, 3>)->Arg(256)->UseManualTime()->Name("BM_ContactStage/constraint_solve");

}  // namespace
}  // namespace safehands

BENCHMARK_MAIN();
