#include "robots/mjcf_export.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cstdint>
#include <iomanip>
#include <sstream>

namespace safehands {

namespace {
std::string num(double x) {
  std::ostringstream os;
  os << std::setprecision(17) << x;
  return os.str();
}
template <class A>
std::string nums(const A& a) {
  std::string s;
  for (double x : a) s += (s.empty() ? "" : " ") + num(x);
  return s;
}
}  // namespace

std::string to_mjcf(const Model& m, const MjcfOptions& opt) {
  for (int b = 1; b < m.nbody; ++b)
    if (!m.body_gravity[b]) throw ModelError("to_mjcf: body '" + m.body_name[b] + "' has gravity off");
  std::vector<std::vector<int>> children(m.nbody);
  for (int b = 1; b < m.nbody; ++b) children[m.body_parent[b]].push_back(b);
  auto locked = [&](int j) { return m.jnt_limited[j] && m.jnt_range[j][0] == m.jnt_range[j][1]; };
  std::ostringstream os;
  os << "<mujoco model=\"safehands\">\n"
     << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
     << "  <option timestep=\"" << num(m.opt.timestep) << "\" gravity=\"" << nums(m.opt.gravity)
     << "\" integrator=\"Euler\"" << (opt.contacts ? " cone=\"elliptic\"" : "") << ">\n"
     << (opt.contacts ? "" : "    <flag constraint=\"disable\" contact=\"disable\"/>\n") << "  </option>\n";
  if (opt.contacts && !m.meshes.empty()) {
    os << "  <asset>\n";
    for (size_t k = 0; k < m.meshes.size(); ++k) os << "    <mesh name=\"mesh" << k << "\" file=\"mesh" << k << ".stl\"/>\n";
    os << "  </asset>\n";
  }
  os << "  <worldbody>\n";
  auto write_geoms = [&](int b, const std::string& ind) {
    if (!opt.contacts) return;
    for (int gi = 0; gi < m.ngeom; ++gi) {
      const GeomSpec g = m.geom_spec(gi);
      if (g.body != b) continue;
      std::string type, size;
      switch (g.type) {
        case GeomType::kPlane: type = "plane", size = "0 0 1"; break;
        case GeomType::kSphere: type = "sphere", size = num(g.size[0]); break;
        case GeomType::kCapsule: type = "capsule", size = num(g.size[0]) + " " + num(g.size[1]); break;
        case GeomType::kCylinder: type = "cylinder", size = num(g.size[0]) + " " + num(g.size[1]); break;
        case GeomType::kBox: type = "box", size = nums(g.size); break;
        case GeomType::kEllipsoid: type = "ellipsoid", size = nums(g.size); break;
        case GeomType::kMesh: type = "mesh", size = "1 1 1"; break;
      }
      if (g.type == GeomType::kMesh) {
        os << ind << "<geom name=\"" << g.name << "\" type=\"mesh\" mesh=\"mesh" << g.mesh << "\" pos=\""
           << nums(g.pos) << "\" quat=\"" << nums(g.quat) << "\" friction=\"" << num(g.friction)
           << " 0.005 0.0001\" contype=\"" << g.contype << "\" conaffinity=\"" << g.conaffinity << "\" mass=\"0\"/>\n";
        continue;
      }
      os << ind << "<geom name=\"" << g.name << "\" type=\"" << type << "\" size=\"" << size << "\" pos=\""
         << nums(g.pos) << "\" quat=\"" << nums(g.quat) << "\" friction=\"" << num(g.friction)
         << " 0.005 0.0001\" contype=\"" << g.contype << "\" conaffinity=\"" << g.conaffinity << "\" mass=\"0\"/>\n";
    }
  };
  write_geoms(0, "    ");
  // depth-first, as MuJoCo numbers bodies
  auto write_body = [&](auto&& self, int b, int depth) -> void {
    const std::string ind(2 * depth + 4, ' ');
    const int j = m.body_jnt[b];
    const bool is_free = j >= 0 && m.jnt_type[j] == JointType::kFree;
    Vec3d pos = m.body_pos[b];
    Quatd quat = m.body_quat[b];
    if (is_free) {
      const int qa = m.jnt_qposadr[j];
      pos = {m.qpos0[qa], m.qpos0[qa + 1], m.qpos0[qa + 2]};
      quat = {m.qpos0[qa + 3], m.qpos0[qa + 4], m.qpos0[qa + 5], m.qpos0[qa + 6]};
    }
    os << ind << "<body name=\"" << m.body_name[b] << "\" pos=\"" << nums(pos) << "\" quat=\"" << nums(quat) << "\">\n";
    // principal axes computed here in double: MuJoCo's own fullinertia diagonalization is
    // iterative and loses ~1e-10, more than the cross-check's tolerance
    const auto& I = m.body_inertia[b];
    Eigen::Matrix3d In;
    In << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(In);
    Eigen::Matrix3d R = eig.eigenvectors();
    if (R.determinant() < 0) R.col(2) = -R.col(2);
    const Eigen::Quaterniond iq(R);
    os << ind << "  <inertial pos=\"" << nums(m.body_com[b]) << "\" mass=\"" << num(m.body_mass[b])
       << "\" quat=\"" << nums(std::array<double, 4>{iq.w(), iq.x(), iq.y(), iq.z()}) << "\" diaginertia=\""
       << nums(std::array<double, 3>{eig.eigenvalues()(0), eig.eigenvalues()(1), eig.eigenvalues()(2)}) << "\"/>\n";
    if (j >= 0) {
      const int dof = m.jnt_dofadr[j];
      if (is_free) {
        os << ind << "  <joint name=\"" << m.jnt_name[j] << "\" type=\"free\" armature=\""
           << num(m.dof_armature[dof]) << "\" damping=\"" << num(m.dof_damping[dof]) << "\"/>\n";
      } else {
        const bool slide = m.jnt_type[j] == JointType::kPrismatic;
        os << ind << "  <joint name=\"" << m.jnt_name[j] << "\" type=\"" << (slide ? "slide" : "hinge")
           << "\" pos=\"0 0 0\" axis=\"" << nums(m.jnt_axis[j]) << "\" "
           << (opt.contacts && m.jnt_limited[j] && !locked(j) ? "limited=\"true\" range=\"" + nums(m.jnt_range[j]) + "\""
                                                              : std::string("limited=\"false\""))
           << " armature=\""
           << num(m.dof_armature[dof]) << "\" damping=\"" << num(m.dof_damping[dof]) << "\"/>\n";
      }
    }
    write_geoms(b, ind + "  ");
    for (int c : children[b]) self(self, c, depth + 1);
    os << ind << "</body>\n";
  };
  for (int c : children[0]) write_body(write_body, c, 0);
  os << "  </worldbody>\n";
  if (opt.contacts) {
    std::vector<char> has_geom(m.nbody, 0);
    for (int gi = 0; gi < m.ngeom; ++gi) has_geom[m.geom_body[gi]] = 1;
    os << "  <contact>\n";
    for (const auto& p : m.contact_pairs)
      os << "    <pair geom1=\"" << m.geom_name[p[0]] << "\" geom2=\"" << m.geom_name[p[1]] << "\"/>\n";
    for (int a = 1; a < m.nbody; ++a)
      for (int b = a + 1; b < m.nbody; ++b) {
        const bool same = m.body_articulation[a] >= 0 && m.body_articulation[a] == m.body_articulation[b];
        const bool excluded = std::find(m.contact_excludes.begin(), m.contact_excludes.end(), std::array<int, 2>{a, b}) !=
                              m.contact_excludes.end();
        if (has_geom[a] && has_geom[b] && (same || excluded))
          os << "    <exclude body1=\"" << m.body_name[a] << "\" body2=\"" << m.body_name[b] << "\"/>\n";
      }
    os << "  </contact>\n";
    // MJCF rejects a range of zero width: a locked joint (the door and pen tasks' LFJ4) is held
    // by an equality at its one position instead
    std::ostringstream equality;
    for (int j = 0; j < m.njnt; ++j)
      if (locked(j))
        equality << "    <joint joint1=\"" << m.jnt_name[j] << "\" polycoef=\"" << num(m.jnt_range[j][0]) << " 0 0 0 0\"/>\n";
    if (!equality.str().empty()) os << "  <equality>\n" << equality.str() << "  </equality>\n";
  }
  if (m.nu > 0) {
    os << "  <actuator>\n";
    for (int u = 0; u < m.nu; ++u) {
      const double kp = m.actuator_kp[u], kd = m.actuator_kd[u], e = m.actuator_effort_limit[u];
      os << "    <general name=\"" << m.actuator_name[u] << "\" joint=\"" << m.jnt_name[m.actuator_jnt[u]]
         << "\" gaintype=\"fixed\" gainprm=\"" << num(kp) << "\" biastype=\"affine\" biasprm=\"0 "
         << num(-kp) << " " << num(-kd) << "\"";
      if (e < kInf) os << " forcelimited=\"true\" forcerange=\"" << num(-e) << " " << num(e) << "\"";
      os << "/>\n";
    }
    os << "  </actuator>\n";
  }
  os << "</mujoco>\n";
  return os.str();
}

std::vector<std::pair<std::string, std::string>> mjcf_mesh_files(const Model& m) {
  std::vector<std::pair<std::string, std::string>> files;
  for (size_t k = 0; k < m.meshes.size(); ++k) {
    const MeshData& mesh = m.meshes[k];
    std::string bytes(80, '\0');  // binary STL: header, count, then 50 bytes a triangle
    auto put = [&bytes](const void* p, size_t n) { bytes.append(static_cast<const char*>(p), n); };
    const std::uint32_t count = static_cast<std::uint32_t>(mesh.faces.size());
    put(&count, 4);
    for (const auto& f : mesh.faces) {
      const float normal[3] = {0, 0, 0};
      put(normal, 12);
      for (int v : f) {
        const float p[3] = {static_cast<float>(mesh.vertices[v][0]), static_cast<float>(mesh.vertices[v][1]),
                            static_cast<float>(mesh.vertices[v][2])};
        put(p, 12);
      }
      const std::uint16_t attr = 0;
      put(&attr, 2);
    }
    files.emplace_back("mesh" + std::to_string(k) + ".stl", std::move(bytes));
  }
  return files;
}

}  // namespace safehands
