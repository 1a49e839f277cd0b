// Narrow phase: contact points of one geom pair at given world poses. Every routine reports the
// points whose signed distance is below `margin` (speculative contacts: the solver only acts on
// them if the bodies would close the gap within the step), at most kMaxPairPoints of them, with
//   normal  unit, pointing from the first geom to the second,
//   dist    signed surface distance along the normal (negative: penetration),
//   pos     midway between the two surfaces,
//   feature a stable id within the pair (corner, capsule end, ...) used to warm-start.
// Flat contacts get a manifold (box-plane and box-box faces up to 4 points, capsule-plane both
// ends); capsule-ellipsoid is ours in closed form up to two 1-D solves, box-ellipsoid ours over a
// face and beside it where certified; FCL covers every other pair (one point from GJK/EPA),
// box-box edge contacts, capsules whose axis enters an ellipsoid and the uncertified box-ellipsoid
// cases.
#pragma once

#include <Eigen/Geometry>

#include "collision/contact_model.hpp"

namespace safehands {

inline constexpr int kMaxPairPoints = 4;

struct GeomPose {
  Eigen::Vector3d pos;
  Eigen::Matrix3d rot;  // columns are the geom's axes in world coordinates
};

struct ContactPoint {
  Eigen::Vector3d pos, normal;
  double dist;
  int feature;
};

// A unit vector perpendicular to the unit vector n: the first tangent of a contact frame, and the
// normal where coincident centres leave no direction preferred.
Eigen::Vector3d contact_tangent(const Eigen::Vector3d& n);

// Planes are the geom's z = 0 half-space boundary, normal +z of the geom frame.
int collide_plane_sphere(const GeomPose& plane, const GeomPose& s, double radius, double margin, ContactPoint* out);
int collide_plane_capsule(const GeomPose& plane, const GeomPose& c, double radius, double half_length,
                          double margin, ContactPoint* out);
int collide_plane_box(const GeomPose& plane, const GeomPose& box, const Eigen::Vector3d& half, double margin,
                      ContactPoint* out);
int collide_plane_ellipsoid(const GeomPose& plane, const GeomPose& e, const Eigen::Vector3d& radii,
                            double margin, ContactPoint* out);
// Points of a convex vertex set (box corners, hull vertices; in the body's geom frame).
int collide_plane_vertices(const GeomPose& plane, const GeomPose& body, const Vec3d* vertices, int nvertex,
                           double margin, ContactPoint* out);
int collide_sphere_sphere(const GeomPose& a, double ra, const GeomPose& b, double rb, double margin, ContactPoint* out);
int collide_sphere_capsule(const GeomPose& s, double rs, const GeomPose& c, double rc, double half_length,
                           double margin, ContactPoint* out);
int collide_sphere_box(const GeomPose& s, double rs, const GeomPose& box, const Eigen::Vector3d& half,
                       double margin, ContactPoint* out);
int collide_capsule_capsule(const GeomPose& a, double ra, double ha, const GeomPose& b, double rb, double hb,
                            double margin, ContactPoint* out);
// Up to 3 points: both capsule ends and the deepest interior point when it is lower than both.
// The deepest point of the axis is exact: the box's signed distance is convex along it, and each
// piece between the axis's crossings of the face planes has a closed-form minimum.
int collide_capsule_box(const GeomPose& capsule, double radius, double half_length, const GeomPose& box,
                        const Eigen::Vector3d& half, double margin, ContactPoint* out);
// Face contacts by clipping the incident face against the reference face (up to 4 points);
// returns -1 when the deepest axis is an edge-edge axis (the caller then uses FCL).
int collide_box_box(const GeomPose& a, const Eigen::Vector3d& ha, const GeomPose& b, const Eigen::Vector3d& hb,
                    double margin, ContactPoint* out);
// Capsule (a sphere when half_length = 0) against an ellipsoid (semi-axes `radii`): one point from
// the exact closest points of the capsule's axis and the ellipsoid, found by a 1-D convex search
// along the axis with the point-ellipsoid distance solved by Newton. Returns -1 when the axis
// itself enters the ellipsoid (an overlap deeper than the capsule radius; the caller then uses
// the general path).
int collide_capsule_ellipsoid(const GeomPose& capsule, double radius, double half_length, const GeomPose& ellipsoid,
                              const Eigen::Vector3d& radii, double margin, ContactPoint* out);
// Box against an ellipsoid: one point, exact, when the ellipsoid's extreme point towards the best
// face lies over the face (an egg on a palm), or, beside it, when the closest points to the edges
// under the overhang pass the box's optimality test; 0 when even the best face's separating-axis
// gap (or a certified edge distance) is beyond the margin; -1 otherwise (an edge or corner
// overlap, or an uncertified pair: the caller then uses the general path).
int collide_box_ellipsoid(const GeomPose& box, const Eigen::Vector3d& half, const GeomPose& ellipsoid,
                          const Eigen::Vector3d& radii, double margin, ContactPoint* out);
// A lower bound on the distance between an ellipsoid (semi-axes `radii`) and a capsule (a sphere
// when half_length = 0), cheap enough for culling: with S the semi-axes,
// |x - y| >= s_min (|S^-1 R'(x - c)| - 1) for every point y of the ellipsoid, minimized in closed
// form along the capsule's segment.
double ellipsoid_capsule_distance_bound(const GeomPose& ellipsoid, const Eigen::Vector3d& radii, const GeomPose& capsule,
                                        double radius, double half_length);
// The general path through FCL (libccd GJK/EPA for convex pairs).
int collide_fcl(const fcl::CollisionGeometry<double>& a, const GeomPose& pa, const fcl::CollisionGeometry<double>& b,
                const GeomPose& pb, double margin, ContactPoint* out);

// Dispatches one candidate pair of the ContactModel.
int collide_pair(const Model& model, const ContactModel& cm, const GeomPair& pair, const GeomPose& pa,
                 const GeomPose& pb, double margin, ContactPoint* out);

}  // namespace safehands
