#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "engine/model_limits.hpp"

namespace safehands {

const char* joint_type_name(JointType t) {
  switch (t) {
    case JointType::kFixed: return "fixed";
    case JointType::kRevolute: return "revolute";
    case JointType::kContinuous: return "continuous";
    case JointType::kPrismatic: return "prismatic";
    case JointType::kFree: return "floating";
  }
  return "?";
}
int joint_nq(JointType t) { return t == JointType::kFixed ? 0 : t == JointType::kFree ? 7 : 1; }
int joint_nv(JointType t) { return t == JointType::kFixed ? 0 : t == JointType::kFree ? 6 : 1; }

const char* geom_type_name(GeomType t) {
  switch (t) {
    case GeomType::kPlane: return "plane";
    case GeomType::kSphere: return "sphere";
    case GeomType::kCapsule: return "capsule";
    case GeomType::kCylinder: return "cylinder";
    case GeomType::kBox: return "box";
    case GeomType::kEllipsoid: return "ellipsoid";
    case GeomType::kMesh: return "mesh";
  }
  return "?";
}

std::array<double, 9> quat_to_matrix(const Quatd& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
          2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
          2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
}

Quatd quat_multiply(const Quatd& a, const Quatd& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

Quatd rpy_to_quat(double roll, double pitch, double yaw) {
  const Quatd qx{std::cos(roll / 2), std::sin(roll / 2), 0, 0};
  const Quatd qy{std::cos(pitch / 2), 0, std::sin(pitch / 2), 0};
  const Quatd qz{std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)};
  return quat_multiply(qz, quat_multiply(qy, qx));
}

namespace {
bool in_range(double x, double lo, double hi) { return x >= lo && x <= hi; }  // false for NaN
void require_length(const std::string& where, const Vec3d& v) {
  for (double x : v)
    if (!(std::abs(x) <= kMaxModelLength))
      throw ModelError(where + ": coordinate " + std::to_string(x) + " outside +-" + std::to_string(kMaxModelLength) + " m");
}
// A rotation quaternion must be finite and normalisable.
void require_rotation(const std::string& where, const Quatd& q) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 1e-9) || !std::isfinite(n)) throw ModelError(where + ": zero or non-finite quaternion");
}
// Whether a direction can be normalised: finite and not zero. The norm is taken of the vector
// scaled by its largest component, so 1e308 components do not overflow it.
bool direction_norm(const Vec3d& a) {
  const double s = std::max({std::abs(a[0]), std::abs(a[1]), std::abs(a[2])});
  if (!std::isfinite(s)) return false;
  return s > 0 && std::sqrt((a[0] / s) * (a[0] / s) + (a[1] / s) * (a[1] / s) + (a[2] / s) * (a[2] / s)) * s > 1e-9;
}
}  // namespace

void validate_mass_properties(const std::string& where, double mass,
                              const std::array<double, 6>& inertia) {
  auto fail = [&](const std::string& what) { throw ModelError(where + ": " + what); };
  if (!std::isfinite(mass)) fail("mass is not finite");
  if (mass < 0) fail("negative mass " + std::to_string(mass));
  if (mass != 0 && !(mass >= kMinBodyMass && mass <= kMaxBodyMass)) {
    std::ostringstream os;
    os << "mass " << mass << " kg outside [" << kMinBodyMass << ", " << kMaxBodyMass << "] (or 0 for a massless frame)";
    fail(os.str());
  }
  for (double v : inertia)
    if (!std::isfinite(v)) fail("inertia has a non-finite entry");
  Eigen::Matrix3d I;
  I << inertia[0], inertia[3], inertia[4], inertia[3], inertia[1], inertia[5], inertia[4],
      inertia[5], inertia[2];
  if (mass == 0) {
    if (I.cwiseAbs().maxCoeff() != 0) fail("zero mass with nonzero inertia");
    return;
  }
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
  const double scale = ev.cwiseAbs().maxCoeff();
  if (!(ev.minCoeff() > 1e-12 * scale) || scale == 0) {
    std::ostringstream os;
    os << "inertia is not positive definite (eigenvalues " << ev(0) << ", " << ev(1) << ", "
       << ev(2) << ")";
    fail(os.str());
  }
  if (!(ev.minCoeff() >= kMinPrincipalInertia && ev.maxCoeff() <= kMaxPrincipalInertia)) {
    std::ostringstream os;
    os << "principal moments of inertia " << ev(0) << ", " << ev(1) << ", " << ev(2) << " kg m^2 outside ["
       << kMinPrincipalInertia << ", " << kMaxPrincipalInertia << "]";
    fail(os.str());
  }
  // principal moments of a rigid body satisfy the triangle inequality a + b >= c
  const double tol = 1e-9 * scale;
  if (ev(0) + ev(1) < ev(2) - tol) {
    std::ostringstream os;
    os << "inertia violates the triangle inequality (principal moments " << ev(0) << ", "
       << ev(1) << ", " << ev(2) << ")";
    fail(os.str());
  }
}

ModelBuilder::ModelBuilder() {
  BodySpec world;
  world.name = "world";
  world.parent = -1;
  bodies_.push_back(world);
  body_articulation_.push_back(-1);
}

int ModelBuilder::begin_articulation(const std::string& name) {
  articulations_.push_back(name);
  articulation_has_root_ = false;
  return static_cast<int>(articulations_.size()) - 1;
}

int ModelBuilder::find_body(const std::string& name) const {
  for (size_t i = 0; i < bodies_.size(); ++i)
    if (bodies_[i].name == name) return static_cast<int>(i);
  return -1;
}

int ModelBuilder::add_body(const BodySpec& spec) {
  const std::string where = "body '" + spec.name + "'";
  if (spec.name.empty()) throw ModelError("body #" + std::to_string(bodies_.size()) + ": empty name");
  if (find_body(spec.name) >= 0) throw ModelError(where + ": duplicate body name");
  if (spec.parent < 0 || spec.parent >= static_cast<int>(bodies_.size()))
    throw ModelError(where + ": parent index " + std::to_string(spec.parent) +
                     " does not name an already added body");
  validate_mass_properties(where, spec.mass, spec.inertia);
  require_length(where + " position", spec.pos);
  require_length(where + " centre of mass", spec.com);
  const JointSpec& j = spec.joint;
  const std::string jwhere = "joint '" + j.name + "' of " + where;
  if (j.type != JointType::kFixed && j.type != JointType::kFree && !direction_norm(j.axis))
    throw ModelError(jwhere + ": zero or non-finite joint axis");
  if (j.type == JointType::kFree && spec.parent != 0)
    throw ModelError(jwhere + ": a free joint must attach its body to the world");
  if (j.limited && !(j.lower <= j.upper))
    throw ModelError(jwhere + ": limit lower " + std::to_string(j.lower) + " > upper " +
                     std::to_string(j.upper));
  if (j.limited && !(std::abs(j.lower) <= kMaxModelLength && std::abs(j.upper) <= kMaxModelLength))
    throw ModelError(jwhere + ": limits must lie within +-" + std::to_string(kMaxModelLength));
  if (!in_range(j.damping, 0, kMaxJointCoefficient) || !in_range(j.armature, 0, kMaxJointCoefficient) ||
      !in_range(j.friction, 0, kMaxJointCoefficient))
    throw ModelError(jwhere + ": damping, armature and friction must lie in [0, " + std::to_string(kMaxJointCoefficient) + "]");
  if (!(j.effort_limit > 0) || !(j.velocity_limit > 0))
    throw ModelError(jwhere + ": effort and velocity limits must be positive (infinite: no limit)");
  if (!in_range(spec.linear_damping, 0, kMaxJointCoefficient) || !in_range(spec.angular_damping, 0, kMaxJointCoefficient))
    throw ModelError(where + ": linear and angular damping must lie in [0, " + std::to_string(kMaxJointCoefficient) + "] 1/s");
  require_rotation(where, spec.quat);
  bodies_.push_back(spec);
  int art;
  if (spec.parent == 0) {
    if (articulations_.empty() || articulation_has_root_) begin_articulation(spec.name);
    art = static_cast<int>(articulations_.size()) - 1;
    articulation_has_root_ = true;
  } else {
    art = body_articulation_[spec.parent];
  }
  body_articulation_.push_back(art);
  return static_cast<int>(bodies_.size()) - 1;
}

void ModelBuilder::add_actuator(const ActuatorSpec& spec) {
  if (!in_range(spec.kp, 0, kMaxActuatorGain) || !in_range(spec.kd, 0, kMaxActuatorGain) || !(spec.effort_limit > 0))
    throw ModelError("actuator '" + spec.name + "': kp, kd must lie in [0, " + std::to_string(kMaxActuatorGain) +
                     "] and the effort limit must be positive");
  for (const ActuatorSpec& a : actuators_)
    if (a.name == spec.name) throw ModelError("actuator '" + spec.name + "': duplicate actuator name");
  if (!(spec.ctrl_lower <= spec.ctrl_upper))
    throw ModelError("actuator '" + spec.name + "': ctrl range lower > upper");
  actuators_.push_back(spec);
}
void ModelBuilder::add_coupling(const CouplingSpec& spec) {
  const std::string where = "coupling of '" + spec.follower + "'";
  if (spec.follower == spec.leader) throw ModelError(where + ": a joint cannot be coupled to itself");
  if (!in_range(std::abs(spec.follower_coef), 0, kMaxCouplingCoefficient) ||
      !in_range(std::abs(spec.leader_coef), 0, kMaxCouplingCoefficient) || spec.follower_coef == 0)
    throw ModelError(where + ": coefficients must be finite, at most " + std::to_string(kMaxCouplingCoefficient) +
                     " in size, the follower's nonzero");
  if (!(std::abs(spec.lower) <= kMaxModelLength && std::abs(spec.upper) <= kMaxModelLength))
    throw ModelError(where + ": band limits must lie within +-" + std::to_string(kMaxModelLength));
  if (!(spec.lower <= spec.upper))
    throw ModelError(where + ": band lower > upper");
  couplings_.push_back(spec);
}
int ModelBuilder::add_mesh(MeshData mesh) {
  meshes_.push_back(std::move(mesh));
  return static_cast<int>(meshes_.size()) - 1;
}
void ModelBuilder::add_geom(const GeomSpec& spec) {
  const std::string where = "geom '" + spec.name + "'";
  if (spec.body < 0 || spec.body >= static_cast<int>(bodies_.size()))
    throw ModelError(where + ": body index out of range");
  const int nsize = spec.type == GeomType::kSphere ? 1
                    : (spec.type == GeomType::kCapsule || spec.type == GeomType::kCylinder) ? 2
                    : spec.type == GeomType::kPlane ? 0 : 3;
  for (int i = 0; i < nsize; ++i)
    if (!(spec.size[i] > 0)) throw ModelError(where + ": size must be positive");
  for (int i = 0; i < nsize; ++i)
    if (!in_range(spec.size[i], kMinGeomSize, kMaxModelLength))
      throw ModelError(where + ": size " + std::to_string(spec.size[i]) + " m outside [" + std::to_string(kMinGeomSize) +
                       ", " + std::to_string(kMaxModelLength) + "]");
  require_length(where + " position", spec.pos);
  require_rotation(where, spec.quat);
  if (spec.type == GeomType::kMesh) {
    if (spec.mesh < 0 || spec.mesh >= static_cast<int>(meshes_.size()))
      throw ModelError(where + ": mesh index out of range");
    validate_convex_mesh(where + " (mesh '" + meshes_[spec.mesh].file + "')", meshes_[spec.mesh]);
  }
  if (!(spec.friction >= 0) || !std::isfinite(spec.friction))
    throw ModelError(where + ": friction must be finite and >= 0");
  geoms_.push_back(spec);
}
void ModelBuilder::add_contact_pair(const std::string& geom_a, const std::string& geom_b, double friction) {
  if (!std::isfinite(friction)) throw ModelError("contact pair '" + geom_a + "' - '" + geom_b + "': friction not finite");
  contact_pairs_.push_back({geom_a, geom_b});
  contact_pair_friction_.push_back(friction);
}
void ModelBuilder::add_contact_exclude(const std::string& body_a, const std::string& body_b) {
  contact_excludes_.push_back({body_a, body_b});
}

// Collision treats every mesh as a convex polytope, so a mesh must be one: every vertex lies on
// one side of the plane of every (non-degenerate) face, within a tolerance relative to its size.
void validate_convex_mesh(const std::string& where, const MeshData& mesh) {
  if (mesh.vertices.size() < 4 || mesh.faces.empty())
    throw ModelError(where + ": empty mesh (a convex collision mesh needs at least 4 vertices and a face)");
  if (mesh.vertices.size() > size_t(kMaxMeshVertices) || mesh.faces.size() > size_t(kMaxMeshFaces))
    throw ModelError(where + ": " + std::to_string(mesh.vertices.size()) + " vertices and " +
                     std::to_string(mesh.faces.size()) + " triangles; a collision hull may have at most " +
                     std::to_string(kMaxMeshVertices) + " and " + std::to_string(kMaxMeshFaces));
  std::vector<char> on_a_face(mesh.vertices.size(), 0);
  std::map<std::pair<int, int>, int> edge_faces;  // undirected edge -> number of triangles on it
  for (const auto& f : mesh.faces) {
    for (int k : f) {
      if (k < 0 || k >= static_cast<int>(mesh.vertices.size()))
        throw ModelError(where + ": face refers to vertex " + std::to_string(k) + " of " +
                         std::to_string(mesh.vertices.size()));
      on_a_face[k] = 1;
    }
    for (int e = 0; e < 3; ++e) {
      const int a = f[e], b = f[(e + 1) % 3];
      ++edge_faces[{std::min(a, b), std::max(a, b)}];
    }
  }
  for (size_t v = 0; v < mesh.vertices.size(); ++v)
    if (!on_a_face[v]) throw ModelError(where + ": vertex " + std::to_string(v) + " is on no face; a collision hull is a closed surface");
  for (const auto& [edge, n] : edge_faces)
    if (n != 2)
      throw ModelError(where + ": edge " + std::to_string(edge.first) + "-" + std::to_string(edge.second) + " is on " +
                       std::to_string(n) + " triangle(s), not 2: a collision hull is a closed surface");
  Vec3d lo = mesh.vertices[0], hi = mesh.vertices[0];
  for (const Vec3d& v : mesh.vertices)
    for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], v[i]), hi[i] = std::max(hi[i], v[i]);
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  if (!(extent > 0) || !std::isfinite(extent)) throw ModelError(where + ": degenerate mesh (zero extent)");
  const double tol = 1e-5 * extent;  // allows 6-decimal OBJ files in metres
  bool any_face = false;
  for (size_t fi = 0; fi < mesh.faces.size(); ++fi) {
    const Vec3d& a = mesh.vertices[mesh.faces[fi][0]];
    const Vec3d& b = mesh.vertices[mesh.faces[fi][1]];
    const Vec3d& c = mesh.vertices[mesh.faces[fi][2]];
    const Vec3d u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    Vec3d n{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 1e-12 * extent * extent)) continue;  // sliver faces carry no plane
    any_face = true;
    bool above = false, below = false;
    for (const Vec3d& v : mesh.vertices) {
      const double s = (n[0] * (v[0] - a[0]) + n[1] * (v[1] - a[1]) + n[2] * (v[2] - a[2])) / len;
      above = above || s > tol;
      below = below || s < -tol;
    }
    if (above && below)
      throw ModelError(where + ": mesh is not convex (vertices on both sides of face " +
                       std::to_string(fi) + "); collision needs its convex hull");
  }
  if (!any_face) throw ModelError(where + ": degenerate mesh (all faces have zero area)");
}

namespace {
Vec3d normalized(const Vec3d& a) {
  const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  if (std::isfinite(n) && n > 1e-150) return {a[0] / n, a[1] / n, a[2] / n};
  // components so large or small that their squares overflow or underflow: scale first
  const double s = std::max({std::abs(a[0]), std::abs(a[1]), std::abs(a[2])});
  return normalized(Vec3d{a[0] / s, a[1] / s, a[2] / s});
}
Quatd normalized(const Quatd& q) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
}
template <class V>
int index_of(const V& names, const std::string& name) {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}
}  // namespace

int Model::body_id(const std::string& name) const { return index_of(body_name, name); }
int Model::joint_id(const std::string& name) const { return index_of(jnt_name, name); }
int Model::actuator_id(const std::string& name) const { return index_of(actuator_name, name); }
GeomSpec Model::geom_spec(int g) const {
  GeomSpec s;
  s.name = geom_name[g];
  s.tag = geom_tag[g];
  s.body = geom_body[g];
  s.type = geom_type[g];
  s.pos = geom_pos[g];
  s.quat = geom_quat[g];
  s.size = geom_size[g];
  s.mesh = geom_mesh[g];
  s.contype = geom_contype[g];
  s.conaffinity = geom_conaffinity[g];
  s.friction = geom_friction[g];
  return s;
}

int Model::geom_id(const std::string& name) const {
  for (int g = 0; g < ngeom; ++g)
    if (geom_name[g] == name) return g;
  return -1;
}

Model ModelBuilder::compile() const {
  Model m;
  m.opt = opt_;
  m.nbody = static_cast<int>(bodies_.size());
  m.articulation_name = articulations_;
  m.narticulation = static_cast<int>(articulations_.size());
  m.articulation_root.assign(m.narticulation, -1);
  std::vector<int> last_dof_of_body(m.nbody, -1);  // deepest DoF on the path root..body

  for (int b = 0; b < m.nbody; ++b) {
    const BodySpec& s = bodies_[b];
    const JointSpec& j = s.joint;
    const bool is_free = j.type == JointType::kFree;
    m.body_name.push_back(s.name);
    m.body_parent.push_back(s.parent);
    m.body_articulation.push_back(body_articulation_[b]);
    if (b > 0 && s.parent == 0 && m.articulation_root[body_articulation_[b]] < 0)
      m.articulation_root[body_articulation_[b]] = b;
    // a free body's pose lives in qpos; its joint frame is the world frame
    m.body_pos.push_back(is_free ? Vec3d{0, 0, 0} : s.pos);
    const Quatd q = is_free ? Quatd{1, 0, 0, 0} : normalized(s.quat);
    m.body_quat.push_back(q);
    m.body_rot.push_back(quat_to_matrix(q));
    m.body_mass.push_back(s.mass);
    m.body_com.push_back(s.com);
    m.body_inertia.push_back(s.inertia);
    m.body_gravity.push_back(s.gravity ? 1 : 0);
    m.body_linear_damping.push_back(s.linear_damping);
    m.body_angular_damping.push_back(s.angular_damping);
    m.body_damped.push_back(s.linear_damping > 0 || s.angular_damping > 0);
    m.body_dofadr.push_back(m.nv);
    m.body_dofnum.push_back(joint_nv(j.type));
    if (b == 0 || j.type == JointType::kFixed) {
      m.body_jnt.push_back(-1);
      last_dof_of_body[b] = b == 0 ? -1 : last_dof_of_body[s.parent];
      continue;
    }
    const int jid = m.njnt++;
    m.body_jnt.push_back(jid);
    if (index_of(m.jnt_name, j.name) >= 0 && !j.name.empty())
      throw ModelError("joint '" + j.name + "': duplicate joint name");
    m.jnt_name.push_back(j.name);
    m.jnt_type.push_back(j.type);
    m.jnt_body.push_back(b);
    m.jnt_qposadr.push_back(m.nq);
    m.jnt_dofadr.push_back(m.nv);
    m.jnt_axis.push_back(is_free ? Vec3d{0, 0, 1} : normalized(j.axis));
    const bool limited = j.limited && j.type != JointType::kContinuous && !is_free;
    m.jnt_limited.push_back(limited ? 1 : 0);
    m.jnt_range.push_back({limited ? j.lower : -kInf, limited ? j.upper : kInf});
    m.jnt_effort_limit.push_back(j.effort_limit);
    m.jnt_velocity_limit.push_back(j.velocity_limit);
    if (is_free) {
      m.qpos0.insert(m.qpos0.end(), {s.pos[0], s.pos[1], s.pos[2]});
      const Quatd q0 = normalized(s.quat);
      m.qpos0.insert(m.qpos0.end(), q0.begin(), q0.end());
    } else {
      // start inside the limits when 0 is outside them
      double q0 = 0;
      if (limited && (q0 < j.lower || q0 > j.upper)) q0 = 0.5 * (j.lower + j.upper);
      m.qpos0.push_back(q0);
    }
    m.nq += joint_nq(j.type);
    int parent_dof = last_dof_of_body[s.parent];
    for (int k = 0; k < joint_nv(j.type); ++k) {
      const int d = m.nv++;
      m.dof_body.push_back(b);
      m.dof_jnt.push_back(jid);
      m.dof_parent.push_back(parent_dof);
      m.dof_depth.push_back(parent_dof < 0 ? 0 : m.dof_depth[parent_dof] + 1);
      m.dof_Madr.push_back(m.nM);
      m.nM += m.dof_depth[d] + 1;
      m.dof_damping.push_back(j.damping);
      m.dof_armature.push_back(j.armature);
      m.dof_friction.push_back(j.friction);
      parent_dof = d;
    }
    last_dof_of_body[b] = parent_dof;
  }

  // every DoF must move some mass or armature, or M is singular
  std::vector<double> subtree_mass(m.body_mass);
  for (int b = m.nbody - 1; b > 0; --b) subtree_mass[m.body_parent[b]] += subtree_mass[b];
  for (int d = 0; d < m.nv; ++d)
    if (!(subtree_mass[m.dof_body[d]] > 0) && !(m.dof_armature[d] > 0))
      throw ModelError("joint '" + m.jnt_name[m.dof_jnt[d]] +
                       "': moves no mass and has no armature (singular inertia)");

  for (const ActuatorSpec& a : actuators_) {
    const int jid = m.joint_id(a.joint);
    const std::string where = "actuator '" + a.name + "'";
    if (jid < 0) throw ModelError(where + ": unknown joint '" + a.joint + "'");
    if (joint_nv(m.jnt_type[jid]) != 1) throw ModelError(where + ": joint '" + a.joint + "' is not 1-DoF");
    if (m.actuator_id(a.name) >= 0) throw ModelError(where + ": duplicate actuator name");
    m.actuator_name.push_back(a.name);
    m.actuator_jnt.push_back(jid);
    m.actuator_dof.push_back(m.jnt_dofadr[jid]);
    m.actuator_kp.push_back(a.kp);
    m.actuator_kd.push_back(a.kd);
    m.actuator_effort_limit.push_back(std::min(a.effort_limit, m.jnt_effort_limit[jid]));
    m.actuator_ctrlrange.push_back({a.ctrl_lower, a.ctrl_upper});
  }
  m.nu = static_cast<int>(m.actuator_name.size());

  for (const CouplingSpec& c : couplings_) {
    const int f = m.joint_id(c.follower), l = m.joint_id(c.leader);
    const std::string where = "coupling '" + c.follower + "' <- '" + c.leader + "'";
    if (f < 0 || l < 0) throw ModelError(where + ": unknown joint");
    if (joint_nv(m.jnt_type[f]) != 1 || joint_nv(m.jnt_type[l]) != 1)
      throw ModelError(where + ": coupled joints must be 1-DoF");
    m.coupling_follower_dof.push_back(m.jnt_dofadr[f]);
    m.coupling_leader_dof.push_back(m.jnt_dofadr[l]);
    m.coupling_follower_coef.push_back(c.follower_coef);
    m.coupling_leader_coef.push_back(c.leader_coef);
    m.coupling_lower.push_back(c.lower);
    m.coupling_upper.push_back(c.upper);
  }
  m.ncoupling = static_cast<int>(m.coupling_lower.size());

  for (const GeomSpec& g : geoms_) {
    m.geom_name.push_back(g.name);
    m.geom_tag.push_back(g.tag);
    m.geom_body.push_back(g.body);
    m.geom_type.push_back(g.type);
    m.geom_pos.push_back(g.pos);
    m.geom_quat.push_back(normalized(g.quat));
    m.geom_size.push_back(g.size);
    m.geom_mesh.push_back(g.mesh);
    m.geom_contype.push_back(g.contype);
    m.geom_conaffinity.push_back(g.conaffinity);
    m.geom_friction.push_back(g.friction);
  }
  m.meshes = meshes_;
  m.ngeom = static_cast<int>(geoms_.size());
  for (int g = 0; g < m.ngeom; ++g)
    for (int h = 0; h < g; ++h)
      if (!m.geom_name[g].empty() && m.geom_name[g] == m.geom_name[h])
        throw ModelError("geom '" + m.geom_name[g] + "': duplicate geom name");
  for (size_t k = 0; k < contact_pairs_.size(); ++k) {
    const auto& [a, b] = contact_pairs_[k];
    const int ga = m.geom_id(a), gb = m.geom_id(b);
    if (ga < 0 || gb < 0) throw ModelError("contact pair '" + a + "' - '" + b + "': unknown geom '" + (ga < 0 ? a : b) + "'");
    if (ga == gb) throw ModelError("contact pair '" + a + "' - '" + b + "': a geom cannot touch itself");
    const std::array<int, 2> key{std::min(ga, gb), std::max(ga, gb)};
    if (std::find(m.contact_pairs.begin(), m.contact_pairs.end(), key) != m.contact_pairs.end())
      throw ModelError("contact pair '" + a + "' - '" + b + "': listed twice");
    m.contact_pairs.push_back(key);
    m.contact_pair_friction.push_back(contact_pair_friction_[k]);
  }
  for (const auto& [a, b] : contact_excludes_) {
    const int ba = m.body_id(a), bb = m.body_id(b);
    if (ba < 0 || bb < 0) throw ModelError("contact exclude '" + a + "' - '" + b + "': unknown body '" + (ba < 0 ? a : b) + "'");
    m.contact_excludes.push_back({std::min(ba, bb), std::max(ba, bb)});
  }
  const ContactOptions& c = m.opt.contact;
  if (c.max_contacts < 1 || c.solver_iterations < 1 || !(c.solver_tolerance >= 0) ||
      !(c.impedance > 0 && c.impedance < 1) || !(c.timeconst >= 0) || !(c.dampratio > 0) ||
      !(c.push_velocity > 0) || !(c.friction_regularization > 0) || !(c.margin_min >= 0) ||
      !(c.margin_max >= c.margin_min) || !(c.limit_margin >= 0) || !(c.max_speed > 0))
    throw ModelError("contact options: out of range (see ContactOptions in engine/model.hpp)");
  return m;
}

}  // namespace safehands
