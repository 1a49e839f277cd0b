// The ranges a model's numbers must lie in; ModelBuilder refuses others with a ModelError naming
// the body, joint, geom or actuator (docs/design.md section 8). They are wide, ten orders of
// magnitude around a hand, and keep every product the engine forms (in float lanes too) finite:
// a 1e308 origin or a 1e-300 mass is accepted by a parser but makes the state non-finite on the
// first step.
#pragma once

#include <array>
#include <string>

#include "engine/model.hpp"

namespace safehands {

inline constexpr double kMaxModelLength = 1e3;    // m: |positions|, |com|, sizes, mesh coordinates
inline constexpr double kMinGeomSize = 1e-6;      // m: radii, half-lengths, half-extents
inline constexpr double kMinBodyMass = 1e-6;      // kg, for bodies with mass (0: a massless frame)
inline constexpr double kMaxBodyMass = 1e6;       // kg
inline constexpr double kMinPrincipalInertia = 1e-15, kMaxPrincipalInertia = 1e6;  // kg m^2
inline constexpr double kMaxJointCoefficient = 1e6;  // damping, armature, friction; link damping (1/s)
inline constexpr double kMaxActuatorGain = 1e9;      // kp (N m/rad or N/m), kd
inline constexpr double kMaxCouplingCoefficient = 1e6;

// A collision mesh is a convex hull, and hulls for contact are small: PhysX cooks convex meshes
// to at most 255 vertices by default (PxConvexMeshDesc::vertexLimit). A closed triangulated hull
// of V vertices has 2 V - 4 triangles. Larger meshes are refused before validation, whose cost
// is vertices x faces.
inline constexpr int kMaxMeshVertices = 4096;
inline constexpr int kMaxMeshFaces = 2 * kMaxMeshVertices;

// Checks that a body's mass properties are physical (finite, within the ranges above, positive
// definite inertia obeying the triangle inequality); throws ModelError naming `where`.
void validate_mass_properties(const std::string& where, double mass, const std::array<double, 6>& inertia);

// Checks that a mesh is a closed convex surface: within the limits above, every vertex on a
// face, every edge shared by exactly two triangles (FCL walks the hull's vertex neighbours to
// find support points, which needs the whole surface), no vertex on the outer side of any
// face's plane. Throws ModelError naming `where`.
void validate_convex_mesh(const std::string& where, const MeshData& mesh);

}  // namespace safehands
