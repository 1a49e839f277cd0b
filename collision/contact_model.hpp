// ContactModel: the collision view of a Model, built once and shared read-only by every env and
// thread (the contact counterpart of Model). It holds
//   - one FCL shape per geom, created here and never per step (a step only computes poses);
//   - a bounding radius per geom for the per-step sphere culling;
//   - the static list of geom pairs that may ever touch, after filtering: never two geoms of one
//     body or of two static bodies, never inside one articulation unless the pair is listed in
//     Model::contact_pairs, never for Model::contact_excludes, and only where the contype /
//     conaffinity masks allow it (MuJoCo semantics). Each pair is ordered by geom type, so its
//     narrow-phase routine is fixed here and its normal points from geom[0] to geom[1];
//   - the joint rows of the constraint solver: joint limits, coupling bands, friction loss.
// Broad phase: the static pair list plus bounding-sphere culling per step. FCL's dynamic AABB
// tree manager is slower for scenes of this size (BM_Broadphase in bench/contact_bench.cpp).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "engine/model.hpp"

namespace fcl {
template <typename S>
class CollisionGeometry;
}

namespace safehands {

// Narrow-phase routine of a pair (collision/narrowphase.hpp). Ours where a pair needs a manifold
// or is cheap in closed form; FCL (GJK/EPA through libccd, or FCL's own box-box) otherwise.
enum class PairKind {
  kPlaneSphere, kPlaneCapsule, kPlaneBox, kPlaneEllipsoid, kPlaneMesh,
  kSphereSphere, kSphereCapsule, kSphereBox, kSphereEllipsoid, kCapsuleCapsule, kCapsuleBox, kCapsuleEllipsoid,
  kBoxBox, kBoxEllipsoid, kFcl
};

struct GeomPair {
  int geom[2];
  PairKind kind;
  double friction;  // the two geoms' coefficients combined (ContactOptions::friction_combine), or the listed pair's own
};

// A unilateral or box row on joint coordinates.
struct JointRow {
  enum Kind { kLimitLower, kLimitUpper, kBandLower, kBandUpper, kFrictionLoss };
  Kind kind;
  int index;  // joint for limits, coupling for bands, DoF for friction loss
};

struct ContactModel {
  explicit ContactModel(const Model& model);

  std::vector<std::shared_ptr<fcl::CollisionGeometry<double>>> geom_shape;  // [ngeom]
  std::vector<Eigen::Matrix3d> geom_local_rot;  // [ngeom] geom frame in its body frame
  std::vector<double> geom_rbound;  // [ngeom] sphere about the geom origin holding it; inf: plane
  std::vector<char> geom_static;    // [ngeom] on a body that cannot move
  std::vector<int> geom_tag;        // [ngeom] index into tags, -1 when untagged
  std::vector<std::string> tags;    // distinct geom tags, in order of first appearance
  std::vector<GeomPair> pairs;      // candidate pairs, in a fixed order
  std::vector<int> body_last_dof;   // [nbody] deepest DoF moving the body, -1 if none
  std::vector<JointRow> joint_rows; // limits, bands, friction loss, in a fixed order

  int max_contacts = 0;             // per env (Model::opt.contact.max_contacts)
  int max_rows = 0;                 // 3 per contact + joint rows

  int tag_id(const std::string& tag) const;  // -1 if no geom has it
};

// Radius of a sphere about the geom origin that holds the geom (infinite for a plane).
double geom_bounding_radius(const Model& m, const GeomSpec& g);

}  // namespace safehands
