// FCL checks for push planning (see collision.hpp).

#include <tactex/planning/collision.hpp>

#include <tactex/models/footprint.hpp>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/default_broadphase_callbacks.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>

namespace tactex::planning {

namespace {

constexpr double kHeight = 0.1;       // m: every prism spans z in [0, kHeight]
constexpr double kPointRadius = 1e-4;  // m: obstacle points as tiny spheres at mid height
constexpr double kOutside = 2.0;       // m: depth of the boxes beyond the table's edges
constexpr double kSimplify = 0.001;    // m: outlines simplified this much (FCL's support search is
                                       // linear in a convex's vertices)

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

bool inTriangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  return cross(b - a, p - a) >= 0.0 && cross(c - b, p - b) >= 0.0 && cross(a - c, p - c) >= 0.0;
}

/// A vertical prism over a convex, counter-clockwise polygon.
std::shared_ptr<fcl::Convexd> prism(const std::vector<Vec2>& polygon) {
  const int n = static_cast<int>(polygon.size());
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  for (const Vec2& p : polygon) vertices->emplace_back(p.x(), p.y(), 0.0);
  for (const Vec2& p : polygon) vertices->emplace_back(p.x(), p.y(), kHeight);
  auto faces = std::make_shared<std::vector<int>>();
  faces->push_back(n);  // bottom, seen from below counter-clockwise (outward -z)
  for (int i = n - 1; i >= 0; --i) faces->push_back(i);
  faces->push_back(n);  // top
  for (int i = 0; i < n; ++i) faces->push_back(n + i);
  for (int i = 0; i < n; ++i) {  // sides: (i, j, j', i') has its normal to the right of i -> j: outward
    const int j = (i + 1) % n;
    faces->insert(faces->end(), {4, i, j, n + j, n + i});
  }
  return std::make_shared<fcl::Convexd>(vertices, n + 2, faces);
}

fcl::Transform3d placement(const Configuration& c, const Vec2& centre) {
  // The object's pieces are stored about its current centre: turn by theta there, then move it to (x, y).
  fcl::Transform3d T = fcl::Transform3d::Identity();
  T.linear() = Eigen::AngleAxisd(c.theta, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = Vec3(c.x, c.y, 0.0) - T.linear() * Vec3(centre.x(), centre.y(), 0.0);
  return T;
}

}  // namespace

std::vector<std::array<int, 3>> triangulatePolygon(const std::vector<Vec2>& polygon) {
  std::vector<int> left(polygon.size());
  for (size_t i = 0; i < left.size(); ++i) left[i] = static_cast<int>(i);
  std::vector<std::array<int, 3>> out;
  while (left.size() > 3) {
    const size_t n = left.size();
    bool clipped = false;
    for (size_t i = 0; i < n && !clipped; ++i) {
      const int a = left[(i + n - 1) % n], b = left[i], c = left[(i + 1) % n];
      const Vec2 &pa = polygon[static_cast<size_t>(a)], &pb = polygon[static_cast<size_t>(b)],
                 &pc = polygon[static_cast<size_t>(c)];
      const double turn = cross(pb - pa, pc - pb);
      if (turn < 0.0) continue;  // reflex: not an ear
      bool empty = true;
      for (size_t k = 0; k < n && empty; ++k) {
        const int v = left[k];
        if (v == a || v == b || v == c) continue;
        empty = !inTriangle(polygon[static_cast<size_t>(v)], pa, pb, pc);
      }
      if (!empty) continue;
      if (turn > 0.0) out.push_back({a, b, c});  // (a collinear vertex is dropped without a triangle)
      left.erase(left.begin() + static_cast<long>(i));
      clipped = true;
    }
    if (!clipped) {  // round-off left no clean ear: fan out the rest (still covers it)
      for (size_t i = 1; i + 1 < left.size(); ++i) out.push_back({left[0], left[i], left[i + 1]});
      return out;
    }
  }
  if (left.size() == 3 &&
      cross(polygon[static_cast<size_t>(left[1])] - polygon[static_cast<size_t>(left[0])],
            polygon[static_cast<size_t>(left[2])] - polygon[static_cast<size_t>(left[1])]) > 0.0)
    out.push_back({left[0], left[1], left[2]});
  return out;
}

std::vector<std::vector<int>> convexPieces(const std::vector<Vec2>& polygon) {
  std::vector<std::vector<int>> pieces;
  for (const auto& t : triangulatePolygon(polygon)) pieces.push_back({t[0], t[1], t[2]});
  const auto convex = [&](const std::vector<int>& p) {
    for (size_t i = 0; i < p.size(); ++i) {
      const Vec2& a = polygon[static_cast<size_t>(p[i])];
      const Vec2& b = polygon[static_cast<size_t>(p[(i + 1) % p.size()])];
      const Vec2& c = polygon[static_cast<size_t>(p[(i + 2) % p.size()])];
      if (cross(b - a, c - b) < -1e-12) return false;
    }
    return true;
  };
  // Merge across a shared diagonal (a -> b in one piece, b -> a in the other) while convex; repeat
  // until no merge is left.
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t p = 0; p < pieces.size() && !merged; ++p)
      for (size_t q = p + 1; q < pieces.size() && !merged; ++q) {
        const std::vector<int>& P = pieces[p];
        const std::vector<int>& Q = pieces[q];
        for (size_t i = 0; i < P.size() && !merged; ++i) {
          const int a = P[i], b = P[(i + 1) % P.size()];
          const auto it = std::find(Q.begin(), Q.end(), b);
          if (it == Q.end() || Q[static_cast<size_t>(it - Q.begin() + 1) % Q.size()] != a) continue;
          // P from b around to a, then Q from a around to b, without repeating a and b.
          std::vector<int> joined;
          for (size_t k = 0; k < P.size(); ++k) joined.push_back(P[(i + 1 + k) % P.size()]);  // b .. a
          const size_t qa = static_cast<size_t>(it - Q.begin() + 1) % Q.size();              // a in Q
          for (size_t k = 1; k + 1 < Q.size(); ++k) joined.push_back(Q[(qa + k) % Q.size()]);  // after a .. before b
          if (!convex(joined)) continue;
          pieces[p] = std::move(joined);
          pieces.erase(pieces.begin() + static_cast<long>(q));
          merged = true;
        }
      }
  }
  return pieces;
}

struct SceneCollision::Impl {
  Vec2 centre;
  double radius = 0.0;
  Reach reach;
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> geometries;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacle_objects, object_pieces;
  fcl::DynamicAABBTreeCollisionManagerd obstacles;
  mutable fcl::DynamicAABBTreeCollisionManagerd object;

  double distanceTo(fcl::BroadPhaseCollisionManagerd& other) const {
    fcl::DefaultDistanceData<double> data;
    data.request.enable_signed_distance = true;
    data.request.gjk_solver_type = fcl::GST_LIBCCD;
    data.result.min_distance = std::numeric_limits<double>::max();
    obstacles.distance(&other, &data, fcl::DefaultDistanceFunction<double>);
    return data.result.min_distance;
  }
};

SceneCollision::SceneCollision(const PlanningProblem& problem) : impl_(std::make_unique<Impl>()) {
  if (const std::string p = problem.validate(); !p.empty()) throw std::invalid_argument("PlanningProblem: " + p);
  Impl& w = *impl_;
  w.centre = problem.object.centre;
  w.radius = problem.object.radius;
  w.reach = problem.reach;
  auto addObstacle = [&](std::shared_ptr<fcl::CollisionGeometryd> g, const fcl::Transform3d& T) {
    w.geometries.push_back(g);
    w.obstacle_objects.push_back(std::make_unique<fcl::CollisionObjectd>(g, T));
    w.obstacles.registerObject(w.obstacle_objects.back().get());
  };
  // Points, one per 5 mm cell.
  std::map<std::pair<long, long>, Vec2> cells;
  for (const Vec2& p : problem.obstacle_points)
    cells.emplace(std::make_pair(std::lround(std::floor(p.x() / 0.005)), std::lround(std::floor(p.y() / 0.005))), p);
  const auto sphere = std::make_shared<fcl::Sphered>(kPointRadius);
  for (const auto& [key, p] : cells) {
    fcl::Transform3d T = fcl::Transform3d::Identity();
    T.translation() = Vec3(p.x(), p.y(), 0.5 * kHeight);
    addObstacle(sphere, T);
  }
  for (const auto& polygon : problem.obstacle_polygons) {
    const Polygon2 hull = convexHull(simplifyPolygon(convexHull(polygon), kSimplify));
    if (hull.size() >= 3) addObstacle(prism(hull), fcl::Transform3d::Identity());
  }
  const Polygon2 table = convexHull(problem.table);
  for (size_t i = 0; i < table.size(); ++i) {
    const Vec2 a = table[i], b = table[(i + 1) % table.size()];
    const Vec2 along = (b - a).normalized();
    const Vec2 outward(along.y(), -along.x());
    const double length = (b - a).norm() + 2.0 * kOutside;
    fcl::Transform3d T = fcl::Transform3d::Identity();
    T.linear() = Eigen::AngleAxisd(std::atan2(along.y(), along.x()), Vec3::UnitZ()).toRotationMatrix();
    const Vec2 middle = 0.5 * (a + b) + 0.5 * kOutside * outward;
    T.translation() = Vec3(middle.x(), middle.y(), 0.5 * kHeight);
    addObstacle(std::make_shared<fcl::Boxd>(length, kOutside, kHeight), T);
  }
  w.obstacles.setup();
  // The object: convex pieces of its hull.
  const std::vector<Vec2> hull = simplifyPolygon(problem.object.hull, kSimplify);
  for (const auto& piece : convexPieces(hull)) {
    std::vector<Vec2> outline;
    for (const int v : piece) outline.push_back(hull[static_cast<size_t>(v)]);
    auto g = prism(outline);
    w.geometries.push_back(g);
    w.object_pieces.push_back(std::make_unique<fcl::CollisionObjectd>(g, fcl::Transform3d::Identity()));
    w.object.registerObject(w.object_pieces.back().get());
  }
  w.object.setup();
}

SceneCollision::~SceneCollision() = default;

size_t SceneCollision::objectPieces() const { return impl_->object_pieces.size(); }
size_t SceneCollision::obstacles() const { return impl_->obstacle_objects.size(); }

double SceneCollision::signedDistance(const Configuration& c) const {
  ++queries_;
  Impl& w = *impl_;
  const fcl::Transform3d T = placement(c, w.centre);
  for (auto& piece : w.object_pieces) {
    piece->setTransform(T);
    piece->computeAABB();
  }
  w.object.update();
  return w.distanceTo(w.object);
}

double SceneCollision::polygonDistance(const std::vector<Vec2>& convex_polygon) const {
  const Polygon2 hull = convexHull(convex_polygon);
  if (hull.size() < 3) throw std::invalid_argument("SceneCollision::polygonDistance: the polygon has no area");
  fcl::CollisionObjectd shape(prism(hull), fcl::Transform3d::Identity());
  shape.computeAABB();
  fcl::DynamicAABBTreeCollisionManagerd one;
  one.registerObject(&shape);
  one.setup();
  return impl_->distanceTo(one);
}

const Reach& SceneCollision::reach() const { return impl_->reach; }

bool SceneCollision::inReach(const Configuration& c) const {
  const double r = (Vec2(c.x, c.y) - impl_->reach.base).norm();
  return r >= impl_->reach.min && r <= impl_->reach.max;
}

bool SceneCollision::pathFree(const std::vector<Configuration>& path, double margin, double step,
                              size_t* first_bad) const {
  if (!(step > 0.0)) throw std::invalid_argument("SceneCollision::pathFree: step must be positive");
  const double radius = std::max(impl_->radius, 1e-3);
  for (size_t s = 0; s < path.size(); ++s) {
    const Configuration& a = path[s];
    const Configuration& b = s + 1 < path.size() ? path[s + 1] : path[s];
    const double turn = std::remainder(b.theta - a.theta, 2.0 * M_PI);
    const double length = std::hypot(std::hypot(b.x - a.x, b.y - a.y), radius * turn);
    const int samples = std::max(1, static_cast<int>(std::ceil(length / step)));
    for (int k = 0; k <= samples; ++k) {
      const double f = static_cast<double>(k) / samples;
      const Configuration c{a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), a.theta + f * turn};
      if (!admissible(c, margin)) {
        if (first_bad) *first_bad = s;
        return false;
      }
    }
  }
  return true;
}

}  // namespace tactex::planning
