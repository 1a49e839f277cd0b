#include "collision/contact_data.hpp"

#include <algorithm>
#include <string>

#include "engine/lanes.hpp"

namespace safehands {

ConstraintWorkspace::ConstraintWorkspace(const Model& m, const ContactModel& cm)
    : geom_pose(static_cast<size_t>(kMaxLaneWidth) * m.ngeom),
      geom_speed(static_cast<size_t>(kMaxLaneWidth) * m.ngeom, 0.0),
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
      residual(cm.max_rows),
      inv_diag(cm.max_rows),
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

namespace {
// Contact holds Eigen members, so it is written field by field rather than as raw bytes.
void save_contact(ArchiveWriter& out, const Contact& c) {
  for (int v : {c.pair, c.feature, c.geom[0], c.geom[1], c.body[0], c.body[1], c.tag[0], c.tag[1]})
    out.value<std::int32_t>(v);
  out.raw(c.pos.data(), sizeof(double) * 3);
  out.raw(c.frame.data(), sizeof(double) * 9);
  out.value(c.dist);
  out.value(c.friction);
  out.raw(c.impulse.data(), sizeof(double) * 3);
}

void load_contact(ArchiveReader& in, Contact& c) {
  for (int* v : {&c.pair, &c.feature, &c.geom[0], &c.geom[1], &c.body[0], &c.body[1], &c.tag[0], &c.tag[1]})
    *v = in.value<std::int32_t>("contact");
  in.raw(c.pos.data(), sizeof(double) * 3, "contact");
  in.raw(c.frame.data(), sizeof(double) * 9, "contact");
  c.dist = in.value<double>("contact");
  c.friction = in.value<double>("contact");
  in.raw(c.impulse.data(), sizeof(double) * 3, "contact");
}
}  // namespace

void ContactData::save(ArchiveWriter& out) const {
  out.value<std::int32_t>(nenv);
  out.value<std::int32_t>(capacity);
  out.value<std::int32_t>(njoint_row_);
  out.vector(current_);
  out.vector(ncontact_);
  out.vector(nprevious_);
  for (int e = 0; e < nenv; ++e) {
    for (int s = 0; s < 2; ++s) {
      const int count = s == current_[e] ? ncontact_[e] : nprevious_[e];
      for (int i = 0; i < count; ++i) save_contact(out, slot(e, s)[i]);
    }
  }
  out.vector(joint_impulse_);
  for (const SolverStats& s : stats) {
    out.value<std::int32_t>(s.rows);
    out.value<std::int32_t>(s.sweeps);
    out.value(s.improvement);
  }
  out.vector(dropped);
  out.vector(fault);
  out.vector(fault_count);
}

void ContactData::load(ArchiveReader& in) {
  const int n = in.value<std::int32_t>("contact env count"), cap = in.value<std::int32_t>("contact capacity"),
            rows = in.value<std::int32_t>("joint rows");
  if (n != nenv || cap != capacity || rows != njoint_row_)
    in.fail("contact snapshot of " + std::to_string(n) + " envs, capacity " + std::to_string(cap) + ", " +
            std::to_string(rows) + " joint rows; this run has " + std::to_string(nenv) + ", " +
            std::to_string(capacity) + ", " + std::to_string(njoint_row_));
  in.vector(current_, "contact list index");
  in.vector(ncontact_, "contact counts");
  in.vector(nprevious_, "previous contact counts");
  for (int e = 0; e < nenv; ++e) {
    if (current_[e] < 0 || current_[e] > 1 || ncontact_[e] < 0 || ncontact_[e] > capacity || nprevious_[e] < 0 ||
        nprevious_[e] > capacity)
      in.fail("contact snapshot: bad counts for env " + std::to_string(e));
    for (int s = 0; s < 2; ++s) {
      const int count = s == current_[e] ? ncontact_[e] : nprevious_[e];
      for (int i = 0; i < count; ++i) load_contact(in, slot(e, s)[i]);
    }
  }
  in.vector(joint_impulse_, "joint impulses");
  for (SolverStats& s : stats) {
    s.rows = in.value<std::int32_t>("solver stats");
    s.sweeps = in.value<std::int32_t>("solver stats");
    s.improvement = in.value<double>("solver stats");
  }
  in.vector(dropped, "dropped contacts");
  in.vector(fault, "fault flags");
  in.vector(fault_count, "fault counts");
}

long ContactData::total_faults() const {
  long n = 0;
  for (long c : fault_count) n += c;
  return n;
}

size_t ContactData::bytes_per_env() const {
  // both contact lists, the joint impulses, and an entry of each per-env array
  return 2 * size_t(capacity) * sizeof(Contact) + size_t(njoint_row_) * sizeof(double) + sizeof(current_[0]) +
         sizeof(ncontact_[0]) + sizeof(nprevious_[0]) + sizeof(stats[0]) + sizeof(dropped[0]) + sizeof(fault[0]) +
         sizeof(fault_count[0]);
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
