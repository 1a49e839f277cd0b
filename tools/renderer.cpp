#include "tools/renderer.hpp"

#include <png.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "collision/contact_model.hpp"

namespace safehands {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kNoHit = std::numeric_limits<double>::infinity();

struct Ray {
  Vector3d o, d;  // origin, unit direction
};

struct Hit {
  double t = kNoHit;
  Vector3d n;  // world normal
  int geom = -1;
};

// A geom placed in the world, with what the intersection routines need.
struct Placed {
  GeomSpec g;
  Vector3d pos;
  Matrix3d rot;
  double rbound;                            // bounding sphere (inf for planes)
  std::vector<Eigen::Vector4d> planes;      // convex mesh: outward face planes n.x = d (local)
  Vector3d color;
};

// Ray-sphere in local coordinates; smallest t > eps.
bool hit_sphere(const Vector3d& o, const Vector3d& d, const Vector3d& c, double r, double& t) {
  const Vector3d oc = o - c;
  const double b = oc.dot(d), cc = oc.squaredNorm() - r * r;
  const double disc = b * b - cc;
  if (disc < 0) return false;
  const double s = std::sqrt(disc);
  t = -b - s;
  if (t < 1e-9) t = -b + s;
  return t >= 1e-9;
}

// Local-frame intersection of each shape type; n_local is the outward normal.
bool intersect_local(const Placed& p, const Vector3d& o, const Vector3d& d, double& t, Vector3d& n) {
  const GeomSpec& g = p.g;
  const Vector3d s(g.size[0], g.size[1], g.size[2]);
  switch (g.type) {
    case GeomType::kPlane: {
      if (std::abs(d.z()) < 1e-12) return false;
      t = -o.z() / d.z();
      n = Vector3d::UnitZ();
      return t > 1e-9;
    }
    case GeomType::kSphere:
      if (!hit_sphere(o, d, Vector3d::Zero(), s[0], t)) return false;
      n = (o + t * d).normalized();
      return true;
    case GeomType::kEllipsoid: {
      const Vector3d os = o.cwiseQuotient(s), ds = d.cwiseQuotient(s);
      const double a = ds.squaredNorm(), b = os.dot(ds), c = os.squaredNorm() - 1;
      const double disc = b * b - a * c;
      if (disc < 0) return false;
      t = (-b - std::sqrt(disc)) / a;
      if (t < 1e-9) return false;
      n = (o + t * d).cwiseQuotient(s.cwiseProduct(s)).normalized();
      return true;
    }
    case GeomType::kCapsule:
    case GeomType::kCylinder: {
      const double r = s[0], h = s[1];
      double best = kNoHit;
      // the side: x^2 + y^2 = r^2 with |z| <= h
      const double a = d.x() * d.x() + d.y() * d.y(), b = o.x() * d.x() + o.y() * d.y();
      const double c = o.x() * o.x() + o.y() * o.y() - r * r;
      if (a > 1e-14) {
        const double disc = b * b - a * c;
        if (disc >= 0) {
          const double ts = (-b - std::sqrt(disc)) / a;
          const double z = o.z() + ts * d.z();
          if (ts > 1e-9 && std::abs(z) <= h) {
            best = ts;
            n = Vector3d(o.x() + ts * d.x(), o.y() + ts * d.y(), 0).normalized();
          }
        }
      }
      for (double zc : {-h, h}) {
        double tc;
        if (g.type == GeomType::kCapsule) {
          if (hit_sphere(o, d, Vector3d(0, 0, zc), r, tc) && tc < best) {
            best = tc;
            n = (o + tc * d - Vector3d(0, 0, zc)).normalized();
          }
        } else if (std::abs(d.z()) > 1e-12) {
          tc = (zc - o.z()) / d.z();
          const Vector3d q = o + tc * d;
          if (tc > 1e-9 && tc < best && q.x() * q.x() + q.y() * q.y() <= r * r) {
            best = tc;
            n = Vector3d(0, 0, zc > 0 ? 1 : -1);
          }
        }
      }
      t = best;
      return best < kNoHit;
    }
    case GeomType::kBox:
    case GeomType::kMesh: {
      // convex polytope: Cyrus-Beck over its face planes (a box is six of them)
      double t_in = -kNoHit, t_out = kNoHit;
      Vector3d n_in = Vector3d::Zero();
      auto clip = [&](const Vector3d& pn, double pd) {
        const double denom = pn.dot(d), dist = pd - pn.dot(o);
        if (std::abs(denom) < 1e-14) return dist >= 0;
        const double tp = dist / denom;
        if (denom < 0) {
          if (tp > t_in) t_in = tp, n_in = pn;
        } else {
          t_out = std::min(t_out, tp);
        }
        return t_in <= t_out;
      };
      if (g.type == GeomType::kBox) {
        for (int k = 0; k < 3; ++k)
          for (double sg : {-1.0, 1.0}) {
            Vector3d pn = Vector3d::Zero();
            pn[k] = sg;
            if (!clip(pn, s[k])) return false;
          }
      } else {
        for (const Eigen::Vector4d& pl : p.planes)
          if (!clip(pl.head<3>(), pl[3])) return false;
      }
      if (t_in < 1e-9 || t_in > t_out) return false;
      t = t_in;
      n = n_in;
      return true;
    }
  }
  return false;
}

Hit trace(const std::vector<Placed>& scene, const Ray& ray, double t_max = kNoHit) {
  Hit best;
  best.t = t_max;
  for (int i = 0; i < static_cast<int>(scene.size()); ++i) {
    const Placed& p = scene[i];
    if (std::isfinite(p.rbound)) {
      double tb;
      const Vector3d oc = ray.o - p.pos;
      const double b = oc.dot(ray.d), disc = b * b - (oc.squaredNorm() - p.rbound * p.rbound);
      if (disc < 0) continue;
      tb = -b + std::sqrt(disc);
      if (tb < 1e-9) continue;
    }
    const Vector3d o = p.rot.transpose() * (ray.o - p.pos), d = p.rot.transpose() * ray.d;
    double t;
    Vector3d n;
    if (intersect_local(p, o, d, t, n) && t < best.t) {
      best.t = t;
      best.n = p.rot * n;
      best.geom = i;
    }
  }
  return best;
}

Vector3d tag_color(const GeomSpec& g) {
  const std::array<double, 3> c = geom_color(g);
  return {c[0], c[1], c[2]};
}
}  // namespace

std::array<double, 3> geom_color(const GeomSpec& g) {
  if (g.tag == "handle") return {0.15, 0.15, 0.18};
  if (g.tag == "door") return {0.62, 0.42, 0.24};
  if (g.tag == "frame") return {0.45, 0.30, 0.18};
  if (g.tag == "table") return {0.55, 0.55, 0.6};
  if (g.tag == "object") return {0.95, 0.55, 0.15};
  if (g.tag == "pen_body") return {0.15, 0.35, 0.8};
  if (g.tag == "pen_cap") return {0.85, 0.15, 0.15};
  if (g.tag == "fingertip") return {0.85, 0.65, 0.55};
  if (g.tag == "forearm") return {0.35, 0.35, 0.38};
  return {0.80, 0.66, 0.58};  // the hands
}

namespace {

std::vector<Placed> place(const Model& m, const Data<double>& d) {
  std::vector<Placed> out;
  for (int gi = 0; gi < m.ngeom; ++gi) {
    const GeomSpec g = m.geom_spec(gi);
    Placed p;
    p.g = g;
    Matrix3d R;
    Vector3d x;
    for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = d.xmat.get(0, 9 * g.body + i);
    for (int i = 0; i < 3; ++i) x[i] = d.xpos.get(0, 3 * g.body + i);
    const Eigen::Quaterniond q(g.quat[0], g.quat[1], g.quat[2], g.quat[3]);
    p.pos = x + R * Vector3d(g.pos[0], g.pos[1], g.pos[2]);
    p.rot = R * q.toRotationMatrix();
    p.color = tag_color(g);
    p.rbound = geom_bounding_radius(m, g);
    if (g.type == GeomType::kMesh) {
      const MeshData& mesh = m.meshes[g.mesh];
      Vector3d centroid = Vector3d::Zero();
      for (const Vec3d& v : mesh.vertices) centroid += Vector3d(v[0], v[1], v[2]);
      centroid /= static_cast<double>(mesh.vertices.size());
      for (const auto& f : mesh.faces) {
        const Vector3d a(mesh.vertices[f[0]][0], mesh.vertices[f[0]][1], mesh.vertices[f[0]][2]);
        const Vector3d b(mesh.vertices[f[1]][0], mesh.vertices[f[1]][1], mesh.vertices[f[1]][2]);
        const Vector3d c(mesh.vertices[f[2]][0], mesh.vertices[f[2]][1], mesh.vertices[f[2]][2]);
        Vector3d n = (b - a).cross(c - a);
        if (n.norm() < 1e-15) continue;
        n.normalize();
        if (n.dot(a - centroid) < 0) n = -n;  // outward, whatever the file's winding
        p.planes.emplace_back(n.x(), n.y(), n.z(), n.dot(a));
      }
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace

Camera fit_camera(const Model& m, const Data<double>& d, std::array<double, 3> from, double fov_deg) {
  const std::vector<Placed> scene = place(m, d);
  Vector3d lo = Vector3d::Constant(kNoHit), hi = Vector3d::Constant(-kNoHit);
  for (const Placed& p : scene) {
    if (!std::isfinite(p.rbound) || p.g.tag == "table") continue;
    lo = lo.cwiseMin(p.pos - Vector3d::Constant(p.rbound));
    hi = hi.cwiseMax(p.pos + Vector3d::Constant(p.rbound));
  }
  const Vector3d centre = 0.5 * (lo + hi);
  const double radius = 0.5 * (hi - lo).norm();
  // the box diagonal overstates the extent of elongated scenes: come in closer than the sphere
  const double dist = 0.65 * radius / std::sin(0.5 * fov_deg * M_PI / 180);
  const Vector3d eye = centre + dist * Vector3d(from[0], from[1], from[2]).normalized();
  Camera c;
  c.eye = {eye.x(), eye.y(), eye.z()};
  c.target = {centre.x(), centre.y(), centre.z()};
  c.fov_deg = fov_deg;
  return c;
}

Image render(const Model& m, const Data<double>& d, const Camera& camera, int width, int height) {
  const std::vector<Placed> scene = place(m, d);
  const Vector3d eye(camera.eye[0], camera.eye[1], camera.eye[2]);
  const Vector3d forward = (Vector3d(camera.target[0], camera.target[1], camera.target[2]) - eye).normalized();
  const Vector3d right = forward.cross(Vector3d::UnitZ()).normalized();
  const Vector3d up = right.cross(forward);
  const double half = std::tan(0.5 * camera.fov_deg * M_PI / 180);
  const Vector3d light = Vector3d(0.4, -0.3, 1.0).normalized();
  const Vector3d sky(0.93, 0.95, 0.98);
  Image img;
  img.width = width;
  img.height = height;
  img.rgb.assign(static_cast<size_t>(width) * height * 3, 0);
  constexpr int kSub = 2;
#pragma omp parallel for schedule(dynamic, 8)
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      Vector3d acc = Vector3d::Zero();
      for (int sy = 0; sy < kSub; ++sy)
        for (int sx = 0; sx < kSub; ++sx) {
          const double u = (2 * (x + (sx + 0.5) / kSub) / width - 1) * half * width / height;
          const double v = (1 - 2 * (y + (sy + 0.5) / kSub) / height) * half;
          const Ray ray{eye, (forward + u * right + v * up).normalized()};
          const Hit hit = trace(scene, ray);
          if (hit.geom < 0) {
            acc += sky;
            continue;
          }
          const Placed& p = scene[hit.geom];
          Vector3d n = hit.n;
          if (n.dot(ray.d) > 0) n = -n;
          const Vector3d point = ray.o + hit.t * ray.d;
          Vector3d color = p.color;
          if (p.g.type == GeomType::kPlane) {  // a 10 cm checkerboard
            const int cx = static_cast<int>(std::floor(point.x() / 0.1)), cy = static_cast<int>(std::floor(point.y() / 0.1));
            color = ((cx + cy) & 1) ? Vector3d(0.78, 0.78, 0.76) : Vector3d(0.88, 0.88, 0.86);
          }
          const bool shadowed = trace(scene, {point + 1e-6 * n, light}).geom >= 0;
          const double diffuse = shadowed ? 0 : std::max(0.0, n.dot(light));
          acc += color * (0.35 + 0.65 * diffuse);
        }
      acc /= kSub * kSub;
      for (int c = 0; c < 3; ++c)
        img.rgb[(static_cast<size_t>(y) * width + x) * 3 + c] =
            static_cast<unsigned char>(std::lround(255 * std::clamp(acc[c], 0.0, 1.0)));
    }
  }
  return img;
}

void write_png(const std::string& path, const Image& image) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    throw std::runtime_error(path + ": PNG encoding failed");
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, image.width, image.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, const_cast<png_bytep>(image.rgb.data() + static_cast<size_t>(y) * image.width * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0) throw std::runtime_error(path + ": write failed");
}

}  // namespace safehands
