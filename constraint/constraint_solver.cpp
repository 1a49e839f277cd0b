#include "constraint/constraint_solver.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "constraint/friction_disc.hpp"
#include "engine/algorithms.hpp"

namespace safehands {

using Eigen::Vector3d;

namespace {

// Adds sign * (u_a . velocity of world point p on `body`) to row a, for the first `axes` columns
// u_a of `frame`, over the DoFs that move the body (one walk up the tree for all the rows).
// cdof holds each DoF's motion axis at the world origin (w, v), so the point's velocity along u
// is u . v + (p x u) . w.
void add_point_rows(const Model& m, const ContactModel& cm, const ConstraintWorkspace& ws, int body,
                    const Vector3d& p, const Eigen::Matrix3d& frame, int axes, double sign, double* const* rows) {
  const int leaf = cm.body_last_dof[body];
  if (leaf < 0) return;
  Vector3d pxu[3];
  for (int a = 0; a < axes; ++a) pxu[a] = p.cross(frame.col(a));
  for (int k = leaf; k >= 0; k = m.dof_parent[k]) {
    const double* s = ws.cdof.data() + 6 * k;
    for (int a = 0; a < axes; ++a) {
      const Vector3d u = frame.col(a);
      rows[a][k] += sign * (pxu[a].x() * s[0] + pxu[a].y() * s[1] + pxu[a].z() * s[2] + u.x() * s[3] + u.y() * s[4] +
                            u.z() * s[5]);
    }
  }
}

// Projects the friction pair of a contact onto the disc |t| <= mu n.
void project_cone(double mu, double n, double& t1, double& t2) {
  const double limit = mu * std::max(n, 0.0);
  const double len = norm2(t1, t2);
  if (len > limit) {
    const double s = len > 0 ? limit / len : 0.0;
    t1 *= s;
    t2 *= s;
  }
}

struct Impedance {
  double h, d, b, k, push_velocity, sigma;
  explicit Impedance(const Model& m) {
    const ContactOptions& o = m.opt.contact;
    h = m.opt.timestep;
    d = o.impedance;
    const double tc = std::max(o.timeconst, 2 * h);  // stiffness floor: tc >= 2h (MuJoCo refsafe)
    b = 2 / (d * tc);
    k = 1 / (d * d * tc * tc * o.dampratio * o.dampratio);
    push_velocity = o.push_velocity;
    sigma = o.friction_regularization;
  }
  // Regularizer R_ii / A_ii and reference velocity of a unilateral row at distance phi with
  // current row velocity jv.
  void unilateral(double phi, double jv, double& r_over_a, double& v_ref) const {
    r_over_a = (1 - d) / d;
    v_ref = phi < 0 ? std::min((1 - h * b) * jv - h * k * d * phi, push_velocity) : -phi / h;
  }
};

// The rows of one env are built into ws (J, kinds, bounds, distances phi) in two groups, as
// MuJoCo instantiates contacts apart from limits and friction loss: the contacts' rows first,
// then the joint rows.

// Appends the contacts' rows after row n; returns the new count.
int build_contact_rows(const Model& m, const ContactModel& cm, ConstraintWorkspace& ws, std::span<const Contact> con,
                       int n) {
  double* phi = ws.phi.data();
  const double h = m.opt.timestep;
  for (int i = 0; i < static_cast<int>(con.size()); ++i) {
    const Contact& c = con[i];
    const bool frictionless = c.friction == 0;
    const int axes = frictionless ? 1 : 3;
    // J rows n .. n + axes - 1: the relative velocity along the frame's axes (normal first)
    double* rows[3];
    for (int a = 0; a < axes; ++a) {
      rows[a] = ws.J.row(n + a).data();
      std::fill_n(rows[a], m.nv, 0.0);
    }
    add_point_rows(m, cm, ws, c.body[1], c.pos, c.frame, axes, 1.0, rows);
    add_point_rows(m, cm, ws, c.body[0], c.pos, c.frame, axes, -1.0, rows);
    if (c.dist > m.opt.contact.margin_min) {
      // a speculative contact (found within the speed-scaled margin) gets rows only if the free
      // motion v* closes its gap within two steps, as for the joint rows below: the margin is a
      // bound over the geoms' fastest points, the normal velocity J_n v* is the pair's own
      const double closing = -ws.J.row(n).dot(ws.vstar);
      if (c.dist >= m.opt.contact.margin_min + 2 * h * std::max(closing, 0.0)) continue;  // its rows are reused
    }
    for (int a = 0; a < axes; ++a, ++n) {
      ws.row_leaf[2 * n] = cm.body_last_dof[c.body[1]];
      ws.row_leaf[2 * n + 1] = cm.body_last_dof[c.body[0]];
      ws.row_kind[n] = frictionless ? kRowFrictionless : a == 0 ? kRowNormal : kRowFriction;
      ws.row_source[n] = i;
      ws.lo[n] = 0;  // the bounds of a frictionless normal; the others use the cone
      ws.hi[n] = INFINITY;
      phi[n] = c.dist;
    }
  }
  return n;
}

// Appends the joint rows (limits and coupling bands near their bounds, friction loss always)
// after row n; returns the new count.
int build_joint_rows(const Model& m, const ContactModel& cm, ConstraintWorkspace& ws, int n) {
  double* phi = ws.phi.data();
  const double h = m.opt.timestep;
  const double margin = m.opt.contact.limit_margin;
  for (int r = 0; r < static_cast<int>(cm.joint_rows.size()); ++r) {
    const JointRow& jr = cm.joint_rows[r];
    int dof[2];
    double coef[2];
    joint_row_jacobian(m, jr, dof, coef);
    double dist = 0, norm = 1;
    const bool box = jr.kind == JointRow::kFrictionLoss;
    switch (jr.kind) {
      case JointRow::kLimitLower:
      case JointRow::kLimitUpper: {
        const int j = jr.index;
        const double q = ws.qpos[m.jnt_qposadr[j]];
        dist = jr.kind == JointRow::kLimitLower ? q - m.jnt_range[j][0] : m.jnt_range[j][1] - q;
        break;
      }
      case JointRow::kBandLower:
      case JointRow::kBandUpper: {
        const int c = jr.index;
        const double a = m.coupling_follower_coef[c], bl = m.coupling_leader_coef[c];
        const double band = a * ws.qpos[m.jnt_qposadr[m.dof_jnt[dof[0]]]] + bl * ws.qpos[m.jnt_qposadr[m.dof_jnt[dof[1]]]];
        dist = jr.kind == JointRow::kBandLower ? band - m.coupling_lower[c] : m.coupling_upper[c] - band;
        norm = norm2(a, bl);
        break;
      }
      case JointRow::kFrictionLoss: break;
    }
    if (!box) {
      // a one-sided row is active near its bound or when the free motion would reach it
      double jv = coef[0] * ws.vstar[dof[0]];
      if (dof[1] >= 0) jv += coef[1] * ws.vstar[dof[1]];
      if (dist >= margin * norm + 2 * h * std::max(-jv, 0.0)) continue;
    }
    double* row = ws.J.row(n).data();
    std::fill_n(row, m.nv, 0.0);
    row[dof[0]] += coef[0];
    if (dof[1] >= 0) row[dof[1]] += coef[1];
    ws.row_leaf[2 * n] = dof[0];
    ws.row_leaf[2 * n + 1] = dof[1];
    ws.row_kind[n] = box ? kRowBox : kRowUnilateral;
    ws.row_source[n] = r;
    ws.lo[n] = box ? -h * m.dof_friction[jr.index] : 0.0;
    ws.hi[n] = box ? h * m.dof_friction[jr.index] : INFINITY;
    phi[n] = dist;
    ++n;
  }
  return n;
}

// Y = D^-1/2 L^-T J' for rows r .. r + G - 1, which share their leaf DoFs (a contact's normal and
// friction rows): one walk up their chains for all G rows (the leaves-first half of solve_ltdl).
template <int G>
void solve_rows_leaves_first(const Model& m, ConstraintWorkspace& ws, int r) {
  const double* H = ws.H.data();
  double* y[G];
  for (int g = 0; g < G; ++g) {
    y[g] = ws.Y.row(r + g).data();
    std::copy_n(ws.J.row(r + g).data(), m.nv, y[g]);
  }
  // the rows are non-zero only on the ancestor chains of their two leaf DoFs; walk their union
  // leaves first (descending DoF index, as solve_ltdl does over all DoFs)
  int a = ws.row_leaf[2 * r], b = ws.row_leaf[2 * r + 1];
  while (a >= 0 || b >= 0) {
    const int i = std::max(a, b);
    if (a == i) a = m.dof_parent[a];
    if (b == i) b = m.dof_parent[b];
    const double* row = H + m.dof_Madr[i];
    int k = 1;
    for (int j = m.dof_parent[i]; j >= 0; j = m.dof_parent[j], ++k)
      for (int g = 0; g < G; ++g) y[g][j] -= row[k] * y[g][i];
    for (int g = 0; g < G; ++g) y[g][i] *= ws.inv_sqrt_D[i];
  }
}

// Y row by row (a contact's three rows in one walk), then A + R = Y Y' + R.
void build_delassus(const Model& m, ConstraintWorkspace& ws, int n) {
  const double* H = ws.H.data();
  for (int i = 0; i < m.nv; ++i) ws.inv_sqrt_D[i] = 1 / std::sqrt(H[m.dof_Madr[i]]);
  for (int r = 0; r < n;) {
    if (ws.row_kind[r] == kRowNormal) {
      solve_rows_leaves_first<3>(m, ws, r);
      r += 3;
    } else {
      solve_rows_leaves_first<1>(m, ws, r);
      r += 1;
    }
  }
  ws.AR.topLeftCorner(n, n).noalias() = ws.Y.topRows(n) * ws.Y.topRows(n).transpose();
}

// The previous step's contact with c's pair and feature, or null. Contacts are listed in pair
// order, so `p` only moves forward over a step's rows.
const Contact* previous_match(const Contact& c, std::span<const Contact> prev, size_t& p) {
  while (p < prev.size() && prev[p].pair < c.pair) ++p;
  for (size_t q = p; q < prev.size() && prev[q].pair == c.pair; ++q)
    if (prev[q].feature == c.feature) return &prev[q];
  return nullptr;
}

// Starting impulses: the previous step's, matched by (pair, feature) for contacts and by row for
// joint rows, re-expressed in the new frames and projected onto the bounds.
void warm_start(ConstraintWorkspace& ws, int n, std::span<const Contact> con, std::span<const Contact> prev,
                std::span<const double> joint_impulse) {
  size_t p = 0;
  for (int r = 0; r < n; ++r) {
    double& x = ws.lambda[r];
    x = 0;
    if (ws.row_kind[r] == kRowNormal) {
      ws.lambda[r + 1] = ws.lambda[r + 2] = 0;
      const Contact& c = con[ws.row_source[r]];
      if (const Contact* old = previous_match(c, prev, p)) {
        const Vector3d local = c.frame.transpose() * (old->frame * old->impulse);
        ws.lambda[r] = std::max(local[0], 0.0);
        ws.lambda[r + 1] = local[1];
        ws.lambda[r + 2] = local[2];
        project_cone(c.friction, ws.lambda[r], ws.lambda[r + 1], ws.lambda[r + 2]);
      }
      r += 2;  // the friction rows were set with their normal
      continue;
    }
    if (ws.row_kind[r] == kRowFrictionless) {
      const Contact& c = con[ws.row_source[r]];
      if (const Contact* old = previous_match(c, prev, p)) x = std::max(c.frame.col(0).dot(old->frame * old->impulse), 0.0);
      continue;
    }
    if (ws.row_kind[r] == kRowUnilateral || ws.row_kind[r] == kRowBox)
      x = std::clamp(joint_impulse[ws.row_source[r]], ws.lo[r], ws.hi[r]);
  }
}

double dual_cost(const ConstraintWorkspace& ws, int n) {
  double f = 0;
  for (int r = 0; r < n; ++r) f += ws.lambda[r] * (0.5 * ws.AR.col(r).head(n).dot(ws.lambda.head(n)) + ws.b[r]);
  return f;
}

// ws.residual = b + (A+R) lambda, the dual gradient at the current impulses (each row's velocity
// error), computed exactly.
void update_residual(ConstraintWorkspace& ws, int n) {
  auto res = ws.residual.head(n);
  res = ws.b.head(n);
  res.noalias() += ws.AR.topLeftCorner(n, n) * ws.lambda.head(n);
}

// Projected Gauss-Seidel; records sweeps used and the last sweep's cost decrease.
// `cost` is the dual cost at the starting impulses; returns the cost at the end.
// The residual b + (A+R) lambda is kept as a vector: a row's update reads its entry and adds its
// column times the change (an AXPY, no reduction on the critical path between consecutive rows,
// which a dot product per row would be), and it is recomputed exactly every 8 sweeps.
double pgs(const Model& m, std::span<const Contact> con, ConstraintWorkspace& ws, int n, double cost, SolverStats& st) {
  const ContactOptions& o = m.opt.contact;
  auto res = ws.residual.head(n);
  for (int r = 0; r < n; ++r) ws.inv_diag[r] = 1 / ws.AR(r, r);
  auto spread = [&](int r, double delta) {
    if (delta != 0) res.noalias() += ws.AR.col(r).head(n) * delta;
  };
  // one row towards its unconstrained minimum; returns the cost change
  auto relax = [&](int r, double lo, double hi) {
    const double rr = res[r];
    const double old = ws.lambda[r];
    const double x = std::clamp(old - rr * ws.inv_diag[r], lo, hi);
    const double delta = x - old;
    ws.lambda[r] = x;
    spread(r, delta);
    return delta * rr + 0.5 * ws.AR(r, r) * delta * delta;
  };
  // a contact's friction pair minimized exactly over the disc |t| <= limit (friction_disc.hpp)
  auto relax_friction = [&](int r, double limit) {
    const double a11 = ws.AR(r, r), a12 = ws.AR(r, r + 1), a22 = ws.AR(r + 1, r + 1);
    const double t1 = ws.lambda[r], t2 = ws.lambda[r + 1];
    const double res1 = res[r], res2 = res[r + 1];
    const double r01 = res1 - a11 * t1 - a12 * t2, r02 = res2 - a12 * t1 - a22 * t2;  // at t = 0
    const FrictionPair x = minimize_on_disc(a11, a12, a22, r01, r02, limit);
    const double d1 = x.t1 - t1, d2 = x.t2 - t2;
    ws.lambda[r] = x.t1;
    ws.lambda[r + 1] = x.t2;
    spread(r, d1);
    spread(r + 1, d2);
    return d1 * res1 + d2 * res2 + 0.5 * (a11 * d1 * d1 + 2 * a12 * d1 * d2 + a22 * d2 * d2);
  };
  st.sweeps = 0;
  st.improvement = 0;
  int nblock = 0;
  for (int r = 0; r < n; r += ws.row_kind[r] == kRowNormal ? 3 : 1) ws.block_row[nblock++] = r;
  for (int sweep = 0; sweep < o.solver_iterations; ++sweep) {
    double change = 0;
    // alternate the sweep direction so that no row is always first (order bias, PGS asymmetry);
    // a contact's three rows form a block: normal then its friction pair
    const bool forward = sweep % 2 == 0;
    if (sweep % 8 == 0) update_residual(ws, n);  // exact again now and then: the rounding does not build up
    for (int k = 0; k < nblock; ++k) {
      const int r = ws.block_row[forward ? k : nblock - 1 - k];
      if (ws.row_kind[r] != kRowNormal) {
        change += relax(r, ws.lo[r], ws.hi[r]);
        continue;
      }
      change += relax(r, 0.0, INFINITY);
      change += relax_friction(r + 1, con[ws.row_source[r]].friction * ws.lambda[r]);
    }
    st.sweeps = sweep + 1;
    st.improvement = -change;
    cost += change;
    if (-change <= o.solver_tolerance * std::abs(cost)) break;
  }
  return cost;
}

// Active-set refinement after PGS (a projected Newton step): rows strictly inside their bounds
// are solved exactly with the others held at their PGS values, (A+R)_FF x_F = -(b_F + (A+R)_FC x_C).
// Accepted only if the result is feasible and lowers the dual cost. PGS converges slowly on the
// redundant rows of flat contacts (a box has 4 normals for 3 DoFs); this step removes the
// remaining error in one solve, so resting stacks do not jitter. When accepted, ws.residual is
// brought up to the refined impulses.
bool refine_active_set(std::span<const Contact> con, ConstraintWorkspace& ws, int n, double cost_before) {
  int nf = 0;
  for (int r = 0; r < n; ++r) {
    bool free = false;
    switch (ws.row_kind[r]) {
      case kRowNormal: free = ws.lambda[r] > 0; break;
      case kRowFriction: {
        // a sliding contact (friction on the cone) ties its friction to its normal impulse, which
        // this linear step cannot represent: leave such solves to PGS alone
        const int normal = ws.row_kind[r - 1] == kRowNormal ? r - 1 : r - 2;
        const double limit = con[ws.row_source[normal]].friction * ws.lambda[normal];
        if (ws.lambda[normal] > 0 && norm2(ws.lambda[normal + 1], ws.lambda[normal + 2]) >= limit * (1 - 1e-9))
          return false;
        free = ws.lambda[normal] > 0;
        break;
      }
      default: free = ws.lambda[r] > ws.lo[r] && ws.lambda[r] < ws.hi[r];
    }
    if (free) ws.free_rows[nf++] = r;
  }
  if (nf == 0) return false;
  // Newton step on the free rows: (A+R)_FF delta = -residual_F
  for (int i = 0; i < nf; ++i) {
    const int r = ws.free_rows[i];
    ws.delta[i] = -(ws.b[r] + ws.AR.col(r).head(n).dot(ws.lambda.head(n)));
    for (int j = 0; j <= i; ++j) ws.S(i, j) = ws.AR(r, ws.free_rows[j]);
  }
  Eigen::Ref<Eigen::MatrixXd> S = ws.S.topLeftCorner(nf, nf);
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(S);  // factors S in place: no allocation
  if (llt.info() != Eigen::Success) return false;
  llt.solveInPlace(ws.delta.head(nf));
  // feasibility of the refined impulses, then accept only if the dual cost drops
  for (int i = 0; i < nf; ++i) ws.lambda_saved[i] = ws.lambda[ws.free_rows[i]];
  for (int i = 0; i < nf; ++i) ws.lambda[ws.free_rows[i]] += ws.delta[i];
  bool feasible = true;
  for (int r = 0; r < n && feasible; ++r) {
    if (ws.row_kind[r] == kRowNormal) {
      const double limit = con[ws.row_source[r]].friction * ws.lambda[r];
      feasible = ws.lambda[r] >= 0 && norm2(ws.lambda[r + 1], ws.lambda[r + 2]) <= limit * (1 + 1e-12);
      r += 2;
    } else {
      feasible = ws.lambda[r] >= ws.lo[r] && ws.lambda[r] <= ws.hi[r];
    }
  }
  if (feasible && dual_cost(ws, n) <= cost_before) {
    update_residual(ws, n);
    return true;
  }
  for (int i = 0; i < nf; ++i) ws.lambda[ws.free_rows[i]] = ws.lambda_saved[i];
  return false;
}

// How far the final impulses are from the problem's optimality conditions, as the largest
// velocity error of any row (m/s): D_i |lambda_i - P(lambda_i - g_i / D_i)| with g = b + (A + R)
// lambda the dual gradient in ws.residual (a row's velocity error), D its diagonal and P the
// projection onto the row's bounds (a contact's friction pair onto its disc |t| <= mu lambda_n).
// Zero exactly at the solution; PGS stops at a cost tolerance, so this says what that leaves.
double optimality_residual(std::span<const Contact> con, const ConstraintWorkspace& ws, int n) {
  double worst = 0;
  auto row_error = [&](int r, double projected) { return ws.AR(r, r) * std::abs(ws.lambda[r] - projected); };
  for (int r = 0; r < n; ++r) {
    const double step = ws.lambda[r] - ws.residual[r] / ws.AR(r, r);
    if (ws.row_kind[r] != kRowNormal) {
      worst = std::max(worst, row_error(r, std::clamp(step, ws.lo[r], ws.hi[r])));
      continue;
    }
    worst = std::max(worst, row_error(r, std::max(step, 0.0)));
    double t1 = ws.lambda[r + 1] - ws.residual[r + 1] / ws.AR(r + 1, r + 1);
    double t2 = ws.lambda[r + 2] - ws.residual[r + 2] / ws.AR(r + 2, r + 2);
    project_cone(con[ws.row_source[r]].friction, ws.lambda[r], t1, t2);
    worst = std::max({worst, row_error(r + 1, t1), row_error(r + 2, t2)});
    r += 2;
  }
  return worst;
}

// One env: rows, Delassus, references, warm start, PGS, and the velocity change in ws.dv.
// load_factor() fills ws.H, only called when there are rows. Returns false if there were none.
template <class LoadFactor>
bool solve_env(const Model& m, const ContactModel& cm, ConstraintWorkspace& ws, std::span<Contact> con,
               std::span<const Contact> prev, std::span<double> joint_impulse, SolverStats& st,
               const LoadFactor& load_factor) {
  const double h = m.opt.timestep;
  ws.vstar = ws.qvel + h * ws.qacc;
  int n = build_contact_rows(m, cm, ws, con, 0);
  n = build_joint_rows(m, cm, ws, n);
  const double* phi = ws.phi.data();
  st.rows = n;
  if (n == 0) {
    std::fill(joint_impulse.begin(), joint_impulse.end(), 0.0);
    st.sweeps = 0;
    st.improvement = 0;
    st.residual = 0;
    return false;
  }
  load_factor();
  build_delassus(m, ws, n);

  // references and regularizers (class comment of constraint_solver.hpp)
  const Impedance imp(m);
  for (int r = 0; r < n; ++r) {
    const double a = ws.AR(r, r);
    const double jv = ws.J.row(r).dot(ws.qvel);
    double r_over_a = imp.sigma, v_ref = 0;
    if (ws.row_kind[r] == kRowNormal || ws.row_kind[r] == kRowFrictionless || ws.row_kind[r] == kRowUnilateral)
      imp.unilateral(phi[r], jv, r_over_a, v_ref);
    ws.AR(r, r) = a * (1 + r_over_a);
    ws.b[r] = ws.J.row(r).dot(ws.vstar) - v_ref;
  }

  warm_start(ws, n, con, prev, joint_impulse);
  double cost = dual_cost(ws, n);
  if (cost > 0) {  // a worse start than no impulse at all
    ws.lambda.head(n).setZero();
    cost = 0;
  }
  cost = pgs(m, con, ws, n, cost, st);
  if (st.sweeps > 1) refine_active_set(con, ws, n, cost);
  st.residual = optimality_residual(con, ws, n);

  // v+ = v* + M-hat^-1 J' lambda
  ws.dv.noalias() = ws.J.topRows(n).transpose() * ws.lambda.head(n);
  solve_ltdl(m, ws.H.data(), ws.dv.data());
  std::fill(joint_impulse.begin(), joint_impulse.end(), 0.0);  // rows not active this step carry none
  for (int r = 0; r < n; ++r) {
    if (ws.row_kind[r] == kRowNormal) {
      con[ws.row_source[r]].impulse = ws.lambda.segment<3>(r);
      r += 2;
    } else if (ws.row_kind[r] == kRowFrictionless) {
      con[ws.row_source[r]].impulse = Vector3d(ws.lambda[r], 0, 0);
    } else {
      joint_impulse[ws.row_source[r]] = ws.lambda[r];
    }
  }
  return true;
}

}  // namespace

void joint_row_jacobian(const Model& m, const JointRow& jr, int dof[2], double coef[2]) {
  dof[1] = -1, coef[1] = 0;
  switch (jr.kind) {
    case JointRow::kLimitLower:
    case JointRow::kLimitUpper:
      dof[0] = m.jnt_dofadr[jr.index];
      coef[0] = jr.kind == JointRow::kLimitLower ? 1.0 : -1.0;
      break;
    case JointRow::kBandLower:
    case JointRow::kBandUpper: {
      const int c = jr.index;
      const double s = jr.kind == JointRow::kBandLower ? 1.0 : -1.0;
      dof[0] = m.coupling_follower_dof[c], coef[0] = s * m.coupling_follower_coef[c];
      dof[1] = m.coupling_leader_dof[c], coef[1] = s * m.coupling_leader_coef[c];
      break;
    }
    case JointRow::kFrictionLoss: dof[0] = jr.index, coef[0] = 1.0; break;
  }
}

void add_joint_row_forces(const Model& m, const ContactModel& cm, const ContactData& c, int env, double* qfrc) {
  const std::span<const double> impulse = c.joint_impulse(env);
  for (size_t r = 0; r < cm.joint_rows.size(); ++r) {
    if (impulse[r] == 0) continue;
    int dof[2];
    double coef[2];
    joint_row_jacobian(m, cm.joint_rows[r], dof, coef);
    for (int k = 0; k < 2; ++k)
      if (dof[k] >= 0) qfrc[dof[k]] += coef[k] * impulse[r] / m.opt.timestep;
  }
}

template <class T>
void solve_constraints(const Model& m, const ContactModel& cm, Data<T>& d, ContactData& c, ConstraintWorkspace& ws,
                       int blk) {
  constexpr int W = lane_width_v<T>;
  const T* qpos = d.qpos.block(blk);
  const T* qvel = d.qvel.block(blk);
  const T* H = d.scratch(d.qH);
  const T* cdof = d.scratch(d.cdof);
  T* qacc = d.qacc.block(blk);
  const double h = m.opt.timestep;
  for (int lane = 0; lane < W; ++lane) {
    const int env = blk * W + lane;
    if (env >= c.nenv) break;
    for (int i = 0; i < m.nq; ++i) ws.qpos[i] = double(lane_get(qpos[i], lane));
    for (int i = 0; i < m.nv; ++i) ws.qvel[i] = double(lane_get(qvel[i], lane));
    for (int i = 0; i < m.nv; ++i) ws.qacc[i] = double(lane_get(qacc[i], lane));
    if (c.fault[env] || !ws.qvel.allFinite() || !ws.qacc.allFinite()) {
      c.fault[env] = 1;  // nothing to solve for a broken env; the fault check reports it
      c.set_ncontact(env, 0);
      continue;
    }
    // the DoF axes are only needed by contact rows, the factor only when there are rows at all
    if (!c.contacts(env).empty())
      for (int i = 0; i < 6 * m.nv; ++i) ws.cdof.data()[i] = double(lane_get(cdof[i], lane));
    auto load_factor = [&] {
      for (int i = 0; i < m.nM; ++i) ws.H[i] = double(lane_get(H[i], lane));
    };
    if (!solve_env(m, cm, ws, c.contacts(env), c.previous_contacts(env), c.joint_impulse(env), c.stats[env],
                   load_factor))
      continue;
    if (!ws.dv.allFinite()) {
      c.fault[env] = 1;
      continue;
    }
    for (int i = 0; i < m.nv; ++i)
      lane_set(qacc[i], lane, lane_scalar_t<T>(ws.qacc[i] + ws.dv[i] / h));
  }
}

#define SAFEHANDS_INSTANTIATE(T)                                                                 \
  template void solve_constraints(const Model&, const ContactModel&, Data<T>&, ContactData&, \
                                  ConstraintWorkspace&, int);
SAFEHANDS_FOR_EACH_LANE_TYPE(SAFEHANDS_INSTANTIATE)
#undef SAFEHANDS_INSTANTIATE

}  // namespace safehands
