#include "collision/contact_data.hpp"

#include <algorithm>

namespace safehands {

ConstraintWorkspace::ConstraintWorkspace(const Model& m, const ContactModel& cm)
    : geom_pose(m.ngeom),
      geom_speed(m.ngeom, 0.0),
      points(cm.pairs.size() * kMaxPairPoints),
      point_pair(cm.pairs.size() * kMaxPairPoints, -1),
      depth_scratch(cm.pairs.size() * kMaxPairPoints, 0.0),
      J(cm.max_rows, m.nv),
      Y(cm.max_rows, m.nv),
      AR(cm.max_rows, cm.max_rows),
      b(cm.max_rows),
      lambda(cm.max_rows),
      lo(cm.max_rows),
      hi(cm.max_rows),
      phi(cm.max_rows),
      row_kind(cm.max_rows, 0),
      free_rows(cm.max_rows, 0),
      delta(cm.max_rows),
      lambda_saved(cm.max_rows),
      S(cm.max_rows, cm.max_rows),
      block_row(cm.max_rows, 0),
      row_leaf(2 * cm.max_rows, -1),
      row_source(cm.max_rows, -1),
      qpos(m.nq),
      qvel(m.nv),
      qacc(m.nv),
      vstar(m.nv),
      dv(m.nv),
      H(m.nM),
      inv_sqrt_D(m.nv),
      cdof(m.nv, 6) {}

ContactData::ContactData(const Model& m, const ContactModel& cm, int n)
    : nenv(n),
      capacity(cm.max_contacts),
      stats(n),
      dropped(n, 0),
      fault(n, 0),
      fault_count(n, 0),
      contact_(size_t(n) * 2 * cm.max_contacts),
      current_(n, 0),
      ncontact_(n, 0),
      nprevious_(n, 0),
      joint_impulse_(size_t(n) * cm.joint_rows.size(), 0.0),
      njoint_row_(static_cast<int>(cm.joint_rows.size())) {
  ensure_workspaces(m, cm, 1);
}

Contact* ContactData::begin_contacts(int env) {
  nprevious_[env] = ncontact_[env];
  current_[env] = 1 - current_[env];
  ncontact_[env] = 0;
  return slot(env, current_[env]);
}

long ContactData::total_faults() const {
  long n = 0;
  for (long c : fault_count) n += c;
  return n;
}

void ContactData::ensure_workspaces(const Model& m, const ContactModel& cm, int nthread) {
  while (static_cast<int>(workspace.size()) < nthread) workspace.emplace_back(m, cm);
}

void ContactData::reset_envs(std::span<const int> envs) {
  for (int e : envs) {
    ncontact_[e] = nprevious_[e] = 0;
    std::fill_n(joint_impulse_.data() + size_t(e) * njoint_row_, njoint_row_, 0.0);
    stats[e] = SolverStats{};
    dropped[e] = 0;
    fault[e] = 0;
  }
}

}  // namespace safehands
