#include <tactex/models/footprint.hpp>

#include <algorithm>
#include <limits>

namespace tactex {
namespace {

double cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

Vec2 perpendicular(const Vec2& v) { return {-v.y(), v.x()}; }

/// Candidate separating axes of a polygon (unit length): its edge normals, plus the edge direction
/// for a segment (two collinear segments can only be separated along it).
void addAxes(const Polygon2& polygon, std::vector<Vec2>& axes) {
  const size_t n = polygon.size();
  if (n < 2) return;
  for (size_t i = 0; i < n; ++i) {
    const Vec2 edge = polygon[(i + 1) % n] - polygon[i];
    if (edge.norm() > 0) axes.push_back(perpendicular(edge).normalized());
  }
  if (n == 2) axes.push_back((polygon[1] - polygon[0]).normalized());
}

/// [min, max] of the polygon's projection onto axis.
std::pair<double, double> project(const Polygon2& polygon, const Vec2& axis) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec2& p : polygon) {
    const double t = p.dot(axis);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  return {lo, hi};
}

double pointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

/// Smallest distance from a vertex of `from` to an edge of `to`.
double vertexEdgeDistance(const Polygon2& from, const Polygon2& to) {
  double best = std::numeric_limits<double>::infinity();
  for (const Vec2& p : from)
    for (size_t i = 0; i < to.size(); ++i)
      best = std::min(best, pointSegmentDistance(p, to[i], to[(i + 1) % to.size()]));
  return best;
}

}  // namespace

Polygon2 convexHull(std::vector<Vec2> points) {
  std::sort(points.begin(), points.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;

  // Lower hull left to right, then upper hull right to left; cross <= 0 drops collinear points.
  Polygon2 hull(2 * points.size());
  size_t k = 0;
  for (const Vec2& p : points) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  const size_t lower = k + 1;
  for (auto it = points.rbegin() + 1; it != points.rend(); ++it) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], *it) <= 0) --k;
    hull[k++] = *it;
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

Polygon2 footprint(const TriangleMesh& mesh, const Isometry3& T_world_mesh) {
  std::vector<Vec2> points;
  points.reserve(mesh.vertices.size());
  for (const Eigen::Vector3f& v : mesh.vertices) points.push_back((T_world_mesh * v.cast<double>()).head<2>());
  return convexHull(std::move(points));
}

bool convexPolygonsIntersect(const Polygon2& a, const Polygon2& b, double tolerance) {
  if (a.empty() || b.empty()) return false;
  std::vector<Vec2> axes;
  addAxes(a, axes);
  addAxes(b, axes);
  if (axes.empty() && a[0] != b[0]) axes.push_back((b[0] - a[0]).normalized());  // two points
  for (const Vec2& axis : axes) {
    const auto [a_lo, a_hi] = project(a, axis);
    const auto [b_lo, b_hi] = project(b, axis);
    if (std::min(a_hi, b_hi) - std::max(a_lo, b_lo) <= tolerance) return false;  // separated or touching
  }
  return true;
}

double polygonDistance(const Polygon2& a, const Polygon2& b) {
  if (a.empty() || b.empty()) return std::numeric_limits<double>::infinity();
  if (convexPolygonsIntersect(a, b, 0.0)) return 0.0;
  return std::min(vertexEdgeDistance(a, b), vertexEdgeDistance(b, a));
}

bool pointInRectangle(const Vec2& p, const Vec2& min, const Vec2& max, double tolerance) {
  return p.x() >= min.x() - tolerance && p.x() <= max.x() + tolerance && p.y() >= min.y() - tolerance &&
         p.y() <= max.y() + tolerance;
}

bool polygonInRectangle(const Polygon2& polygon, const Vec2& min, const Vec2& max, double tolerance) {
  return std::all_of(polygon.begin(), polygon.end(),
                     [&](const Vec2& p) { return pointInRectangle(p, min, max, tolerance); });
}

}  // namespace tactex
