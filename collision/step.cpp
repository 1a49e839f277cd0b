#include "collision/step.hpp"

#include <cmath>
#include <stdexcept>

#include "collision/collide.hpp"
#include "collision/constraint_solver.hpp"
#include "engine/algorithms.hpp"
#include "engine/parallel.hpp"

namespace safehands {

namespace {

template <class T>
void forward_block(const Model& m, const ContactModel& cm, Data<T>& d, ContactData& c, ConstraintWorkspace& ws,
                   int blk) {
  forward_kinematics(m, d, blk);
  collide(m, cm, d, c, ws, blk);
  bias_forces(m, d, blk);
  mass_matrix(m, d, blk);
  smooth_dynamics(m, d, blk);
  solve_constraints(m, cm, d, c, ws, blk);
}

template <class T>
void begin_step(const Model& m, const ContactModel& cm, Data<T>& d, ContactData& c) {
  if (c.nenv != d.nenv) throw std::invalid_argument("ContactData and Data have different env counts");
  c.ensure_workspaces(m, cm, engine_threads());
  d.reserve_scratch(engine_threads());
  std::fill(c.fault.begin(), c.fault.end(), 0);
}

}  // namespace

template <class T>
void check_faults(const Model& m, const Data<T>& d, ContactData& c, int blk) {
  constexpr int W = lane_width_v<T>;
  const T* qpos = d.qpos.block(blk);
  const T* qvel = d.qvel.block(blk);
  const double max_speed = m.opt.contact.max_speed;
  for (int lane = 0; lane < W; ++lane) {
    const int env = blk * W + lane;
    if (env >= c.nenv) break;
    bool bad = c.fault[env] != 0;
    for (int i = 0; i < m.nq && !bad; ++i) bad = !std::isfinite(double(lane_get(qpos[i], lane)));
    for (int i = 0; i < m.nv && !bad; ++i) bad = !(std::abs(double(lane_get(qvel[i], lane))) <= max_speed);
    if (bad) {
      c.fault[env] = 1;
      ++c.fault_count[env];
    }
  }
}

template <class T>
void step(const Model& m, const ContactModel& cm, Data<T>& d, ContactData& c) {
  begin_step(m, cm, d, c);
  parallel_for_blocks_with_thread(d.nblock, [&](int blk, int thread) {
    forward_block(m, cm, d, c, c.workspace[thread], blk);
    integrate(m, d, blk);
    check_faults(m, d, c, blk);
  });
}

template <class T>
void forward(const Model& m, const ContactModel& cm, Data<T>& d, ContactData& c) {
  begin_step(m, cm, d, c);
  parallel_for_blocks_with_thread(d.nblock, [&](int blk, int thread) {
    forward_block(m, cm, d, c, c.workspace[thread], blk);
  });
}

#define SAFEHANDS_INSTANTIATE(T)                                                  \
  template void step(const Model&, const ContactModel&, Data<T>&, ContactData&);    \
  template void forward(const Model&, const ContactModel&, Data<T>&, ContactData&); \
  template void check_faults(const Model&, const Data<T>&, ContactData&, int);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
