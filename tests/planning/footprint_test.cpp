// Footprints (thesis Sec. 4.1.1, 4.3, App. B.6) of sampled shapes against their analytic areas,
// axes and extents.

#include <tactex/planning/footprint.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace tactex::planning {
namespace {

/// Points filling the region `inside` within [lo, hi] on a jittered 2.5 mm lattice.
template <typename Inside>
std::vector<Vec2> fill(const Vec2& lo, const Vec2& hi, Inside inside, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.0008, 0.0008);
  std::vector<Vec2> points;
  for (double x = lo.x(); x <= hi.x() + 1e-9; x += 0.0025)
    for (double y = lo.y(); y <= hi.y() + 1e-9; y += 0.0025) {
      const Vec2 p(x + jitter(rng), y + jitter(rng));
      if (inside(p)) points.push_back(p);
    }
  return points;
}

std::vector<Vec2> rectangle(double w, double h, double theta = 0.0, const Vec2& centre = Vec2::Zero()) {
  const std::vector<Vec2> axis_aligned =
      fill({-w / 2, -h / 2}, {w / 2, h / 2}, [&](const Vec2& p) { return std::abs(p.x()) <= w / 2 && std::abs(p.y()) <= h / 2; });
  return transformPolygon(axis_aligned, Vec2::Zero(), theta, centre);
}

TEST(Footprint, RectangleAreaAxesExtentsAndOutwardNormals) {
  const double theta = 0.4;
  const Footprint f = computeFootprint(rectangle(0.20, 0.10, theta, {0.3, -0.1}));
  ASSERT_EQ(f.status, FootprintStatus::kOk);
  EXPECT_NEAR(f.area, 0.02, 0.0015);                 // the alpha shape hugs the sampled rectangle
  EXPECT_NEAR(f.l1, 0.20, 0.006);
  EXPECT_NEAR(f.l2, 0.10, 0.006);
  EXPECT_NEAR((f.centre - Vec2(0.3, -0.1)).norm(), 0.0, 0.002);
  EXPECT_GT(std::abs(f.o1.dot(Vec2(std::cos(theta), std::sin(theta)))), 0.999);
  EXPECT_NEAR(f.o1.x() * f.o2.y() - f.o1.y() * f.o2.x(), 1.0, 1e-12);  // o2 = o1 turned +90 deg
  EXPECT_FALSE(f.near_circular);
  EXPECT_GT(signedArea(f.hull), 0.0);  // counter-clockwise
  ASSERT_EQ(f.normals.size(), f.hull.size());
  for (size_t i = 0; i < f.hull.size(); ++i) {  // outward: the midpoint plus a bit of normal is outside
    const Vec2 mid = 0.5 * (f.hull[i] + f.hull[(i + 1) % f.hull.size()]);
    EXPECT_NEAR(f.normals[i].norm(), 1.0, 1e-12);
    EXPECT_FALSE(pointInPolygon(f.hull, mid + 0.001 * f.normals[i])) << i;
    EXPECT_TRUE(pointInPolygon(f.hull, mid - 0.001 * f.normals[i])) << i;
  }
  EXPECT_NEAR(f.radius, std::hypot(0.10, 0.05), 0.004);
}

TEST(Footprint, ConcaveShapesKeepTheirConcavity) {
  // An L: 16 x 16 cm with a 10 x 10 cm corner cut away, area 0.0156 m^2 (its convex hull: 0.0206).
  const std::vector<Vec2> points = fill({0.0, 0.0}, {0.16, 0.16}, [](const Vec2& p) {
    return p.x() >= 0 && p.y() >= 0 && p.x() <= 0.16 && p.y() <= 0.16 && !(p.x() > 0.06 && p.y() > 0.06);
  });
  const Footprint f = computeFootprint(points);
  ASSERT_EQ(f.status, FootprintStatus::kOk);
  EXPECT_NEAR(f.area, 0.0156, 0.0012);
  EXPECT_FALSE(pointInPolygon(f.hull, {0.12, 0.12}));  // the cut corner is outside
  EXPECT_TRUE(pointInPolygon(f.hull, {0.03, 0.12}));
}

TEST(Footprint, DiscsAreNearCircularSquaresAreNot) {
  const Footprint disc = computeFootprint(fill({-0.04, -0.04}, {0.04, 0.04}, [](const Vec2& p) { return p.norm() <= 0.04; }));
  ASSERT_EQ(disc.status, FootprintStatus::kOk);
  EXPECT_TRUE(disc.near_circular);
  EXPECT_NEAR(disc.area, M_PI * 0.04 * 0.04, 0.0006);
  const Footprint square = computeFootprint(rectangle(0.08, 0.08));
  ASSERT_EQ(square.status, FootprintStatus::kOk);
  EXPECT_FALSE(square.near_circular);  // equal axes, but corners: roundness pi / 4
}

TEST(Footprint, StatusesForTooFewAndCollinearPoints) {
  EXPECT_EQ(computeFootprint({}).status, FootprintStatus::kTooFewPoints);
  EXPECT_EQ(computeFootprint({{0.0, 0.0}, {0.1, 0.0}}).status, FootprintStatus::kTooFewPoints);
  // Two points in one thinning cell count once.
  EXPECT_EQ(computeFootprint({{0.0, 0.0}, {0.001, 0.0}, {0.1, 0.0}}).status, FootprintStatus::kTooFewPoints);
  std::vector<Vec2> line;
  for (int i = 0; i < 50; ++i) line.emplace_back(0.005 * i, 0.5 * 0.005 * i);
  EXPECT_EQ(computeFootprint(line).status, FootprintStatus::kDegenerate);
  std::vector<Vec2> with_nan = rectangle(0.1, 0.05);
  with_nan.emplace_back(std::nan(""), 0.0);
  EXPECT_EQ(computeFootprint(with_nan).status, FootprintStatus::kOk);
  FootprintSettings bad;
  bad.alpha = 0.0;
  EXPECT_THROW(computeFootprint(line, bad), std::invalid_argument);
}

TEST(Footprint, SparsePointsStillGetAHullByDoublingAlpha) {
  const std::vector<Vec2> corners = {{0.0, 0.0}, {0.1, 0.0}, {0.1, 0.08}, {0.0, 0.08}};
  const Footprint f = computeFootprint(corners);
  ASSERT_EQ(f.status, FootprintStatus::kOk);
  EXPECT_NEAR(f.area, 0.008, 1e-9);  // the convex hull: no triangle is small enough for alpha = 1.5 cm
  EXPECT_GT(f.alpha, FootprintSettings{}.alpha);
}

TEST(Footprint, SimplifyKeepsCornersWithinTheTolerance) {
  std::vector<Vec2> dense;  // a 10 x 6 cm rectangle with a vertex every 5 mm, 0.3 mm of wobble
  for (int i = 0; i < 20; ++i) dense.emplace_back(0.005 * i, 0.0003 * (i % 2));
  for (int i = 0; i < 12; ++i) dense.emplace_back(0.1, 0.005 * i);
  for (int i = 0; i < 20; ++i) dense.emplace_back(0.1 - 0.005 * i, 0.06);
  for (int i = 0; i < 12; ++i) dense.emplace_back(0.0, 0.06 - 0.005 * i);
  const std::vector<Vec2> simple = simplifyPolygon(dense, 0.001);
  EXPECT_EQ(simple.size(), 4u);
  EXPECT_GT(signedArea(simple), 0.0);
  EXPECT_NEAR(signedArea(simple), 0.006, 1e-4);
  for (const Vec2& p : dense) {  // every vertex dropped lies within the tolerance of the outline
    double nearest = 1.0;
    for (size_t i = 0; i < simple.size(); ++i) {
      const Vec2 a = simple[i], b = simple[(i + 1) % simple.size()];
      const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      nearest = std::min(nearest, (a + t * (b - a) - p).norm());
    }
    EXPECT_LE(nearest, 0.001);
  }
  EXPECT_GT(simplifyPolygon(dense, 0.0001).size(), 10u);  // below the wobble it stays
}

TEST(PlaneFrame, ProjectsPointsOntoAnInclinedPlane) {
  const Vec3 normal = Vec3(0.1, -0.7, 0.7).normalized();
  const double d = -0.4;  // n . p + d = 0
  const Isometry3 T_ref_plane = planeFrame(normal, d);
  EXPECT_NEAR(normal.dot(T_ref_plane.translation()) + d, 0.0, 1e-12);
  EXPECT_NEAR((T_ref_plane.linear().col(2) - normal).norm(), 0.0, 1e-12);
  EXPECT_NEAR(T_ref_plane.linear().determinant(), 1.0, 1e-12);
  // A point 5 cm above the plane at plane coordinates (0.1, 0.2).
  const Vec3 p = T_ref_plane * Vec3(0.1, 0.2, 0.05);
  const std::vector<Vec2> uv = projectToPlane({p.cast<float>()}, T_ref_plane);
  ASSERT_EQ(uv.size(), 1u);
  EXPECT_NEAR((uv[0] - Vec2(0.1, 0.2)).norm(), 0.0, 1e-6);
  EXPECT_THROW(planeFrame(Vec3::Zero(), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace tactex::planning
