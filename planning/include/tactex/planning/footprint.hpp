#pragma once
// An object's footprint on its support plane (thesis Sec. 4.1.1 and 4.3): the model's points
// projected on the plane, their concave hull as an ordered polygon with outward normals (Eq. 4.15,
// alpha shapes after App. B.6), the principal axes o_1, o_2 with the extents l_1, l_2 (Eq. 4.4-4.7)
// and the geometric centre.

#include <tactex/models/pose.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace tactex::planning {

/// A frame on the support plane: origin on the plane, z along `normal` (towards the objects), x the
/// projection of `x_hint` (or any direction across the normal when the hint is along it). `normal`
/// and `d` describe the plane n . p + d = 0 in the reference frame (camera or world).
Isometry3 planeFrame(const Vec3& normal, double d, const Vec3& x_hint = Vec3::UnitX());

/// Points of the reference frame as plane coordinates (x, y of T_ref_plane^-1 p); non-finite skipped.
std::vector<Vec2> projectToPlane(const std::vector<Eigen::Vector3f>& points_ref, const Isometry3& T_ref_plane);

struct FootprintSettings {
  double grid = 0.004;   // m: projected points are thinned to one per cell before the hull (and centre, PCA)
  double alpha = 0.015;  // m: alpha-shape radius; Delaunay triangles with a larger circumradius are cut
                         // (doubled until the hull holds min_coverage of the points: a sparse or patchy
                         // model still gets one hull around it)
  double min_coverage = 0.95;  // fraction of the thinned points inside (or on) the hull
  double circular_axis_ratio = 0.85;  // near-circular: l_2 / l_1 at least this ...
  double circular_roundness = 0.8;    // ... and 4 pi area / perimeter^2 at least this (a disc: 1, a square: 0.785)
  std::string validate() const;       // "" when usable
};

enum class FootprintStatus {
  kOk,
  kTooFewPoints,  // fewer than 3 distinct thinned points
  kDegenerate,    // the points are (nearly) collinear: no area
};
const char* toString(FootprintStatus status);

struct Footprint {
  FootprintStatus status = FootprintStatus::kTooFewPoints;
  std::vector<Vec2> hull;     // concave hull, counter-clockwise (m, plane frame); segment i runs from
                              // hull[i] to hull[(i + 1) % n] (thesis Eq. 4.15)
  std::vector<Vec2> normals;  // outward unit normal of segment i
  Vec2 centre = Vec2::Zero();  // geometric centre: mean of the thinned points (thesis Sec. 2.2; thinned,
                               // so the side seen most often does not pull it)
  Vec2 o1 = Vec2::UnitX(), o2 = Vec2::UnitY();  // principal axes, unit; o1 the major, o2 = o1 turned +90 deg
  double l1 = 0.0, l2 = 0.0;   // m: extents along o1 and o2 (Eq. 4.6-4.7)
  double radius = 0.0;         // m: largest distance of a hull vertex from the centre
  double area = 0.0, perimeter = 0.0;  // of the hull (m^2, m)
  double alpha = 0.0;          // m: the alpha the hull was cut with
  bool near_circular = false;  // rotating it is neither possible with a push nor informative (Sec. 5.2.3)
  size_t points = 0;           // thinned points
};

/// The footprint of `points_plane` (plane coordinates, metres).
Footprint computeFootprint(const std::vector<Vec2>& points_plane, const FootprintSettings& settings = {});

/// Signed area (m^2): positive for a counter-clockwise polygon.
double signedArea(const std::vector<Vec2>& polygon);

/// True when p lies inside the simple polygon (even-odd rule; points on the border count either way).
bool pointInPolygon(const std::vector<Vec2>& polygon, const Vec2& p);

/// A closed polygon with the vertices that lie within `tolerance` (m) of the simplified outline
/// removed (Douglas-Peucker, starting from the two vertices farthest apart); order and orientation
/// kept. The outline moves by at most `tolerance`.
std::vector<Vec2> simplifyPolygon(const std::vector<Vec2>& polygon, double tolerance);

/// The polygon turned by `theta` (rad) about `centre`, then moved by `offset`.
std::vector<Vec2> transformPolygon(const std::vector<Vec2>& polygon, const Vec2& centre, double theta,
                                   const Vec2& offset = Vec2::Zero());

}  // namespace tactex::planning
