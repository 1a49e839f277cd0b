// The Model: everything about a scene that does not change while it is simulated, compiled once
// by ModelBuilder and shared read-only by every env and thread (MuJoCo's mjModel, Pinocchio's
// Model). Flat arrays in double precision, indexed by body, joint, DoF, actuator or geom.
//
// Conventions.
// - Body 0 is the world. Bodies are in topological order (body_parent[b] < b). Every other body
//   hangs from its parent by exactly one joint (possibly fixed); the joint frame is the child
//   body frame and sits at body_pos / body_quat in the parent frame when q = 0 (URDF semantics).
// - An articulation is a tree whose root is a child of the world; its root joint is fixed or free.
// - Free joint: qpos = (position in world, unit quaternion w x y z), qvel = (linear velocity of the
//   body origin in world coordinates, angular velocity in body coordinates), as in MuJoCo.
// - Inertia: body_inertia is about the COM in body coordinates (xx, yy, zz, xy, xz, yz).
#pragma once

#include <array>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace safehands {

// Thrown for an invalid model description; the message names the element and the problem.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class JointType { kFixed, kRevolute, kContinuous, kPrismatic, kFree };
const char* joint_type_name(JointType t);
int joint_nq(JointType t);
int joint_nv(JointType t);

enum class GeomType { kPlane, kSphere, kCapsule, kCylinder, kBox, kEllipsoid, kMesh };
const char* geom_type_name(GeomType t);

using Vec3d = std::array<double, 3>;
using Quatd = std::array<double, 4>;  // (w, x, y, z)
inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct JointSpec {
  std::string name;
  JointType type = JointType::kFixed;
  Vec3d axis{0, 0, 1};          // in the joint (child) frame; normalized by the builder
  bool limited = false;
  double lower = -kInf, upper = kInf;
  double damping = 0;           // N m s / rad (or N s / m); integrated implicitly
  double armature = 0;          // kg m^2 added to the joint-space inertia diagonal
  double friction = 0;          // dry friction (frictionloss), enforced by the constraint solver
  double effort_limit = kInf;   // URDF limit effort; bounds actuator torque on this joint
  double velocity_limit = kInf;
};

struct BodySpec {
  std::string name;
  int parent = 0;               // index of an already added body; 0 = world
  Vec3d pos{0, 0, 0};           // joint frame in the parent frame at q = 0
  Quatd quat{1, 0, 0, 0};
  JointSpec joint;
  double mass = 0;
  Vec3d com{0, 0, 0};                       // in body frame
  std::array<double, 6> inertia{0, 0, 0, 0, 0, 0};  // about COM, body frame: xx yy zz xy xz yz
  bool gravity = true;          // false: the body feels no gravity (the hands, as the reference)
  // link damping, 1/s, as PhysX damps every articulation link (engine/external_force.hpp):
  // a lone body's velocity follows v+ = (1 - c dt)(v + dt a_ext), c capped at 1/dt
  double linear_damping = 0;
  double angular_damping = 0;
};

// Position servo on a 1-DoF joint: torque = clamp(kp (ctrl - q) - kd qdot, +-effort_limit),
// integrated implicitly (engine/smooth_dynamics.cpp, docs/design.md §2.2).
struct ActuatorSpec {
  std::string name;
  std::string joint;
  double kp = 0, kd = 0;
  double effort_limit = kInf;
  double ctrl_lower = -kInf, ctrl_upper = kInf;  // ctrl is clamped to this range
};

// Linear coupling band between two 1-DoF joints: lower <= a*q_follower + b*q_leader <= upper.
// URDF mimic (q_f = multiplier q_l + offset) is the equality case a = 1, b = -multiplier.
// Stored here; enforced by the constraint solver.
struct CouplingSpec {
  std::string follower, leader;
  double follower_coef = 1, leader_coef = -1;
  double lower = 0, upper = 0;
};

struct MeshData {
  std::string file;
  std::vector<Vec3d> vertices;               // in mesh coordinates, already scaled
  std::vector<std::array<int, 3>> faces;
};

struct GeomSpec {
  std::string name;
  std::string tag;              // free-form label kept on contacts ("handle", "fingertip", ...)
  int body = 0;
  GeomType type = GeomType::kSphere;
  Vec3d pos{0, 0, 0};
  Quatd quat{1, 0, 0, 0};
  // sphere: (r); capsule, cylinder: (r, half-length of the cylinder part, along local z);
  // box: half-extents; ellipsoid: semi-axes; plane: unused; mesh: scale.
  Vec3d size{0, 0, 0};
  int mesh = -1;                // index into Model::meshes for kMesh (a convex hull)
  // Pair filter, MuJoCo semantics: geoms a and b may touch if (a.contype & b.conaffinity) or
  // (b.contype & a.conaffinity). Geoms of one articulation never touch unless listed as a pair.
  unsigned contype = 1, conaffinity = 1;
  double friction = 1.0;        // Coulomb coefficient; a pair combines its two (ContactOptions)
};

// Contact and constraint solver parameters (constraint/constraint_solver.hpp explains them).
enum class FrictionCombine { kAverage, kMax };

struct ContactOptions {
  // a pair's Coulomb coefficient from its two geoms': the mean (PhysX's default combine mode,
  // PxCombineMode::eAVERAGE, what Isaac Gym runs) or the larger (MuJoCo); a listed pair with
  // its own friction uses that
  FrictionCombine friction_combine = FrictionCombine::kAverage;
  int max_contacts = 64;            // per env; beyond it the shallowest are dropped (counted)
  int solver_iterations = 50;       // Gauss-Seidel sweeps at most
  double solver_tolerance = 1e-8;   // stop when a sweep lowers the dual cost by less, relative
  double impedance = 0.99;          // d in (0, 1): R = (1 - d) / d * A_ii for penetrating rows
  double timeconst = 0;             // s, stiffness of the push-out; 0 means 2 * timestep
  double dampratio = 1;             // of the push-out spring (1 = critical)
  double push_velocity = 0.5;       // m/s (rad/s), cap of the push-out reference velocity
  double friction_regularization = 1e-3;  // R = this * A_ii on friction and friction-loss rows
  double margin_min = 0.002;        // m, speculative margin of slow pairs
  double margin_max = 0.05;         // m, cap of the velocity-scaled margin
  double limit_margin = 0.01;       // rad or m: a joint limit or band row is active this close
  double max_speed = 1e3;           // |qvel| above this flags the env as faulted
  // m: a body farther from the world origin than this flags the env as faulted. Spatial
  // quantities are expressed at the origin, so a body's inertia there, I + m |p|^2, loses its
  // own I to rounding as |p| grows: in float a free body with a 1 cm radius of gyration goes
  // non-finite near 30 m. The task scenes lie within 2 m of the origin.
  double workspace_radius = 10;
  bool joint_friction_loss = true;  // solve the joints' dry friction (box rows) at all
};

struct Options {
  double timestep = 1.0 / 120.0;
  Vec3d gravity{0, 0, -9.81};
  ContactOptions contact;
};

// The compiled model: immutable, shared by every env and thread. Flat arrays, one field a line
// with its shape; quaternions w x y z, matrices row-major, vectors in the parent (or body)
// frame unless said otherwise.
struct Model {
  Options opt;

  // sizes
  int nbody = 0;          // bodies, the world (body 0) included
  int njnt = 0;           // joints with DoFs (fixed joints are not listed)
  int nq = 0;             // position coordinates (a free joint has 7)
  int nv = 0;             // DoFs (a free joint has 6)
  int nu = 0;             // actuators
  int ngeom = 0;          // collision geoms
  int ncoupling = 0;      // coupling bands between joints
  int narticulation = 0;  // independent trees (a hand, an object)
  int nM = 0;             // stored entries of the tree-sparse joint-space inertia (sum of DoF depths)

  // bodies [nbody]
  std::vector<std::string> body_name;
  std::vector<int> body_parent;                 // parent body, 0 for roots (the world is its own)
  std::vector<int> body_jnt;                    // the joint that moves it, -1 for a fixed joint
  std::vector<int> body_dofadr;                 // first DoF of its joint
  std::vector<int> body_dofnum;                 // DoFs of its joint (0, 1 or 6)
  std::vector<int> body_articulation;           // its tree
  std::vector<Vec3d> body_pos;                  // joint frame in the parent frame at q = 0
  std::vector<Quatd> body_quat;                 // its orientation there
  std::vector<std::array<double, 9>> body_rot;  // body_quat as a rotation matrix
  std::vector<double> body_mass;                // kg
  std::vector<Vec3d> body_com;                  // centre of mass, body frame
  std::vector<std::array<double, 6>> body_inertia;  // about the COM, body frame: xx yy zz xy xz yz
  std::vector<char> body_gravity;               // whether it feels gravity
  std::vector<double> body_linear_damping;      // link damping, 1/s (engine/external_force.hpp)
  std::vector<double> body_angular_damping;     // 1/s
  std::vector<char> body_damped;                // either damping is non-zero

  // joints [njnt]
  std::vector<std::string> jnt_name;
  std::vector<JointType> jnt_type;
  std::vector<int> jnt_body;                    // the body it moves
  std::vector<int> jnt_qposadr;                 // first position coordinate
  std::vector<int> jnt_dofadr;                  // first DoF
  std::vector<Vec3d> jnt_axis;                  // unit axis, joint frame (hinge and slide)
  std::vector<char> jnt_limited;                // whether jnt_range binds
  std::vector<std::array<double, 2>> jnt_range; // lower, upper (rad or m)
  std::vector<double> jnt_effort_limit;         // bounds actuator torque on the joint
  std::vector<double> jnt_velocity_limit;       // (recorded; not enforced)

  // DoFs [nv]
  std::vector<int> dof_body;                    // the body it moves
  std::vector<int> dof_jnt;                     // its joint
  std::vector<int> dof_parent;                  // previous DoF on the path to the root, -1 at a tree root
  std::vector<int> dof_depth;                   // number of ancestor DoFs (0 at a root)
  std::vector<int> dof_Madr;                    // row start in the sparse M: row i holds M(i, ancestor at depth k)
  std::vector<double> dof_damping;              // N m s / rad, implicit
  std::vector<double> dof_armature;             // kg m^2 on M's diagonal
  std::vector<double> dof_friction;             // friction loss, N m (constraint rows)

  // actuators [nu]: position servos
  std::vector<std::string> actuator_name;
  std::vector<int> actuator_jnt;                // the joint it drives
  std::vector<int> actuator_dof;                // that joint's DoF
  std::vector<double> actuator_kp;              // stiffness, N m / rad
  std::vector<double> actuator_kd;              // damping, N m s / rad
  std::vector<double> actuator_effort_limit;    // |torque| bound
  std::vector<std::array<double, 2>> actuator_ctrlrange;  // the target is clamped to it

  // couplings [ncoupling]: lower <= follower_coef q_follower + leader_coef q_leader <= upper
  std::vector<int> coupling_follower_dof;
  std::vector<int> coupling_leader_dof;
  std::vector<double> coupling_follower_coef;
  std::vector<double> coupling_leader_coef;
  std::vector<double> coupling_lower;
  std::vector<double> coupling_upper;

  // geoms [ngeom]
  std::vector<std::string> geom_name;
  std::vector<std::string> geom_tag;            // free-form label kept on contacts ("handle", ...)
  std::vector<int> geom_body;                   // the body it is fixed to
  std::vector<GeomType> geom_type;
  std::vector<Vec3d> geom_pos;                  // in the body frame
  std::vector<Quatd> geom_quat;                 // unit, in the body frame
  std::vector<Vec3d> geom_size;                 // as GeomSpec::size
  std::vector<int> geom_mesh;                   // index into meshes for a mesh, else -1
  std::vector<unsigned> geom_contype;           // pair filter (MuJoCo semantics, GeomSpec)
  std::vector<unsigned> geom_conaffinity;
  std::vector<double> geom_friction;            // Coulomb coefficient
  std::vector<MeshData> meshes;                 // convex hulls, vertices scaled
  std::vector<std::array<int, 2>> contact_pairs;     // [npair] geom pairs that may touch despite the filters
  std::vector<double> contact_pair_friction;         // [npair] its friction, < 0: the geoms' combined
  std::vector<std::array<int, 2>> contact_excludes;  // body pairs that never touch

  // articulations [narticulation]
  std::vector<std::string> articulation_name;
  std::vector<int> articulation_root;           // root body

  std::vector<double> qpos0;                    // [nq] reference configuration (identity quaternions, origins)

  // index of M(i, j) for j an ancestor of i (or i itself)
  int M_index(int i, int j) const { return dof_Madr[i] + dof_depth[i] - dof_depth[j]; }
  // geom g as its builder spec (for tools and tests; the stages read the arrays)
  GeomSpec geom_spec(int g) const;

  // name lookups; -1 if absent
  int body_id(const std::string& name) const;
  int joint_id(const std::string& name) const;
  int actuator_id(const std::string& name) const;
  int geom_id(const std::string& name) const;
};

// Collects bodies, actuators, couplings and geoms, validates them with errors that name the
// offending element, and compiles the flat Model.
class ModelBuilder {
 public:
  ModelBuilder();
  Options& options() { return opt_; }
  // Starts a new articulation; bodies added with parent 0 afterwards become its roots.
  int begin_articulation(const std::string& name);
  int add_body(const BodySpec& spec);  // returns the body index
  void add_actuator(const ActuatorSpec& spec);
  void add_coupling(const CouplingSpec& spec);
  int add_mesh(MeshData mesh);
  void add_geom(const GeomSpec& spec);
  // Lets two geoms touch although filtering would skip them (fingertip pairs inside a hand);
  // friction >= 0 overrides the pair's coefficient (the Shadow Hand's internal pairs use 0).
  void add_contact_pair(const std::string& geom_a, const std::string& geom_b, double friction = -1);
  // Keeps two bodies from ever touching.
  void add_contact_exclude(const std::string& body_a, const std::string& body_b);
  int body_count() const { return static_cast<int>(bodies_.size()); }
  const BodySpec& body(int i) const { return bodies_.at(i); }
  int find_body(const std::string& name) const;
  Model compile() const;

 private:
  Options opt_;
  std::vector<BodySpec> bodies_;
  std::vector<int> body_articulation_;
  std::vector<std::string> articulations_;
  bool articulation_has_root_ = false;  // the current articulation already has a root body
  std::vector<ActuatorSpec> actuators_;
  std::vector<CouplingSpec> couplings_;
  std::vector<GeomSpec> geoms_;
  std::vector<MeshData> meshes_;
  std::vector<std::array<std::string, 2>> contact_pairs_, contact_excludes_;
  std::vector<double> contact_pair_friction_;
};

// The ranges a model's numbers must lie in, and the checks of mass properties and meshes:
// engine/model_limits.hpp.

// Rotation helpers on double quaternions (w, x, y, z).
std::array<double, 9> quat_to_matrix(const Quatd& q);
Quatd quat_multiply(const Quatd& a, const Quatd& b);
Quatd rpy_to_quat(double roll, double pitch, double yaw);  // URDF: R = Rz(yaw) Ry(pitch) Rx(roll)

}  // namespace safehands
