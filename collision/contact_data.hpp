// ContactData: the per-env mutable state of the collision and constraint stages, for nenv envs,
// allocated once (contacts have a fixed capacity per env). Per env it holds this step's contacts
// with the impulses the solver applied, the previous step's contacts (the warm start), the
// impulses of the joint rows (limits, bands, friction loss), solver statistics and fault flags.
// Also the per-thread scratch of the two stages, so that a step does not allocate.
#pragma once

#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "collision/contact_model.hpp"
#include "common/archive.hpp"
#include "collision/narrowphase.hpp"

namespace safehands {

struct Contact {
  int pair = -1;          // index into ContactModel::pairs
  int feature = 0;        // point id within the pair (warm-start identity)
  int geom[2] = {-1, -1};
  int body[2] = {0, 0};
  int tag[2] = {-1, -1};  // ContactModel::geom_tag of each geom
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();    // world, midway between the surfaces
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();  // columns: normal (geom 0 -> 1), tangents
  double dist = 0;        // signed distance, m (negative: penetration)
  double friction = 0;
  Eigen::Vector3d impulse = Eigen::Vector3d::Zero();  // on geom 1 in frame coordinates, N s

  // Force on geom[1]'s body over the step, world coordinates (geom[0]'s body feels the opposite).
  Eigen::Vector3d force(double timestep) const { return frame * impulse / timestep; }
  bool involves_tag(int t) const { return t >= 0 && (tag[0] == t || tag[1] == t); }
  // The surfaces touch: they overlap, or the solver pushed them apart in this step (a speculative
  // contact that closed). A speculative contact that stays apart does not touch.
  bool touching() const { return dist <= 0 || impulse[0] > 0; }
};

struct SolverStats {
  int rows = 0;            // constraint rows of the last solve
  int sweeps = 0;          // Gauss-Seidel sweeps it took
  double improvement = 0;  // dual cost decrease of the last sweep, J
  // the final impulses' largest row velocity error, m/s (constraint_solver.cpp); a diagnostic,
  // not in snapshots (0 after a load until the next solve)
  double residual = 0;
};

// Per-thread scratch of the collision and constraint stages (sizes fixed by the models).
struct ConstraintWorkspace {
  ConstraintWorkspace(const Model& m, const ContactModel& cm);
  // collision
  // geom poses and speed bounds (of any point of the geom) of every env of a block, computed
  // for the block's lanes at once: env lane l of the block at [l * ngeom, (l + 1) * ngeom)
  std::vector<GeomPose> geom_pose;     // [kMaxLaneWidth x ngeom]
  std::vector<double> geom_speed;      // [kMaxLaneWidth x ngeom]
  std::vector<ContactPoint> points;    // [npair x kMaxPairPoints]
  std::vector<int> point_pair;         // [npair x kMaxPairPoints]
  std::vector<double> depth_scratch;   // [npair x kMaxPairPoints]
  // constraint solve, rows x nv dense
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J, Y;
  Eigen::MatrixXd AR;                  // [max_rows x max_rows] J M^-1 J^T + R
  Eigen::VectorXd b, lambda, lo, hi, phi;  // [max_rows]
  Eigen::VectorXd residual, inv_diag;  // [max_rows] b + (A+R) lambda kept by the sweeps, 1 / (A+R)_ii
  std::vector<int> row_kind;           // [max_rows] RowKind
  std::vector<int> free_rows;          // [max_rows] rows of the active-set refinement
  Eigen::VectorXd delta, lambda_saved; // [max_rows]
  Eigen::MatrixXd S;                   // [max_rows x max_rows] its Cholesky factor
  std::vector<int> block_row;          // [max_rows] first row of each solver block
  std::vector<int> row_leaf;           // [max_rows x 2] deepest DoFs a row's Jacobian can touch
  std::vector<int> row_source;         // [max_rows] contact or ContactModel::joint_rows index
  Eigen::VectorXd qpos;                // [nq] of one env
  Eigen::VectorXd qvel, qacc, vstar, dv;  // [nv] of one env
  Eigen::VectorXd H;                   // [nM] factored M-hat of one env
  Eigen::VectorXd inv_sqrt_D;          // [nv] its D^-1/2
  Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> cdof;  // [nv x 6]
};

class ContactData {
 public:
  ContactData(const Model& m, const ContactModel& cm, int nenv);

  int nenv = 0;
  int capacity = 0;  // contacts per env

  std::span<const Contact> contacts(int env) const { return {slot(env, current_[env]), size_t(ncontact_[env])}; }
  std::span<Contact> contacts(int env) { return {slot(env, current_[env]), size_t(ncontact_[env])}; }
  std::span<const Contact> previous_contacts(int env) const {
    return {slot(env, 1 - current_[env]), size_t(nprevious_[env])};
  }
  // Starts a new contact list for env (the current one becomes the warm start) and returns it.
  Contact* begin_contacts(int env);
  void set_ncontact(int env, int n) { ncontact_[env] = n; }

  std::span<double> joint_impulse(int env) { return {joint_impulse_.data() + size_t(env) * njoint_row_, size_t(njoint_row_)}; }
  std::span<const double> joint_impulse(int env) const {
    return {joint_impulse_.data() + size_t(env) * njoint_row_, size_t(njoint_row_)};
  }

  std::vector<SolverStats> stats;       // [nenv]
  std::vector<int> dropped;             // [nenv] contacts dropped this step for lack of capacity
  std::vector<char> fault;              // [nenv] 1 if the env went bad (NaN, runaway speed) this step
  std::vector<long> fault_count;        // [nenv] steps flagged so far
  long total_faults() const;
  // Bytes that grow with the env count, per env: both contact lists, joint impulses, statistics
  // and fault records (the per-thread workspaces do not grow with it).
  size_t bytes_per_env() const;

  // Per-thread scratch; step() grows it to the engine's thread count before its parallel loop.
  std::vector<ConstraintWorkspace> workspace;
  void ensure_workspaces(const Model& m, const ContactModel& cm, int nthread);

  // Clears contacts, warm start and joint impulses of the listed envs (after a reset).
  void reset_envs(std::span<const int> envs);

  // A bit-exact snapshot of every env's contact lists (the warm start), joint impulses, solver
  // statistics and fault counters, for checkpoints; load throws std::runtime_error on a
  // snapshot of another size. The per-thread scratch is not state and is not saved.
  void save(ArchiveWriter& out) const;
  void load(ArchiveReader& in);

 private:
  Contact* slot(int env, int s) { return contact_.data() + (size_t(env) * 2 + s) * capacity; }
  const Contact* slot(int env, int s) const { return contact_.data() + (size_t(env) * 2 + s) * capacity; }
  std::vector<Contact> contact_;        // [nenv x 2 x capacity]: current and previous lists
  std::vector<int> current_, ncontact_, nprevious_;  // [nenv]
  std::vector<double> joint_impulse_;   // [nenv x njoint_row]
  int njoint_row_ = 0;
};

}  // namespace safehands
