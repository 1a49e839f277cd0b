#include "constraint/step.hpp"

#include <cmath>
#include <stdexcept>

#include "collision/collide.hpp"
#include "constraint/constraint_solver.hpp"
#include "engine/algorithms.hpp"

namespace safehands {

namespace {

// The contact stages' model and state; both null for the smooth step.
struct Contacts {
  const ContactModel* model = nullptr;
  ContactData* data = nullptr;
};

// The stages of one block, in order. A later stage reads the work arrays an earlier one left in
// this thread's scratch (engine/algorithms.hpp), so they run back to back on one thread.
template <class T>
void step_block(const Model& m, Data<T>& d, const Contacts& c, int blk, int thread, bool integrate_state) {
  ConstraintWorkspace* ws = c.model ? &c.data->workspace[thread] : nullptr;
  forward_kinematics(m, d, blk);
  if (c.model) collide(m, *c.model, d, *c.data, *ws, blk);
  bias_forces(m, d, blk);
  mass_matrix(m, d, blk);
  smooth_dynamics(m, d, blk);
  if (c.model) solve_constraints(m, *c.model, d, *c.data, *ws, blk);
  if (!integrate_state) return;
  integrate(m, d, blk);
  if (c.model) check_faults(m, d, *c.data, blk);
}

template <class T>
void run(const Model& m, Data<T>& d, const Contacts& c, bool integrate_state) {
  d.reserve_scratch(engine_threads());
  if (!c.model) {
    // smooth blocks cost the same: a static partition
    parallel_for_blocks(d.nblock, [&](int blk) { step_block(m, d, c, blk, 0, integrate_state); });
    return;
  }
  if (c.data->nenv != d.nenv) throw std::invalid_argument("ContactData and Data have different env counts");
  c.data->ensure_workspaces(m, *c.model, engine_threads());
  std::fill(c.data->fault.begin(), c.data->fault.end(), 0);
  // contact counts differ between envs: blocks handed out dynamically
  parallel_for_blocks_with_thread(d.nblock, [&](int blk, int thread) { step_block(m, d, c, blk, thread, integrate_state); });
}

}  // namespace

template <class T>
void check_faults(const Model& m, const Data<T>& d, ContactData& c, int blk) {
  constexpr int W = lane_width_v<T>;
  const T* qpos = d.qpos.block(blk);
  const T* qvel = d.qvel.block(blk);
  const T* xpos = d.xpos.block(blk);
  const double max_speed = m.opt.contact.max_speed;
  const double r2 = m.opt.contact.workspace_radius * m.opt.contact.workspace_radius;
  for (int lane = 0; lane < W; ++lane) {
    const int env = blk * W + lane;
    if (env >= c.nenv) break;
    bool bad = c.fault[env] != 0;
    for (int i = 0; i < m.nq && !bad; ++i) bad = !std::isfinite(double(lane_get(qpos[i], lane)));
    for (int i = 0; i < m.nv && !bad; ++i) bad = !(std::abs(double(lane_get(qvel[i], lane))) <= max_speed);
    for (int b = 1; b < m.nbody && !bad; ++b) {
      double p2 = 0;
      for (int k = 0; k < 3; ++k) p2 += std::pow(double(lane_get(xpos[3 * b + k], lane)), 2);
      bad = !(p2 <= r2);
    }
    if (bad) {
      c.fault[env] = 1;
      ++c.fault_count[env];
    }
  }
}

template <class T>
void step(const Model& m, const ContactModel& cm, Data<T>& d, ContactData& c) {
  run(m, d, Contacts{&cm, &c}, true);
}
template <class T>
void forward(const Model& m, const ContactModel& cm, Data<T>& d, ContactData& c) {
  run(m, d, Contacts{&cm, &c}, false);
}
template <class T>
void step(const Model& m, Data<T>& d) {
  run(m, d, Contacts{}, true);
}
template <class T>
void forward(const Model& m, Data<T>& d) {
  run(m, d, Contacts{}, false);
}

#define SAFEHANDS_INSTANTIATE(T)                                                    \
  template void step(const Model&, const ContactModel&, Data<T>&, ContactData&);    \
  template void forward(const Model&, const ContactModel&, Data<T>&, ContactData&); \
  template void step(const Model&, Data<T>&);                                       \
  template void forward(const Model&, Data<T>&);                                    \
  template void check_faults(const Model&, const Data<T>&, ContactData&, int);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
