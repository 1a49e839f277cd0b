#include "collision/contact_model.hpp"

#include <algorithm>
#include <cmath>
#include <fcl/fcl.h>

namespace safehands {

namespace {

std::shared_ptr<fcl::CollisionGeometryd> make_shape(const Model& m, const GeomSpec& g) {
  const Vec3d& s = g.size;
  switch (g.type) {
    case GeomType::kPlane: return std::make_shared<fcl::Halfspaced>(fcl::Vector3d(0, 0, 1), 0.0);
    case GeomType::kSphere: return std::make_shared<fcl::Sphered>(s[0]);
    case GeomType::kCapsule: return std::make_shared<fcl::Capsuled>(s[0], 2 * s[1]);
    case GeomType::kCylinder: return std::make_shared<fcl::Cylinderd>(s[0], 2 * s[1]);
    case GeomType::kBox: return std::make_shared<fcl::Boxd>(2 * s[0], 2 * s[1], 2 * s[2]);
    case GeomType::kEllipsoid: return std::make_shared<fcl::Ellipsoidd>(s[0], s[1], s[2]);
    case GeomType::kMesh: {
      const MeshData& mesh = m.meshes[g.mesh];
      auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
      for (const Vec3d& v : mesh.vertices) vertices->emplace_back(v[0], v[1], v[2]);
      auto faces = std::make_shared<std::vector<int>>();
      for (const auto& f : mesh.faces) faces->insert(faces->end(), {3, f[0], f[1], f[2]});
      return std::make_shared<fcl::Convexd>(vertices, static_cast<int>(mesh.faces.size()), faces);
    }
  }
  return nullptr;
}

}  // namespace

double geom_bounding_radius(const Model& m, const GeomSpec& g) {
  const Vec3d& s = g.size;
  switch (g.type) {
    case GeomType::kPlane: return INFINITY;
    case GeomType::kSphere: return s[0];
    case GeomType::kCapsule: return s[0] + s[1];
    case GeomType::kCylinder: return std::hypot(s[0], s[1]);
    case GeomType::kBox: return std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    case GeomType::kEllipsoid: return std::max({s[0], s[1], s[2]});
    case GeomType::kMesh: {
      double r2 = 0;
      for (const Vec3d& v : m.meshes[g.mesh].vertices) r2 = std::max(r2, v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      return std::sqrt(r2);
    }
  }
  return INFINITY;
}

namespace {

PairKind pair_kind(GeomType a, GeomType b) {  // a <= b in enum order
  using G = GeomType;
  if (a == G::kPlane) {
    switch (b) {
      case G::kSphere: return PairKind::kPlaneSphere;
      case G::kCapsule: return PairKind::kPlaneCapsule;
      case G::kBox: return PairKind::kPlaneBox;
      case G::kEllipsoid: return PairKind::kPlaneEllipsoid;
      case G::kMesh: return PairKind::kPlaneMesh;
      default: return PairKind::kFcl;
    }
  }
  if (a == G::kSphere && b == G::kSphere) return PairKind::kSphereSphere;
  if (a == G::kSphere && b == G::kCapsule) return PairKind::kSphereCapsule;
  if (a == G::kSphere && b == G::kBox) return PairKind::kSphereBox;
  if (a == G::kCapsule && b == G::kCapsule) return PairKind::kCapsuleCapsule;
  if (a == G::kCapsule && b == G::kBox) return PairKind::kCapsuleBox;
  if (a == G::kSphere && b == G::kEllipsoid) return PairKind::kSphereEllipsoid;
  if (a == G::kCapsule && b == G::kEllipsoid) return PairKind::kCapsuleEllipsoid;
  if (a == G::kBox && b == G::kBox) return PairKind::kBoxBox;
  if (a == G::kBox && b == G::kEllipsoid) return PairKind::kBoxEllipsoid;
  return PairKind::kFcl;
}

}  // namespace

ContactModel::ContactModel(const Model& m) {
  // bodies welded to the world (no DoF on the path to it) never move
  std::vector<char> body_static(m.nbody, 0);
  body_static[0] = 1;
  for (int b = 1; b < m.nbody; ++b) body_static[b] = body_static[m.body_parent[b]] && m.body_dofnum[b] == 0;

  body_last_dof.assign(m.nbody, -1);
  for (int b = 1; b < m.nbody; ++b)
    body_last_dof[b] = m.body_dofnum[b] > 0 ? m.body_dofadr[b] + m.body_dofnum[b] - 1 : body_last_dof[m.body_parent[b]];
  for (int gi = 0; gi < m.ngeom; ++gi) {
    const GeomSpec g = m.geom_spec(gi);
    geom_shape.push_back(make_shape(m, g));
    const std::array<double, 9> r = quat_to_matrix(g.quat);
    geom_local_rot.push_back(Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.data()));
    geom_rbound.push_back(geom_bounding_radius(m, g));
    geom_static.push_back(body_static[g.body]);
    if (g.tag.empty()) {
      geom_tag.push_back(-1);
    } else {
      auto it = std::find(tags.begin(), tags.end(), g.tag);
      geom_tag.push_back(static_cast<int>(it - tags.begin()));
      if (it == tags.end()) tags.push_back(g.tag);
    }
  }

  auto listed = [](const std::vector<std::array<int, 2>>& list, int a, int b) {
    const std::array<int, 2> key{std::min(a, b), std::max(a, b)};
    return std::find(list.begin(), list.end(), key) != list.end();
  };
  for (int a = 0; a < m.ngeom; ++a) {
    for (int b = a + 1; b < m.ngeom; ++b) {
      const GeomSpec ga = m.geom_spec(a), gb = m.geom_spec(b);
      if (ga.body == gb.body || (geom_static[a] && geom_static[b])) continue;
      if (ga.type == GeomType::kPlane && gb.type == GeomType::kPlane) continue;
      if (!listed(m.contact_pairs, a, b)) {
        if (listed(m.contact_excludes, ga.body, gb.body)) continue;
        if (!((ga.contype & gb.conaffinity) || (gb.contype & ga.conaffinity))) continue;
        const int art_a = m.body_articulation[ga.body], art_b = m.body_articulation[gb.body];
        if (art_a >= 0 && art_a == art_b) continue;
      }
      GeomPair p;
      const bool swap = static_cast<int>(gb.type) < static_cast<int>(ga.type);
      p.geom[0] = swap ? b : a;
      p.geom[1] = swap ? a : b;
      p.kind = pair_kind(m.geom_type[p.geom[0]], m.geom_type[p.geom[1]]);
      p.friction = m.opt.contact.friction_combine == FrictionCombine::kMax ? std::max(ga.friction, gb.friction)
                                                                            : (ga.friction + gb.friction) / 2;
      const auto listed_at = std::find(m.contact_pairs.begin(), m.contact_pairs.end(), std::array<int, 2>{a, b});
      if (listed_at != m.contact_pairs.end()) {
        const double f = m.contact_pair_friction[listed_at - m.contact_pairs.begin()];
        if (f >= 0) p.friction = f;
      }
      pairs.push_back(p);
    }
  }

  for (int j = 0; j < m.njnt; ++j) {
    if (!m.jnt_limited[j] || joint_nv(m.jnt_type[j]) != 1) continue;
    if (std::isfinite(m.jnt_range[j][0])) joint_rows.push_back({JointRow::kLimitLower, j});
    if (std::isfinite(m.jnt_range[j][1])) joint_rows.push_back({JointRow::kLimitUpper, j});
  }
  for (int c = 0; c < m.ncoupling; ++c) {
    joint_rows.push_back({JointRow::kBandLower, c});
    joint_rows.push_back({JointRow::kBandUpper, c});
  }
  if (m.opt.contact.joint_friction_loss)
    for (int i = 0; i < m.nv; ++i)
      if (m.dof_friction[i] > 0) joint_rows.push_back({JointRow::kFrictionLoss, i});

  max_contacts = m.opt.contact.max_contacts;
  max_rows = 3 * max_contacts + static_cast<int>(joint_rows.size());
}

int ContactModel::tag_id(const std::string& tag) const {
  auto it = std::find(tags.begin(), tags.end(), tag);
  return it == tags.end() ? -1 : static_cast<int>(it - tags.begin());
}

}  // namespace safehands
