#pragma once
// Triangle meshes: procedural shapes and simple geometric queries. Mesh files are read by mesh_io.hpp.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace tactex {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;   // m, in the mesh's own frame
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside

  bool empty() const { return triangles.empty(); }
  /// Empty when usable; otherwise what is wrong (no triangles, index out of range, NaN vertex...).
  std::string validate() const;
};

struct Aabb {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Vector3d extent() const { return max - min; }
};

Aabb bounds(const TriangleMesh& mesh);
/// Signed volume (m^3) by the divergence theorem; positive for a closed, outward-oriented mesh.
double signedVolume(const TriangleMesh& mesh);
double surfaceArea(const TriangleMesh& mesh);
/// Centroid of the enclosed volume for a closed mesh; the area-weighted surface centroid when the
/// mesh encloses (almost) no volume.
Eigen::Vector3d centroid(const TriangleMesh& mesh);
/// Rigid-body mass properties of a solid of uniform density with this closed surface.
struct MassProperties {
  double mass = 0.0;                                  // kg
  Eigen::Vector3d center = Eigen::Vector3d::Zero();   // m, mesh frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // kg m^2, about `center`, mesh-frame axes
};
/// Exact for a closed, outward-oriented mesh (volume integrals over signed tetrahedra, Tonon 2004);
/// for a mesh enclosing no volume (open scans), the solid box of its bounding box.
MassProperties massProperties(const TriangleMesh& mesh, double mass);

/// True when every edge is shared by exactly two triangles with opposite orientation.
bool isClosedManifold(const TriangleMesh& mesh);

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& T);
/// The largest horizontal width (m) of the mesh turned by R, over 36 directions 5 degrees apart
/// (the extent between its two supporting vertical planes).
double horizontalWidth(const TriangleMesh& mesh, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity());
void append(TriangleMesh& into, const TriangleMesh& mesh);

/// Points on the surface of `mesh` placed by `T`, about `spacing` m apart: each triangle gets
/// area / spacing^2 uniform samples (the fraction drawn with that probability), from `rng`.
/// `keep(a, b, c, n)` (posed corners, unnormalised outward normal), when given, skips triangles
/// it returns false for (faces away from a camera, faces on the table).
std::vector<Eigen::Vector3d> sampleSurface(
    const TriangleMesh& mesh, const Eigen::Isometry3d& T, double spacing, std::mt19937_64& rng,
    const std::function<bool(const Eigen::Vector3d&, const Eigen::Vector3d&, const Eigen::Vector3d&, const Eigen::Vector3d&)>& keep = {});

// Procedural shapes. Each is closed and outward-oriented; the frame is centred on the shape's
// bounding box unless stated otherwise.
TriangleMesh makeBox(const Eigen::Vector3d& size);
TriangleMesh makeCylinder(double radius, double height, int segments = 48);
/// Superquadric (rock paper Sec. 3.2, Eq. (5)): semi-axes a, shape exponents e = (e1 north-south, e2 east-west).
TriangleMesh makeSuperquadric(const Eigen::Vector3d& a, const Eigen::Vector2d& e, int rings = 32,
                              int segments = 48);

/// A mug: an open cup (outer radius, height, wall thickness, bottom as thick as the wall) and, when
/// `handle` is set, a half-ring handle on the +x side. Besides its visual mesh it carries the convex
/// pieces a physics engine needs for this concave shape.
struct MugGeometry {
  TriangleMesh mesh;
  std::vector<TriangleMesh> convex_pieces;
};
MugGeometry makeMug(double radius, double height, double wall, bool handle, int segments = 32);

}  // namespace tactex
