#include "engine/data.hpp"

#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>

namespace safehands {

namespace {
void check_env(int env, int nenv) {
  if (env < 0 || env >= nenv)
    throw std::out_of_range("env " + std::to_string(env) + " out of range [0, " +
                            std::to_string(nenv) + ")");
}

// Reference state of one lane; `env` may be a padding lane.
template <class T>
void reset_lane(const Model& m, Data<T>& d, int env) {
  using S = lane_scalar_t<T>;
  for (int i = 0; i < m.nq; ++i) d.qpos.set(env, i, static_cast<S>(m.qpos0[i]));
  for (int i = 0; i < m.nv; ++i) {
    d.qvel.set(env, i, S(0));
    d.qfrc_applied.set(env, i, S(0));
    d.qacc.set(env, i, S(0));
  }
  for (int u = 0; u < m.nu; ++u) {
    const double q0 = m.qpos0[m.jnt_qposadr[m.actuator_jnt[u]]];
    const auto& r = m.actuator_ctrlrange[u];
    d.ctrl.set(env, u, static_cast<S>(std::clamp(q0, r[0], r[1])));
    d.actuator_force.set(env, u, S(0));
  }
  for (int i = 0; i < m.nbody * 6; ++i) d.xfrc_applied.set(env, i, S(0));
  d.time.set(env, 0, S(0));
}
}  // namespace

template <class T>
Data<T>::Data(const Model& m, int nenv_) : nenv(nenv_) {
  if (nenv <= 0)
    throw std::invalid_argument("Data: nenv must be positive, got " + std::to_string(nenv));
  nblock = (nenv + W - 1) / W;
  qpos.resize(nblock, m.nq);
  qvel.resize(nblock, m.nv);
  ctrl.resize(nblock, m.nu);
  qfrc_applied.resize(nblock, m.nv);
  xfrc_applied.resize(nblock, m.nbody * 6);
  time.resize(nblock, 1);
  xpos.resize(nblock, m.nbody * 3);
  xmat.resize(nblock, m.nbody * 9);
  cvel.resize(nblock, m.nbody * 6);
  qacc.resize(nblock, m.nv);
  actuator_force.resize(nblock, m.nu);
  // work arrays: sized per field here, slots added by reserve_scratch
  xipos.resize(0, m.nbody * 3);
  qfrc_bias.resize(0, m.nv);
  qM.resize(0, m.nM);
  actuator_implicit.resize(0, m.nu);
  cinert.resize(0, m.nbody * 10);
  cdof.resize(0, m.nv * 6);
  jnt_sincos.resize(0, m.njnt * 2);
  qfrc_actuator.resize(0, m.nv);
  qfrc_smooth.resize(0, m.nv);
  qH.resize(0, m.nM);
  crb.resize(0, m.nbody * 10);
  cacc.resize(0, m.nbody * 6);
  cfrc.resize(0, m.nbody * 6);
  aba_IA.resize(0, m.nbody * 21);
  aba_U.resize(0, m.nv * 6);
  aba_D.resize(0, m.nv);
  aba_u.resize(0, m.nv);
  reserve_scratch(std::max(1, omp_get_max_threads()));
  // every lane, padding included, starts at the reference state
  for (int lane = 0; lane < nblock * W; ++lane) reset_lane(m, *this, lane);
}

template <class T>
void Data<T>::reserve_scratch(int threads) {
  if (threads <= nscratch) return;
  // A 64 KB gap between threads' slots: the hardware prefetchers streaming to the end of one
  // thread's slot pull in the start of the next thread's, which that thread is writing, and the
  // lines bounce between the cores. Measured (engine_bench, 1024 envs, 2 threads): adjacent
  // slots 1.3x the 1-thread rate, 4 KB apart 1.6x, 16 KB 1.8x, 64 KB no further change in time
  // but the steadiest runs. The gaps are never touched by a kernel.
  constexpr int kGap = static_cast<int>((65536 + sizeof(T) - 1) / sizeof(T));
  for (LaneArray<T>* f : scratch_fields()) f->resize(threads, f->count(), kGap);
  nscratch = threads;
}

template <class T>
T* Data<T>::scratch(LaneArray<T>& field) const {
  const int slot = omp_get_thread_num();
  if (slot >= nscratch) {
    std::fprintf(stderr, "safehands: an engine kernel ran on OpenMP thread %d, but Data has scratch for %d threads "
                         "(call Data::reserve_scratch before running kernels on more threads)\n",
                 slot, nscratch);
    std::abort();
  }
  return field.block(slot);
}

template <class T>
size_t Data<T>::bytes_per_env() const {
  size_t values = 0;
  for (const LaneArray<T>* f : persistent_fields()) values += static_cast<size_t>(f->count());
  return values * sizeof(Scalar);
}

template <class T>
size_t Data<T>::scratch_bytes_per_thread() const {
  size_t values = 0;
  for (const LaneArray<T>* f : scratch_fields()) values += static_cast<size_t>(f->count());
  return values * sizeof(T);
}

template <class T>
std::vector<const LaneArray<T>*> Data<T>::persistent_fields() const {
  return {&qpos, &qvel, &ctrl, &qfrc_applied, &xfrc_applied, &time,
          &xpos, &xmat, &cvel, &qacc, &actuator_force};
}

template <class T>
std::vector<const LaneArray<T>*> Data<T>::scratch_fields() const {
  return {&xipos,         &cinert,      &cdof, &jnt_sincos, &qfrc_bias,         &qM,  &qfrc_actuator,
          &qfrc_smooth,   &qH,          &actuator_implicit,  &crb, &cacc, &cfrc, &aba_IA,
          &aba_U,         &aba_D,       &aba_u};
}

namespace {
template <class T>
std::vector<LaneArray<T>*> mutable_fields(const std::vector<const LaneArray<T>*>& fields) {
  std::vector<LaneArray<T>*> out;
  for (const LaneArray<T>* f : fields) out.push_back(const_cast<LaneArray<T>*>(f));
  return out;
}
}  // namespace

template <class T>
std::vector<LaneArray<T>*> Data<T>::persistent_fields() {
  return mutable_fields(std::as_const(*this).persistent_fields());
}

template <class T>
std::vector<LaneArray<T>*> Data<T>::scratch_fields() {
  return mutable_fields(std::as_const(*this).scratch_fields());
}

template <class T>
void save_data(ArchiveWriter& out, const Data<T>& d) {
  out.value<std::int32_t>(d.nenv);
  for (const LaneArray<T>* f : d.persistent_fields()) {
    out.value<std::int32_t>(f->count());
    out.array(f->raw().data(), f->raw().size());
  }
}

template <class T>
void load_data(ArchiveReader& in, Data<T>& d) {
  const auto nenv = in.value<std::int32_t>("physics env count");
  if (nenv != d.nenv)
    in.fail("physics snapshot of " + std::to_string(nenv) + " envs, this run has " + std::to_string(d.nenv));
  for (LaneArray<T>* f : d.persistent_fields()) {
    if (in.value<std::int32_t>("physics field size") != f->count()) in.fail("physics snapshot of another model");
    in.array(f->raw().data(), f->raw().size(), "physics field");
  }
}

template <class T>
EnvState get_state(const Model& m, const Data<T>& d, int env) {
  check_env(env, d.nenv);
  EnvState s;
  for (int i = 0; i < m.nq; ++i) s.qpos.push_back(d.qpos.get(env, i));
  for (int i = 0; i < m.nv; ++i) s.qvel.push_back(d.qvel.get(env, i));
  for (int i = 0; i < m.nu; ++i) s.ctrl.push_back(d.ctrl.get(env, i));
  s.time = d.time.get(env, 0);
  return s;
}

template <class T>
void set_state(const Model& m, Data<T>& d, int env, const EnvState& s) {
  check_env(env, d.nenv);
  if (static_cast<int>(s.qpos.size()) != m.nq || static_cast<int>(s.qvel.size()) != m.nv ||
      static_cast<int>(s.ctrl.size()) != m.nu)
    throw std::invalid_argument("set_state: expected qpos[" + std::to_string(m.nq) + "], qvel[" +
                                std::to_string(m.nv) + "], ctrl[" + std::to_string(m.nu) + "]");
  using S = lane_scalar_t<T>;
  for (int i = 0; i < m.nq; ++i) d.qpos.set(env, i, static_cast<S>(s.qpos[i]));
  for (int i = 0; i < m.nv; ++i) d.qvel.set(env, i, static_cast<S>(s.qvel[i]));
  for (int i = 0; i < m.nu; ++i) d.ctrl.set(env, i, static_cast<S>(s.ctrl[i]));
  d.time.set(env, 0, static_cast<S>(s.time));
}

template <class T>
void reset_envs(const Model& m, Data<T>& d, std::span<const int> envs) {
  for (int env : envs) check_env(env, d.nenv);
  for (int env : envs) reset_lane(m, d, env);
}

#define SAFEHANDS_INSTANTIATE(T)                                          \
  template struct Data<T>;                                                \
  template EnvState get_state(const Model&, const Data<T>&, int);         \
  template void set_state(const Model&, Data<T>&, int, const EnvState&);  \
  template void reset_envs(const Model&, Data<T>&, std::span<const int>); \
  template void save_data(ArchiveWriter&, const Data<T>&);                \
  template void load_data(ArchiveReader&, Data<T>&);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
