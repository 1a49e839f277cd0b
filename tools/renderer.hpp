// A small CPU ray caster for pictures of scenes: every collision geom of a Model at one env's
// state (sphere, capsule, cylinder, box, ellipsoid, convex mesh, plane), Lambert shading with one
// shadowing light, colours by geom tag, a checkered ground. Written to PNG with libpng.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "engine/data.hpp"

namespace safehands {

struct Camera {
  std::array<double, 3> eye{1, -1, 1};
  std::array<double, 3> target{0, 0, 0.5};
  double fov_deg = 40;
};

struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  // [height x width x 3]
};

// Renders env 0 of `d` (forward_kinematics must have run), 2x2 supersampled.
Image render(const Model& m, const Data<double>& d, const Camera& camera, int width, int height);

// A camera that looks at the geoms' bounding sphere (planes excluded) from direction `from`.
Camera fit_camera(const Model& m, const Data<double>& d, std::array<double, 3> from, double fov_deg = 35);

// The colour a geom is drawn in (by its tag: handles, door, table, object, pen, fingertips...).
std::array<double, 3> geom_color(const GeomSpec& g);

// Writes an 8-bit RGB PNG; throws std::runtime_error naming the file on failure.
void write_png(const std::string& path, const Image& image);

}  // namespace safehands
