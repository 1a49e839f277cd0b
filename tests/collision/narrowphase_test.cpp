// Narrow phase at random poses against closed-form or brute-force results, and FCL's general
// path against our own routines; degenerate shapes rejected when the model is built.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fcl/fcl.h>
#include <random>

#include "collision/narrowphase.hpp"

namespace safehands {
namespace {

using Eigen::Vector3d;

struct Rng {
  std::mt19937 gen;
  explicit Rng(unsigned seed) : gen(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen); }
  Vector3d point(double s) { return {uniform(-s, s), uniform(-s, s), uniform(-s, s)}; }
  GeomPose pose(double s) {
    Eigen::Quaterniond q(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    q.normalize();
    return {point(s), q.toRotationMatrix()};
  }
};

constexpr double kBigMargin = 10.0;  // report every pair, however far apart

double point_segment_distance(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

TEST(Narrowphase, SphereSphereAndSpherePlaneAreExact) {
  Rng rng(1);
  for (int i = 0; i < 200; ++i) {
    const GeomPose a = rng.pose(0.1), b = rng.pose(0.1);
    const double ra = rng.uniform(0.01, 0.05), rb = rng.uniform(0.01, 0.05);
    ContactPoint c[kMaxPairPoints];
    ASSERT_EQ(collide_sphere_sphere(a, ra, b, rb, kBigMargin, c), 1);
    EXPECT_NEAR(c[0].dist, (b.pos - a.pos).norm() - ra - rb, 1e-14);
    EXPECT_NEAR((c[0].normal - (b.pos - a.pos).normalized()).norm(), 0, 1e-12);
    ASSERT_EQ(collide_plane_sphere(a, b, rb, kBigMargin, c), 1);
    EXPECT_NEAR(c[0].dist, a.rot.col(2).dot(b.pos - a.pos) - rb, 1e-14);
    EXPECT_NEAR(a.rot.col(2).dot(c[0].pos - a.pos), 0.5 * c[0].dist, 1e-14) << "midway between surfaces";
  }
}

TEST(Narrowphase, CapsuleSphereAndCapsuleCapsuleMatchBruteForce) {
  Rng rng(2);
  for (int i = 0; i < 200; ++i) {
    const GeomPose a = rng.pose(0.1), b = rng.pose(0.1);
    const double ra = rng.uniform(0.005, 0.03), ha = rng.uniform(0.01, 0.05);
    const double rb = rng.uniform(0.005, 0.03), hb = rng.uniform(0.01, 0.05);
    const Vector3d a0 = a.pos - ha * a.rot.col(2), a1 = a.pos + ha * a.rot.col(2);
    const Vector3d b0 = b.pos - hb * b.rot.col(2), b1 = b.pos + hb * b.rot.col(2);
    ContactPoint c[kMaxPairPoints];
    ASSERT_EQ(collide_sphere_capsule(a, ra, b, rb, hb, kBigMargin, c), 1);
    EXPECT_NEAR(c[0].dist, point_segment_distance(a.pos, b0, b1) - ra - rb, 1e-13);
    // segment-segment: dense samples on one segment, exact distance to the other
    double best = INFINITY;
    for (int k = 0; k <= 20000; ++k) best = std::min(best, point_segment_distance(a0 + (a1 - a0) * (k / 20000.0), b0, b1));
    ASSERT_EQ(collide_capsule_capsule(a, ra, ha, b, rb, hb, kBigMargin, c), 1);
    EXPECT_NEAR(c[0].dist, best - ra - rb, 1e-8);
    EXPECT_LE(c[0].dist, best - ra - rb + 1e-15) << "the exact minimum is below any sample";
  }
}

TEST(Narrowphase, BoxPlaneGivesTheCornersBelowTheMargin) {
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    const GeomPose plane = rng.pose(0.05), box = rng.pose(0.05);
    const Vector3d half(rng.uniform(0.01, 0.05), rng.uniform(0.01, 0.05), rng.uniform(0.01, 0.05));
    const double margin = 0.01;
    std::vector<double> below;
    for (int k = 0; k < 8; ++k) {
      const Vector3d corner = box.pos + box.rot * Vector3d((k & 1 ? 1 : -1) * half.x(), (k & 2 ? 1 : -1) * half.y(),
                                                           (k & 4 ? 1 : -1) * half.z());
      const double d = plane.rot.col(2).dot(corner - plane.pos);
      if (d < margin) below.push_back(d);
    }
    std::sort(below.begin(), below.end());
    ContactPoint c[kMaxPairPoints];
    const int n = collide_plane_box(plane, box, half, margin, c);
    EXPECT_EQ(n, std::min<int>(static_cast<int>(below.size()), kMaxPairPoints));
    if (n == 0) continue;
    double deepest = INFINITY;
    for (int k = 0; k < n; ++k) deepest = std::min(deepest, c[k].dist);
    EXPECT_NEAR(deepest, below[0], 1e-14) << "the deepest corner is always kept";
  }
}

TEST(Narrowphase, EllipsoidPlaneMatchesTheSurfaceMinimum) {
  Rng rng(4);
  for (int i = 0; i < 50; ++i) {
    const GeomPose plane = rng.pose(0.05), e = rng.pose(0.05);
    const Vector3d radii(rng.uniform(0.01, 0.05), rng.uniform(0.01, 0.05), rng.uniform(0.01, 0.05));
    // brute force over the parametric surface, refined around the best sample
    const Vector3d n = plane.rot.col(2);
    auto height = [&](double u, double v) {
      const Vector3d local(radii.x() * std::cos(u) * std::cos(v), radii.y() * std::sin(u) * std::cos(v), radii.z() * std::sin(v));
      return n.dot(e.pos + e.rot * local - plane.pos);
    };
    double best = INFINITY, bu = 0, bv = 0;
    for (int a = 0; a < 200; ++a)
      for (int b = 0; b <= 100; ++b) {
        const double u = 2 * M_PI * a / 200, v = -M_PI / 2 + M_PI * b / 100;
        if (height(u, v) < best) best = height(u, v), bu = u, bv = v;
      }
    for (double step = 0.01; step > 1e-9; step *= 0.5)
      for (int du = -1; du <= 1; ++du)
        for (int dv = -1; dv <= 1; ++dv)
          if (height(bu + du * step, bv + dv * step) < best) best = height(bu + du * step, bv + dv * step), bu += du * step, bv += dv * step;
    ContactPoint c[kMaxPairPoints];
    ASSERT_EQ(collide_plane_ellipsoid(plane, e, radii, kBigMargin, c), 1);
    EXPECT_NEAR(c[0].dist, best, 1e-9);
  }
}

TEST(Narrowphase, SphereBoxAgreesWithFclAndBoxBoxWithTheConstruction) {
  Rng rng(5);
  int face_contacts = 0;
  for (int i = 0; i < 200; ++i) {
    const GeomPose s = rng.pose(0.08), box = rng.pose(0.02);
    const double r = rng.uniform(0.01, 0.03);
    const Vector3d half(rng.uniform(0.01, 0.04), rng.uniform(0.01, 0.04), rng.uniform(0.01, 0.04));
    ContactPoint ours[kMaxPairPoints], ref[kMaxPairPoints];
    const int n = collide_sphere_box(s, r, box, half, kBigMargin, ours);
    fcl::Sphered sphere(r);
    fcl::Boxd fbox(2 * half.x(), 2 * half.y(), 2 * half.z());
    const int m = collide_fcl(sphere, s, fbox, box, kBigMargin, ref);
    ASSERT_EQ(n, 1);
    ASSERT_GE(m, 1);
    EXPECT_NEAR(ours[0].dist, ref[0].dist, 1e-6) << "pose " << i;
    EXPECT_GT(ours[0].normal.dot(ref[0].normal), 0.999) << "pose " << i;
  }
  // box-box near contact: a vertex of b pushed delta into a face of a
  for (int i = 0; i < 200; ++i) {
    const GeomPose a = rng.pose(0.02);
    GeomPose b = rng.pose(0.0);
    const Vector3d ha(rng.uniform(0.02, 0.05), rng.uniform(0.02, 0.05), rng.uniform(0.02, 0.05));
    // b smaller than a's faces, so b's deepest vertex always lies over the face
    const Vector3d hb(rng.uniform(0.004, 0.011), rng.uniform(0.004, 0.011), rng.uniform(0.004, 0.011));
    const int axis = i % 3;
    const Vector3d n = a.rot.col(axis) * (i % 2 ? 1.0 : -1.0);
    const double extent_b = hb.x() * std::abs(b.rot.col(0).dot(n)) + hb.y() * std::abs(b.rot.col(1).dot(n)) +
                            hb.z() * std::abs(b.rot.col(2).dot(n));
    const double delta = rng.uniform(1e-5, 2e-3);
    b.pos = a.pos + n * (ha[axis] + extent_b - delta);
    ContactPoint ours[kMaxPairPoints];
    const int nb = collide_box_box(a, ha, b, hb, 0.002, ours);
    if (nb < 0) continue;  // an edge-edge axis overlaps less: that case goes to FCL
    ASSERT_GE(nb, 1) << "pose " << i;
    double deepest = INFINITY;
    for (int k = 0; k < nb; ++k) deepest = std::min(deepest, ours[k].dist);
    EXPECT_NEAR(deepest, -delta, 1e-12) << "a vertex of b is delta inside the face, pose " << i;
    EXPECT_NEAR((ours[0].normal - n).norm(), 0, 1e-12);
    // (FCL 0.7's own box-box is not used: on these poses its depths were off by up to 1.6 mm)
    ++face_contacts;
  }
  EXPECT_GT(face_contacts, 150);
}

TEST(Narrowphase, EllipsoidCapsuleCullingBoundNeverExceedsTheDistance) {
  Rng rng(6);
  int tight = 0;
  for (int i = 0; i < 300; ++i) {
    const GeomPose e = rng.pose(0.02), c = rng.pose(0.12);
    const Vector3d radii(rng.uniform(0.02, 0.05), rng.uniform(0.02, 0.05), rng.uniform(0.02, 0.05));
    const double r = rng.uniform(0.005, 0.015), h = rng.uniform(0.0, 0.03);
    const double bound = ellipsoid_capsule_distance_bound(e, radii, c, r, h);
    fcl::Ellipsoidd fe(radii.x(), radii.y(), radii.z());
    fcl::Capsuled fc(r, 2 * h + 1e-9);
    ContactPoint p[kMaxPairPoints];
    if (collide_fcl(fe, e, fc, c, kBigMargin, p) < 1) continue;
    // culling only asks "can they be closer than a positive margin?": for separated pairs the
    // bound must not exceed the distance, and an overlapping pair must never look separated
    if (p[0].dist > 0) EXPECT_LE(bound, p[0].dist + 1e-6) << "pose " << i;
    else EXPECT_LE(bound, 0.0) << "overlapping, pose " << i;
    tight += bound > 0.5 * p[0].dist && p[0].dist > 0;
  }
  EXPECT_GT(tight, 50) << "the bound is useful, not only safe";
}

// The point of the ellipsoid with semi-axes `radii` at polar angle th and azimuth ph.
static Vector3d on_ellipsoid(const Vector3d& radii, double th, double ph) {
  return {radii.x() * std::sin(th) * std::cos(ph), radii.y() * std::sin(th) * std::sin(ph), radii.z() * std::cos(th)};
}

// The distance from x to the ellipsoid's surface by brute force: a grid over the angles, then
// two finer grids (1/20 of the step each time) about the best node.
static double surface_distance(const Vector3d& radii, const Vector3d& x) {
  double best = INFINITY, th0 = M_PI / 2, ph0 = 0, step_th = M_PI / 30, step_ph = 2 * M_PI / 60;
  for (int u = 0; u <= 30; ++u)
    for (int v = 0; v < 60; ++v) {
      const double d = (x - on_ellipsoid(radii, u * step_th, v * step_ph)).norm();
      if (d < best) best = d, th0 = u * step_th, ph0 = v * step_ph;
    }
  for (int level = 0; level < 2; ++level) {
    const double c_th = th0, c_ph = ph0;
    for (int u = -20; u <= 20; ++u)
      for (int v = -20; v <= 20; ++v) {
        const double th = c_th + u * step_th / 20, ph = c_ph + v * step_ph / 20;
        const double d = (x - on_ellipsoid(radii, th, ph)).norm();
        if (d < best) best = d, th0 = th, ph0 = ph;
      }
    step_th /= 20, step_ph /= 20;
  }
  return best;
}

TEST(Narrowphase, CapsuleEllipsoidIsTheTrueMinimumAndBoundsFclFromBelow) {
  Rng rng(8);
  int separated = 0, overlapping = 0, interior = 0, deep = 0, hard = 0;
  for (int i = 0; i < 600; ++i) {
    const GeomPose e = rng.pose(0.02), c = rng.pose(0.07);
    const Vector3d radii(rng.uniform(0.02, 0.05), rng.uniform(0.02, 0.05), rng.uniform(0.02, 0.05));
    const double r = rng.uniform(0.005, 0.015), h = i % 5 == 0 ? 0.0 : rng.uniform(0.005, 0.03);
    ContactPoint ours[kMaxPairPoints], ref[kMaxPairPoints];
    const int n = collide_capsule_ellipsoid(c, r, h, e, radii, kBigMargin, ours);
    if (n < 0) {
      ++hard;  // the axis enters the ellipsoid where a nearest surface point is not unique: check
               // that it really enters, by dense sampling
      bool inside = false;
      for (int k = 0; k <= 1000 && !inside; ++k) {
        const Vector3d x = e.rot.transpose() * (c.pos + (2 * k / 1000.0 - 1) * h * c.rot.col(2) - e.pos);
        inside = x.cwiseQuotient(radii).squaredNorm() <= 1 + 1e-9;
      }
      EXPECT_TRUE(inside) << "pose " << i;
      continue;
    }
    ASSERT_EQ(n, 1) << "pose " << i;
    const ContactPoint& p = ours[0];
    // the axis inside the ellipsoid (a deep overlap): the same conditions hold of the axis point
    // deepest inside, whose signed distance to the surface is the minimum over the axis
    const bool axis_inside = p.dist < -r;
    deep += axis_inside;
    // optimality, in the ellipsoid frame: the ellipsoid point y = pos + (dist/2) n lies on the
    // surface, -n is the outward surface normal there, and the axis point x = y - (dist + r) n is on the
    // segment, with the segment perpendicular to n unless x is an end
    const Vector3d nl = e.rot.transpose() * p.normal;
    const Vector3d y = e.rot.transpose() * (p.pos - e.pos) + 0.5 * p.dist * nl;
    const Vector3d x = y - (p.dist + r) * nl;
    EXPECT_NEAR(y.cwiseQuotient(radii).norm(), 1, 1e-11) << "pose " << i;
    const Vector3d grad = y.cwiseQuotient(radii.cwiseProduct(radii)).normalized();
    EXPECT_NEAR((grad + nl).norm(), 0, 1e-9) << "n points into the ellipsoid, pose " << i;
    const Vector3d a0 = e.rot.transpose() * (c.pos - h * c.rot.col(2) - e.pos);
    const Vector3d axis = e.rot.transpose() * c.rot.col(2);
    const double s = (x - a0).dot(axis);
    EXPECT_NEAR((x - a0 - s * axis).norm(), 0, 1e-11) << "on the axis line, pose " << i;
    EXPECT_GE(s, -1e-11);
    EXPECT_LE(s, 2 * h + 1e-11);
    if (s > 1e-9 && s < 2 * h - 1e-9) {
      // (a deep point may sit on a kink, where the nearest surface point jumps: checked below)
      if (!axis_inside) {
        EXPECT_NEAR(nl.dot(axis), 0, 1e-9) << "interior minimum, pose " << i;
      }
      ++interior;
    } else if (h > 0) {
      // at an end the distance must grow into the segment: n (axis -> ellipsoid) leans outwards
      EXPECT_LE(s < h ? nl.dot(axis) : -nl.dot(axis), 1e-9) << "end minimum, pose " << i;
    }
    // brute force on a few poses: the distance between sampled axis points and a surface grid
    // can only be above the true one, and is within the grid's second-order error of it
    if (i < 20 && !axis_inside) {
      double brute = INFINITY;
      for (int k = 0; k <= 40; ++k) {
        const Vector3d xk = a0 + (2 * h * k / 40.0) * axis;
        for (int u = 0; u <= 60; ++u)
          for (int v = 0; v < 120; ++v) brute = std::min(brute, (xk - on_ellipsoid(radii, M_PI * u / 60, 2 * M_PI * v / 120)).norm() - r);
      }
      EXPECT_LE(p.dist, brute + 1e-12) << "pose " << i;
      EXPECT_LT(brute - p.dist, 2e-4) << "pose " << i;
    }
    // every deep pose: the signed distance (negative inside) of sampled axis points to the
    // surface, each by a grid refined twice about its best node (a point near the surface sees
    // the nearest coarse node far off to the side); the axis sampled at 101 points, then at 41
    // about the best of them (the signed distance is convex along the axis but has kinks where
    // the nearest surface point jumps, so the sampling, not a derivative, finds its minimum)
    if (axis_inside) {
      const auto signed_distance = [&](double s_axis) {
        const Vector3d xk = a0 + s_axis * axis;
        const double nearest = surface_distance(radii, xk);
        return (xk.cwiseQuotient(radii).squaredNorm() < 1 ? -nearest : nearest) - r;
      };
      double brute = INFINITY, s_best = 0;
      for (int k = 0; k <= 100; ++k) {
        const double sk = 2 * h * k / 100.0, dk = signed_distance(sk);
        if (dk < brute) brute = dk, s_best = sk;
      }
      for (int k = -20; k <= 20; ++k)
        brute = std::min(brute, signed_distance(std::clamp(s_best + 2 * h * k / 2000.0, 0.0, 2 * h)));
      EXPECT_LT(std::abs(brute - p.dist), 1e-4) << "pose " << i << ": ours " << p.dist << ", sampled " << brute;
    }
    // FCL's GJK on separated pairs: its witness points realize its distance, so it can only be
    // above the true one. GJK converges slowly on curved shapes: FCL stops up to 0.11 mm above
    // (and its EPA depths on the overlapping pairs are off by up to 1.9 mm, so they are not used)
    fcl::Capsuled fc(r, 2 * h + 1e-12);
    fcl::Ellipsoidd fe(radii.x(), radii.y(), radii.z());
    ASSERT_GE(collide_fcl(fc, c, fe, e, kBigMargin, ref), 1);
    if (ref[0].dist > 0) {
      EXPECT_LE(p.dist, ref[0].dist + 1e-12) << "pose " << i;
      EXPECT_LT(ref[0].dist - p.dist, 2e-4) << "pose " << i;
      ++separated;
    } else {
      ++overlapping;
    }
  }
  EXPECT_GT(separated, 200);
  EXPECT_GT(overlapping, 10);
  EXPECT_GT(interior, 50);
  EXPECT_GT(deep, 5);
  EXPECT_EQ(hard, 0) << "random poses never put the axis where the nearest surface point is not unique";
}

TEST(Narrowphase, EllipsoidBoxIsExactOverFacesAndEdgesAndElsewhereDefers) {
  Rng rng(9);
  int constructed = 0, face = 0, edge = 0, deferred = 0, culled = 0;
  for (int i = 0; i < 1000; ++i) {
    const GeomPose box = rng.pose(0.05);
    const Vector3d half(rng.uniform(0.02, 0.06), rng.uniform(0.01, 0.06), rng.uniform(0.02, 0.06));
    const Vector3d radii(rng.uniform(0.02, 0.04), rng.uniform(0.02, 0.04), rng.uniform(0.02, 0.05));
    GeomPose e = rng.pose(0.0);
    ContactPoint ours[kMaxPairPoints], ref[kMaxPairPoints];
    // constructed: the extreme point towards a random face, placed over the face at gap delta
    const int axis = i % 3;
    const double side = i % 2 ? 1.0 : -1.0;
    Vector3d n_local = Vector3d::Zero();
    n_local[axis] = side;
    const Vector3d m = e.rot.transpose() * (box.rot * n_local);  // face normal, ellipsoid frame
    const Vector3d extreme = -radii.cwiseProduct(radii).cwiseProduct(m) / std::sqrt(m.dot(radii.cwiseProduct(radii).cwiseProduct(m)));
    Vector3d foot(rng.uniform(-half.x(), half.x()), rng.uniform(-half.y(), half.y()), rng.uniform(-half.z(), half.z()));
    foot[axis] = side * half[axis];
    const double delta = rng.uniform(-2e-3, 5e-3);
    e.pos = box.pos + box.rot * (foot + delta * n_local) - e.rot * extreme;
    ASSERT_EQ(collide_box_ellipsoid(box, half, e, radii, 0.01, ours), 1) << "pose " << i;
    EXPECT_NEAR(ours[0].dist, delta, 1e-12) << "pose " << i;
    EXPECT_NEAR((ours[0].normal - box.rot * n_local).norm(), 0, 1e-12);
    EXPECT_NEAR((ours[0].pos - (box.pos + box.rot * (foot + 0.5 * delta * n_local))).norm(), 0, 1e-12);
    ++constructed;
    // random poses: a face or edge contact is never farther than FCL's (FCL's GJK can only be above the
    // true distance, by up to 0.11 mm on curved shapes); a cull only when FCL agrees it is far
    const Vector3d reach = half + Vector3d::Constant(radii.maxCoeff() + 0.005);
    e.pos = box.pos + box.rot * Vector3d(rng.uniform(-reach.x(), reach.x()), rng.uniform(-reach.y(), reach.y()),
                                         rng.uniform(-reach.z(), reach.z()));
    fcl::Boxd fb(2 * half.x(), 2 * half.y(), 2 * half.z());
    fcl::Ellipsoidd fe(radii.x(), radii.y(), radii.z());
    const double margin = 0.01;
    const int k = collide_box_ellipsoid(box, half, e, radii, margin, ours);
    const int nref = collide_fcl(fb, box, fe, e, kBigMargin, ref);
    ASSERT_GE(nref, 1);
    if (k == 0) {
      EXPECT_GE(ref[0].dist, margin - 1e-12) << "pose " << i;
      ++culled;
    } else if (k < 0) {
      ++deferred;
    } else if (ref[0].dist > 0) {
      EXPECT_LE(ours[0].dist, ref[0].dist + 1e-12) << "pose " << i;
      EXPECT_LT(ref[0].dist - ours[0].dist, 2e-4) << "pose " << i;
      // and it is the true minimum: the optimality conditions of both sets hold at its points
      // (FCL's normals are too rough to compare at small gaps)
      const ContactPoint& p = ours[0];
      const Vector3d y = e.rot.transpose() * (p.pos + 0.5 * p.dist * p.normal - e.pos);
      EXPECT_NEAR(y.cwiseQuotient(radii).norm(), 1, 1e-11) << "on the ellipsoid, pose " << i;
      const Vector3d outward = y.cwiseQuotient(radii.cwiseProduct(radii)).normalized();
      EXPECT_NEAR((e.rot * outward + p.normal).norm(), 0, 1e-9) << "the ellipsoid's normal, pose " << i;
      const Vector3d x = box.rot.transpose() * (p.pos - 0.5 * p.dist * p.normal - box.pos);
      const Vector3d u = box.rot.transpose() * p.normal;
      EXPECT_NEAR((x.cwiseAbs() - half).maxCoeff(), 0, 1e-11) << "on the box, pose " << i;
      for (int j = 0; j < 3; ++j) {
        if (std::abs(x[j]) >= half[j] - 1e-11) EXPECT_GE(x[j] > 0 ? u[j] : -u[j], -1e-9) << "pose " << i;
        else EXPECT_NEAR(u[j], 0, 1e-9) << "in the box's normal cone, pose " << i;
      }
      ++(p.feature < 6 ? face : edge);
    } else {
      EXPECT_LE(ours[0].dist, 0) << "a positive distance is certified: never for an overlapping pair, pose " << i;
    }
  }
  EXPECT_EQ(constructed, 1000);
  EXPECT_GT(face, 50);
  EXPECT_GT(edge, 50);
  EXPECT_GT(deferred, 20);
  EXPECT_GT(culled, 50);
}

// The engine's state is float: a geom's rotation reaches the narrow phase with its columns
// orthonormal only to ~1e-7. Separated pairs over an edge are still answered here, as with exact
// rotations, and agree with FCL on the same poses; only overlaps over an edge or corner defer.
TEST(Narrowphase, EllipsoidBoxAnswersPosesFromAFloatStateAsExactOnes) {
  Rng rng(21);
  auto float_pose = [&](double s) {
    GeomPose p = rng.pose(s);
    for (int i = 0; i < 9; ++i) p.rot.data()[i] = double(float(p.rot.data()[i]));
    return p;
  };
  const Vector3d half(0.011, 0.0111, 0.025), radii(0.03, 0.03, 0.04);  // a palm box and the egg
  const double margin = 0.005;
  fcl::Boxd fb(2 * half.x(), 2 * half.y(), 2 * half.z());
  fcl::Ellipsoidd fe(radii.x(), radii.y(), radii.z());
  int near = 0, answered = 0;
  for (int i = 0; i < 3000; ++i) {
    const GeomPose box = float_pose(0.0);
    GeomPose e = float_pose(0.0);
    const Vector3d reach = half + Vector3d::Constant(radii.maxCoeff() + margin);
    e.pos = box.rot * Vector3d(rng.uniform(-reach.x(), reach.x()), rng.uniform(-reach.y(), reach.y()),
                               rng.uniform(-reach.z(), reach.z()));
    ContactPoint ours[kMaxPairPoints], ref[kMaxPairPoints];
    ASSERT_GE(collide_fcl(fb, box, fe, e, kBigMargin, ref), 1);
    if (!(ref[0].dist > 0 && ref[0].dist < margin)) continue;
    ++near;
    const int k = collide_box_ellipsoid(box, half, e, radii, margin, ours);
    if (k < 0) continue;
    ++answered;
    ASSERT_EQ(k, 1) << "pose " << i << ": FCL has it at " << ref[0].dist;
    // FCL's GJK is above the true distance (the test above); both read the same slightly non-rigid
    // poses, so they agree only to ~1e-7 of the shapes' 5 cm
    EXPECT_LE(ours[0].dist, ref[0].dist + 1e-8) << "pose " << i;
    EXPECT_LT(ref[0].dist - ours[0].dist, 2e-4) << "pose " << i;
  }
  EXPECT_GT(near, 300);
  EXPECT_GE(answered, near - near / 100) << "of " << near << " separated pairs within the margin";
}

TEST(Narrowphase, CapsuleBoxAgreesWithFclAndRestsOnTwoPoints) {
  Rng rng(7);
  int separated = 0;
  for (int i = 0; i < 300; ++i) {
    const GeomPose c = rng.pose(0.1), box = rng.pose(0.02);
    const double r = rng.uniform(0.005, 0.02), h = rng.uniform(0.005, 0.05);
    const Vector3d half(rng.uniform(0.01, 0.05), rng.uniform(0.01, 0.05), rng.uniform(0.01, 0.05));
    ContactPoint ours[kMaxPairPoints], ref[kMaxPairPoints];
    const int n = collide_capsule_box(c, r, h, box, half, kBigMargin, ours);
    fcl::Capsuled fc(r, 2 * h);
    fcl::Boxd fb(2 * half.x(), 2 * half.y(), 2 * half.z());
    if (collide_fcl(fc, c, fb, box, kBigMargin, ref) < 1 || ref[0].dist <= 0) continue;
    ++separated;
    ASSERT_GE(n, 1);
    double closest = INFINITY;
    for (int k = 0; k < n; ++k) closest = std::min(closest, ours[k].dist);
    // brute force: the exact point-box distance at dense samples of the segment
    double brute = INFINITY;
    for (int k = 0; k <= 20000; ++k) {
      const Vector3d q = box.rot.transpose() * (c.pos + (-1 + 2 * k / 20000.0) * h * c.rot.col(2) - box.pos);
      brute = std::min(brute, (q - q.cwiseMax(-half).cwiseMin(half)).norm() - r);
    }
    EXPECT_NEAR(closest, brute, 1e-7) << "separation, pose " << i;
    EXPECT_LE(closest, brute + 1e-12) << "the exact minimum is below any sample";
    EXPECT_NEAR(closest, ref[0].dist, 1e-3 * ref[0].dist + 1e-5) << "FCL's GJK (tolerance-limited), pose " << i;
  }
  EXPECT_GT(separated, 100);
  // overlapping pairs, the capsule's axis crossing the box too: the deepest point against the
  // signed distance (largest face distance inside) at dense samples
  int axis_inside = 0;
  for (int i = 0; i < 300; ++i) {
    const GeomPose c = rng.pose(0.03), box = rng.pose(0.005);
    const double r = rng.uniform(0.005, 0.02), h = rng.uniform(0.005, 0.05);
    const Vector3d half(rng.uniform(0.01, 0.05), rng.uniform(0.01, 0.05), rng.uniform(0.01, 0.05));
    ContactPoint ours[kMaxPairPoints];
    const int n = collide_capsule_box(c, r, h, box, half, kBigMargin, ours);
    ASSERT_GE(n, 1);
    double closest = INFINITY;
    for (int k = 0; k < n; ++k) closest = std::min(closest, ours[k].dist);
    // the signed distance is convex along the axis: the best of dense samples brackets its
    // minimum, which a golden-section search in the bracket then finds to rounding
    auto signed_distance = [&](double s) {
      const Vector3d q = box.rot.transpose() * (c.pos + s * h * c.rot.col(2) - box.pos);
      const Vector3d excess = q.cwiseAbs() - half;
      return (excess.maxCoeff() > 0 ? excess.cwiseMax(0.0).norm() : excess.maxCoeff()) - r;
    };
    constexpr int kSamples = 2000;
    int best = 0;
    for (int k = 1; k <= kSamples; ++k)
      if (signed_distance(-1 + 2.0 * k / kSamples) < signed_distance(-1 + 2.0 * best / kSamples)) best = k;
    double lo = -1 + 2.0 * std::max(best - 1, 0) / kSamples, hi = -1 + 2.0 * std::min(best + 1, kSamples) / kSamples;
    for (int it = 0; it < 200; ++it) {
      const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
      if (signed_distance(m1) < signed_distance(m2)) hi = m2;
      else lo = m1;
    }
    const double exact = signed_distance(0.5 * (lo + hi));
    EXPECT_NEAR(closest, exact, 1e-12) << "signed distance, pose " << i;
    axis_inside += exact + r < 0;
  }
  EXPECT_GT(axis_inside, 50);
  // a pen-like capsule lying on a table top, 0.1 mm deep: two points, one at each end
  const GeomPose table{Vector3d(0, 0, 0.3), Eigen::Matrix3d::Identity()};
  const GeomPose pen{Vector3d(0.02, 0.01, 0.6 + 0.011 - 1e-4), Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitX()).toRotationMatrix()};
  ContactPoint p[kMaxPairPoints];
  ASSERT_EQ(collide_capsule_box(pen, 0.011, 0.15, table, Vector3d(0.25, 0.5, 0.3), 0.002, p), 2);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(p[k].dist, -1e-4, 1e-12);
    EXPECT_NEAR((p[k].normal + Vector3d::UnitZ()).norm(), 0, 1e-12) << "capsule -> box is down";
  }
  EXPECT_NEAR(std::abs(p[0].pos.y() - p[1].pos.y()), 0.3, 1e-9) << "the two ends";
}

TEST(Narrowphase, StackedBoxesGiveAFourPointFaceManifold) {
  const GeomPose lower{Vector3d(0, 0, 0), Eigen::Matrix3d::Identity()};
  const GeomPose upper{Vector3d(0.003, -0.002, 0.05 - 1e-4),
                       Eigen::AngleAxisd(0.3, Vector3d::UnitZ()).toRotationMatrix()};
  ContactPoint c[kMaxPairPoints];
  const int n = collide_box_box(lower, Vector3d(0.05, 0.05, 0.025), upper, Vector3d(0.03, 0.03, 0.025), 0.002, c);
  ASSERT_EQ(n, 4);
  for (int k = 0; k < n; ++k) {
    EXPECT_NEAR(c[k].dist, -1e-4, 1e-12);
    EXPECT_NEAR((c[k].normal - Vector3d::UnitZ()).norm(), 0, 1e-12);
  }
}

TEST(ModelErrors, DegenerateShapesAndNonConvexMeshesAreRejected) {
  ModelBuilder b;
  BodySpec s;
  s.name = "body";
  s.joint.type = JointType::kFree;
  s.mass = 1;
  s.inertia = {0.01, 0.01, 0.01, 0, 0, 0};
  const int body = b.add_body(s);
  auto expect_error = [&](GeomSpec g, const std::string& what) {
    g.body = body;
    try {
      b.add_geom(g);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find(g.name), std::string::npos) << e.what();
    }
  };
  GeomSpec g;
  g.name = "zero_sphere";
  g.type = GeomType::kSphere;
  expect_error(g, "zero radius");
  g.name = "flat_box";
  g.type = GeomType::kBox;
  g.size = {0.1, 0.0, 0.1};
  expect_error(g, "zero-size box");
  g.name = "thin_capsule";
  g.type = GeomType::kCapsule;
  g.size = {0.0, 0.1, 0};
  expect_error(g, "zero-radius capsule");

  MeshData empty;
  empty.file = "empty.obj";
  g.name = "empty_mesh";
  g.type = GeomType::kMesh;
  g.mesh = b.add_mesh(empty);
  expect_error(g, "empty mesh");

  // a unit cube with one top corner pushed down into the body: a dent, not convex
  MeshData dented;
  dented.file = "dented.obj";
  for (int k = 0; k < 8; ++k) dented.vertices.push_back({double(k & 1), double((k >> 1) & 1), double((k >> 2) & 1)});
  dented.vertices[7] = {0.6, 0.6, 0.4};
  const int quads[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& q : quads) {
    dented.faces.push_back({q[0], q[1], q[2]});
    dented.faces.push_back({q[0], q[2], q[3]});
  }
  g.name = "dented_mesh";
  g.size = {1, 1, 1};  // mesh scale
  g.mesh = b.add_mesh(dented);
  try {
    b.add_geom(g);
    ADD_FAILURE() << "accepted a non-convex mesh";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("not convex"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("dented.obj"), std::string::npos) << e.what();
  }
  dented.vertices[7] = {1, 1, 1};  // the plain cube is fine
  g.name = "cube_mesh";
  g.mesh = b.add_mesh(dented);
  EXPECT_NO_THROW(b.add_geom(g));
}

}  // namespace
}  // namespace safehands
