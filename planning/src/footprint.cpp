// Footprints (thesis Sec. 4.1.1, 4.3, App. B.6). The concave hull is an alpha shape: the Delaunay
// triangulation of the thinned points (OpenCV's Subdiv2D), the triangles whose circumradius is at
// most alpha, and the boundary of their union traced as loops (edges used by one kept triangle, each
// directed with its triangle on the left, so outer boundaries run counter-clockwise and holes
// clockwise); the hull is the outer loop of largest area.

#include <tactex/planning/footprint.hpp>

#include <opencv2/imgproc.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace tactex::planning {

Isometry3 planeFrame(const Vec3& normal, double d, const Vec3& x_hint) {
  const double length = normal.norm();
  if (!(length > 0.0) || !normal.allFinite() || !std::isfinite(d))
    throw std::invalid_argument("planeFrame: the plane's normal must be finite and non-zero");
  const Vec3 z = normal / length;
  Vec3 x = x_hint - x_hint.dot(z) * z;
  if (!(x.norm() > 1e-9)) x = z.unitOrthogonal();
  x.normalize();
  Isometry3 T_ref_plane = Isometry3::Identity();
  T_ref_plane.linear().col(0) = x;
  T_ref_plane.linear().col(1) = z.cross(x);
  T_ref_plane.linear().col(2) = z;
  T_ref_plane.translation() = -(d / length) * z;  // the point of the plane nearest the origin
  return T_ref_plane;
}

std::vector<Vec2> projectToPlane(const std::vector<Eigen::Vector3f>& points_ref, const Isometry3& T_ref_plane) {
  const Isometry3 T_plane_ref = T_ref_plane.inverse();
  std::vector<Vec2> out;
  out.reserve(points_ref.size());
  for (const Eigen::Vector3f& p : points_ref) {
    if (!p.allFinite()) continue;
    out.push_back((T_plane_ref * p.cast<double>()).head<2>());
  }
  return out;
}

std::string FootprintSettings::validate() const {
  if (!(grid > 0.0 && std::isfinite(grid))) return "grid must be positive";
  if (!(alpha > 0.0 && std::isfinite(alpha))) return "alpha must be positive";
  if (!(min_coverage > 0.0 && min_coverage <= 1.0)) return "min_coverage must be in (0, 1]";
  if (!(circular_axis_ratio > 0.0 && circular_axis_ratio <= 1.0)) return "circular_axis_ratio must be in (0, 1]";
  if (!(circular_roundness > 0.0 && circular_roundness <= 1.0)) return "circular_roundness must be in (0, 1]";
  return "";
}

const char* toString(FootprintStatus status) {
  switch (status) {
    case FootprintStatus::kOk:
      return "ok";
    case FootprintStatus::kTooFewPoints:
      return "too_few_points";
    case FootprintStatus::kDegenerate:
      return "degenerate";
  }
  return "unknown";
}

double signedArea(const std::vector<Vec2>& polygon) {
  double twice = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[(i + 1) % polygon.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

bool pointInPolygon(const std::vector<Vec2>& polygon, const Vec2& p) {
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

std::vector<Vec2> transformPolygon(const std::vector<Vec2>& polygon, const Vec2& centre, double theta,
                                   const Vec2& offset) {
  const Eigen::Rotation2Dd R(theta);
  std::vector<Vec2> out;
  out.reserve(polygon.size());
  for (const Vec2& p : polygon) out.push_back(centre + R * (p - centre) + offset);
  return out;
}

namespace {

double segmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double t = ab.squaredNorm() > 0.0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

/// Douglas-Peucker on the open chain polygon[first..last] (indices modulo n), marking kept vertices.
void douglasPeucker(const std::vector<Vec2>& polygon, size_t first, size_t last, double tolerance,
                    std::vector<std::uint8_t>& keep) {
  const size_t n = polygon.size();
  double worst = -1.0;
  size_t worst_k = first;
  for (size_t k = (first + 1) % n; k != last; k = (k + 1) % n) {
    const double d = segmentDistance(polygon[k], polygon[first], polygon[last]);
    if (d > worst) {
      worst = d;
      worst_k = k;
    }
  }
  if (worst <= tolerance) return;
  keep[worst_k] = 1;
  douglasPeucker(polygon, first, worst_k, tolerance, keep);
  douglasPeucker(polygon, worst_k, last, tolerance, keep);
}

}  // namespace

std::vector<Vec2> simplifyPolygon(const std::vector<Vec2>& polygon, double tolerance) {
  const size_t n = polygon.size();
  if (n <= 3) return polygon;
  size_t a = 0, b = 0;
  double farthest = -1.0;
  for (size_t i = 0; i < n; ++i)
    if ((polygon[i] - polygon[0]).norm() > farthest) {
      farthest = (polygon[i] - polygon[0]).norm();
      b = i;
    }
  farthest = -1.0;
  for (size_t i = 0; i < n; ++i)
    if ((polygon[i] - polygon[b]).norm() > farthest) {
      farthest = (polygon[i] - polygon[b]).norm();
      a = i;
    }
  std::vector<std::uint8_t> keep(n, 0);
  keep[a] = keep[b] = 1;
  douglasPeucker(polygon, a, b, tolerance, keep);
  douglasPeucker(polygon, b, a, tolerance, keep);
  std::vector<Vec2> out;
  for (size_t i = 0; i < n; ++i)
    if (keep[i]) out.push_back(polygon[i]);
  return out.size() >= 3 ? out : polygon;
}

namespace {

/// One point per occupied grid cell (the cell's mean), in a fixed order (by cell key).
std::vector<Vec2> thinned(const std::vector<Vec2>& points, double grid) {
  std::map<std::pair<std::int64_t, std::int64_t>, std::pair<Vec2, int>> cells;
  for (const Vec2& p : points) {
    if (!p.allFinite()) continue;
    const auto key = std::make_pair(static_cast<std::int64_t>(std::floor(p.x() / grid)),
                                    static_cast<std::int64_t>(std::floor(p.y() / grid)));
    auto [it, inserted] = cells.try_emplace(key, Vec2::Zero(), 0);
    auto& cell = it->second;
    cell.first += p;
    ++cell.second;
  }
  std::vector<Vec2> out;
  out.reserve(cells.size());
  for (const auto& [key, cell] : cells) out.push_back(cell.first / cell.second);
  return out;
}

struct Triangle {
  int v[3];  // counter-clockwise
  double circumradius;
};

/// Delaunay triangles of `points` (indices, counter-clockwise) with their circumradii.
std::vector<Triangle> delaunay(const std::vector<Vec2>& points, const Vec2& lo, double scale) {
  // Subdiv2D works in float over an integer rectangle: map the points to [0, W] x [0, H] at `scale`
  // units per metre (0.1 mm units: float keeps 1e-3 of a unit over a few metres).
  std::vector<cv::Point2f> scaled;
  scaled.reserve(points.size());
  float w = 0.0f, h = 0.0f;
  for (const Vec2& p : points) {
    const Vec2 s = (p - lo) * scale;
    scaled.emplace_back(static_cast<float>(s.x()), static_cast<float>(s.y()));
    w = std::max(w, scaled.back().x);
    h = std::max(h, scaled.back().y);
  }
  cv::Subdiv2D subdiv(cv::Rect(-1, -1, static_cast<int>(w) + 3, static_cast<int>(h) + 3));
  std::map<std::pair<float, float>, int> index;
  for (size_t i = 0; i < scaled.size(); ++i) {
    index.emplace(std::make_pair(scaled[i].x, scaled[i].y), static_cast<int>(i));
    subdiv.insert(scaled[i]);
  }
  std::vector<cv::Vec6f> list;
  subdiv.getTriangleList(list);
  std::vector<Triangle> out;
  for (const cv::Vec6f& t : list) {
    Triangle tri{};
    bool inner = true;
    for (int k = 0; k < 3 && inner; ++k) {
      const auto it = index.find({t[2 * k], t[2 * k + 1]});
      inner = it != index.end();  // vertices of Subdiv2D's outer frame are not ours
      if (inner) tri.v[k] = it->second;
    }
    if (!inner) continue;
    const Vec2 &a = points[static_cast<size_t>(tri.v[0])], &b = points[static_cast<size_t>(tri.v[1])],
               &c = points[static_cast<size_t>(tri.v[2])];
    const double twice_area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (std::abs(twice_area) < 1e-14) continue;  // a sliver on collinear points
    if (twice_area < 0.0) std::swap(tri.v[1], tri.v[2]);
    tri.circumradius = (b - a).norm() * (c - b).norm() * (a - c).norm() / (2.0 * std::abs(twice_area));
    out.push_back(tri);
  }
  return out;
}

/// The boundary loops of the union of `kept` triangles: directed edges with their triangle on the
/// left; at a vertex where two loops touch, the next edge is the first one leaving it clockwise
/// from the reverse of the arriving edge (the tightest turn keeps loops simple).
std::vector<std::vector<int>> boundaryLoops(const std::vector<Triangle>& kept, const std::vector<Vec2>& points) {
  std::map<std::pair<int, int>, int> edge_count;  // undirected edge -> uses
  for (const Triangle& t : kept)
    for (int k = 0; k < 3; ++k) {
      const int a = t.v[k], b = t.v[(k + 1) % 3];
      ++edge_count[{std::min(a, b), std::max(a, b)}];
    }
  std::multimap<int, int> out_edges;  // from -> to, boundary only
  for (const Triangle& t : kept)
    for (int k = 0; k < 3; ++k) {
      const int a = t.v[k], b = t.v[(k + 1) % 3];
      if (edge_count[{std::min(a, b), std::max(a, b)}] == 1) out_edges.emplace(a, b);
    }
  std::vector<std::vector<int>> loops;
  while (!out_edges.empty()) {
    const auto first = out_edges.begin();
    const int start = first->first;
    int from = start, to = first->second;
    out_edges.erase(first);
    std::vector<int> loop{start};
    for (size_t guard = 0; to != start && guard <= points.size(); ++guard) {
      loop.push_back(to);
      const auto range = out_edges.equal_range(to);
      if (range.first == range.second) break;  // an open chain: cannot happen for a union of triangles
      auto best = range.first;
      if (std::next(range.first) != range.second) {
        // Several ways on: take the smallest clockwise turn from the way back.
        const Vec2 back = points[static_cast<size_t>(from)] - points[static_cast<size_t>(to)];
        double best_angle = std::numeric_limits<double>::infinity();
        for (auto it = range.first; it != range.second; ++it) {
          const Vec2 out = points[static_cast<size_t>(it->second)] - points[static_cast<size_t>(to)];
          double angle = std::atan2(back.x() * out.y() - back.y() * out.x(), back.dot(out));  // ccw from back
          if (angle <= 0.0) angle += 2.0 * M_PI;
          const double clockwise = 2.0 * M_PI - angle;
          if (clockwise < best_angle) {
            best_angle = clockwise;
            best = it;
          }
        }
      }
      from = to;
      to = best->second;
      out_edges.erase(best);
    }
    if (loop.size() >= 3) loops.push_back(std::move(loop));
  }
  return loops;
}

}  // namespace

Footprint computeFootprint(const std::vector<Vec2>& points_plane, const FootprintSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("FootprintSettings: " + problem);
  Footprint f;
  const std::vector<Vec2> points = thinned(points_plane, settings.grid);
  f.points = points.size();
  if (points.size() < 3) return f;  // kTooFewPoints

  // Geometric centre and principal axes (Eq. 4.4-4.7: extents of the projections on o_1, o_2).
  Vec2 mean = Vec2::Zero();
  for (const Vec2& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const Vec2& p : points) covariance += (p - mean) * (p - mean).transpose();
  covariance /= static_cast<double>(points.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(covariance);
  f.centre = mean;
  Vec2 o1 = eigen.eigenvectors().col(1);
  if (o1.x() < -1e-12 || (std::abs(o1.x()) <= 1e-12 && o1.y() < 0.0)) o1 = -o1;  // a fixed sign
  f.o1 = o1.normalized();
  f.o2 = Vec2(-f.o1.y(), f.o1.x());
  double lo1 = 0.0, hi1 = 0.0, lo2 = 0.0, hi2 = 0.0;
  for (const Vec2& p : points) {
    const double s1 = (p - mean).dot(f.o1), s2 = (p - mean).dot(f.o2);
    lo1 = std::min(lo1, s1);
    hi1 = std::max(hi1, s1);
    lo2 = std::min(lo2, s2);
    hi2 = std::max(hi2, s2);
  }
  f.l1 = hi1 - lo1;
  f.l2 = hi2 - lo2;
  if (!(f.l2 > 1e-3 * std::max(f.l1, settings.grid))) {
    f.status = FootprintStatus::kDegenerate;
    return f;
  }

  // Alpha shape (App. B.6): doubling alpha until some triangle survives.
  Vec2 lo = points.front();
  for (const Vec2& p : points) lo = lo.cwiseMin(p);
  const std::vector<Triangle> triangles = delaunay(points, lo, 1e4);
  if (triangles.empty()) {
    f.status = FootprintStatus::kDegenerate;
    return f;
  }
  // The outer loop of largest area; alpha doubles until some triangle survives and the loop holds
  // at least min_coverage of the points (a sparse or patchy model otherwise falls apart into pieces,
  // the largest of which can be a sliver away from the centre).
  double best_area = 0.0;
  const double largest_circumradius = std::max_element(triangles.begin(), triangles.end(), [](const Triangle& a, const Triangle& b) {
                                        return a.circumradius < b.circumradius;
                                      })->circumradius;
  for (double alpha = settings.alpha;; alpha *= 2.0) {
    std::vector<Triangle> kept;
    for (const Triangle& t : triangles)
      if (t.circumradius <= alpha) kept.push_back(t);
    f.alpha = alpha;
    if (kept.empty()) continue;
    best_area = 0.0;
    f.hull.clear();
    std::vector<int> best_loop;
    for (const std::vector<int>& loop : boundaryLoops(kept, points)) {
      std::vector<Vec2> polygon;
      for (const int v : loop) polygon.push_back(points[static_cast<size_t>(v)]);
      const double area = signedArea(polygon);
      if (area > best_area) {  // outer loops run counter-clockwise (positive), holes clockwise
        best_area = area;
        f.hull = std::move(polygon);
        best_loop = loop;
      }
    }
    if (f.hull.size() < 3) continue;
    std::vector<std::uint8_t> on_hull(points.size(), 0);
    for (const int v : best_loop) on_hull[static_cast<size_t>(v)] = 1;
    size_t covered = 0;
    for (size_t i = 0; i < points.size(); ++i) covered += on_hull[i] || pointInPolygon(f.hull, points[i]);
    if (static_cast<double>(covered) >= settings.min_coverage * static_cast<double>(points.size()) ||
        alpha >= largest_circumradius)
      break;
  }
  if (f.hull.size() < 3) {
    f.status = FootprintStatus::kDegenerate;
    return f;
  }
  f.area = best_area;
  for (size_t i = 0; i < f.hull.size(); ++i) {
    const Vec2 e = f.hull[(i + 1) % f.hull.size()] - f.hull[i];
    f.perimeter += e.norm();
    f.normals.push_back(Vec2(e.y(), -e.x()).normalized());  // outward for a counter-clockwise polygon
    f.radius = std::max(f.radius, (f.hull[i] - f.centre).norm());
  }
  const double roundness = 4.0 * M_PI * f.area / (f.perimeter * f.perimeter);
  f.near_circular = f.l2 >= settings.circular_axis_ratio * f.l1 && roundness >= settings.circular_roundness;
  f.status = FootprintStatus::kOk;
  return f;
}

}  // namespace tactex::planning
