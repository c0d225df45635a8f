// Correspondence targets (kd-tree nearest neighbour, projective window), normals and voxel
// downsampling against brute force and analytic ground truth.

#include <tactex/solvers/correspondence.hpp>
#include <tactex/solvers/normals.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace tactex::solvers {
namespace {

const float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

std::vector<Eigen::Vector3f> uniformCloud(size_t n, float half, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-half, half);
  std::vector<Eigen::Vector3f> points(n);
  for (auto& p : points) p = Eigen::Vector3f(u(rng), u(rng), u(rng));
  return points;
}

// Index and squared distance of the brute-force nearest finite point (-1 if the cloud is empty).
int bruteNearest(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& q, float& best) {
  int index = -1;
  best = std::numeric_limits<float>::infinity();
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    const float d = (points[i] - q).squaredNorm();
    if (d < best) {
      best = d;
      index = static_cast<int>(i);
    }
  }
  return index;
}

void expectMatchesBruteForce(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& queries,
                             float radius, int& found_count) {
  std::vector<Eigen::Vector3f> normals(points.size());
  for (size_t i = 0; i < points.size(); ++i) normals[i] = Eigen::Vector3f(static_cast<float>(i), 0.0f, 0.0f);
  const NearestNeighborTarget target(points, normals, radius);
  found_count = 0;
  std::int32_t previous = -1;  // the last query's answer: a hint from elsewhere in the tree
  for (size_t k = 0; k < queries.size(); ++k) {
    const Eigen::Vector3f& q = queries[k];
    float best = 0.0f;
    const int brute = bruteNearest(points, q, best);
    TargetPoint out;
    const bool found = target.find(q, radius, out);
    const bool expected = brute >= 0 && best <= radius * radius;
    ASSERT_EQ(found, expected) << "query " << k << " brute distance " << std::sqrt(best);
    // Searches that climb from a hint's leaf (the last answer, the brute-force answer) agree.
    for (const std::int32_t hint : {previous, static_cast<std::int32_t>(brute)}) {
      TargetPoint near;
      ASSERT_EQ(target.findNear(q, radius, hint, 0.0f, near), found) << "query " << k << " hint " << hint;
      if (found) {
        EXPECT_EQ(near.squared_distance, out.squared_distance) << "query " << k << " hint " << hint;
      }
    }
    if (!found) continue;
    previous = out.index;
    ++found_count;
    // Equal distance (a tie may pick another point at the same distance).
    EXPECT_NEAR(out.squared_distance, best, 1e-6f * best + 1e-12f) << k;
    EXPECT_NEAR((out.point - q).squaredNorm(), best, 1e-6f * best + 1e-12f) << k;
    // The normal is the found point's own (the test normals encode the index).
    const auto i = static_cast<size_t>(out.normal.x());
    ASSERT_LT(i, points.size());
    EXPECT_EQ(points[i], out.point) << k;
  }
}

TEST(NearestNeighborTarget, MatchesBruteForceOnRandomClouds) {
  std::mt19937 rng(42);
  for (const size_t n : {1u, 7u, 100u, 5000u}) {
    const std::vector<Eigen::Vector3f> points = uniformCloud(n, 0.5f, rng);
    const std::vector<Eigen::Vector3f> queries = uniformCloud(2000, 0.6f, rng);  // some outside the cloud
    for (const float radius : {0.02f, 0.1f, 2.0f}) {
      SCOPED_TRACE(::testing::Message() << "n " << n << " radius " << radius);
      int found = 0;
      expectMatchesBruteForce(points, queries, radius, found);
      if (radius == 2.0f) {
        EXPECT_EQ(found, 2000);  // every query within 2 m of some point
      }
    }
  }
}

// A grid: many points share each coordinate, so points lie on the splitting planes and on the
// cells' walls, and queries on grid points and midpoints tie exactly.
TEST(NearestNeighborTarget, MatchesBruteForceOnAGridWithPointsOnTheSplits) {
  std::vector<Eigen::Vector3f> points;
  constexpr float kStep = 0.01f;  // m
  for (int x = 0; x < 16; ++x)
    for (int y = 0; y < 16; ++y)
      for (int z = 0; z < 4; ++z)
        points.emplace_back(kStep * static_cast<float>(x), kStep * static_cast<float>(y), kStep * static_cast<float>(z));
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> cell(0, 15);
  std::uniform_int_distribution<int> half(0, 2);
  std::vector<Eigen::Vector3f> queries;
  for (int i = 0; i < 1500; ++i)
    queries.emplace_back(kStep * (static_cast<float>(cell(rng)) + 0.5f * static_cast<float>(half(rng))),
                         kStep * (static_cast<float>(cell(rng)) + 0.5f * static_cast<float>(half(rng))),
                         kStep * (static_cast<float>(cell(rng) % 4) + 0.5f * static_cast<float>(half(rng))));
  int found = 0;
  expectMatchesBruteForce(points, queries, 0.05f, found);
  EXPECT_EQ(found, 1500);
}

TEST(NearestNeighborTarget, MatchesBruteForceOnClusteredCloudsWithDuplicatesAndNaN) {
  std::mt19937 rng(7);
  std::normal_distribution<float> g(0.0f, 0.01f);
  std::vector<Eigen::Vector3f> points;
  for (int c = 0; c < 20; ++c) {
    const Eigen::Vector3f centre(0.05f * static_cast<float>(c), 0.0f, 0.01f * static_cast<float>(c % 3));
    for (int i = 0; i < 200; ++i) points.push_back(centre + Eigen::Vector3f(g(rng), g(rng), g(rng)));
  }
  for (int i = 0; i < 300; ++i) points.push_back(Eigen::Vector3f(0.3f, 0.1f, 0.0f));  // one point, many times
  for (int i = 0; i < 50; ++i) points.push_back(Eigen::Vector3f(kNan, 0.0f, 0.0f));
  std::vector<Eigen::Vector3f> queries = uniformCloud(1000, 0.6f, rng);
  for (size_t i = 0; i < 500; ++i) queries.push_back(points[i * 7 % 4000] + Eigen::Vector3f(g(rng), g(rng), g(rng)));
  queries.push_back(Eigen::Vector3f(0.3f, 0.1f, 0.0f));
  int found = 0;
  expectMatchesBruteForce(points, queries, 0.03f, found);
  EXPECT_GT(found, 500);
  const NearestNeighborTarget target(points, {}, 0.03f);
  EXPECT_EQ(target.size(), points.size() - 50);  // NaN points are not indexed
  EXPECT_FALSE(target.hasNormals());
}

// findNear: the same answer as find() whatever the hint, and a stable distance that keeps its promise
// (every query within it has the same nearest point, by brute force) and is not needlessly small.
TEST(NearestNeighborTarget, FindNearHintsAndStableDistance) {
  std::mt19937 rng(21);
  const std::vector<Eigen::Vector3f> points = uniformCloud(3000, 0.1f, rng);
  const float radius = 0.02f;
  const NearestNeighborTarget target(points, {}, radius);
  const std::vector<Eigen::Vector3f> queries = uniformCloud(1500, 0.11f, rng);
  std::uniform_int_distribution<int> any_point(0, 2999);
  std::normal_distribution<float> g(0.0f, 1.0f);
  int stable_count = 0;
  for (size_t k = 0; k < queries.size(); ++k) {
    const Eigen::Vector3f& q = queries[k];
    TargetPoint plain;
    const bool found = target.find(q, radius, plain);
    for (const int hint : {-1, any_point(rng), plain.index}) {
      for (const float cap : {0.0f, 0.0005f, 0.005f}) {
        TargetPoint near;
        ASSERT_EQ(target.findNear(q, radius, hint, cap, near), found) << k;
        if (!found) continue;
        EXPECT_FLOAT_EQ(near.squared_distance, plain.squared_distance) << k;
        EXPECT_EQ(near.point, points[static_cast<size_t>(near.index)]) << k;
        ASSERT_GE(near.stable_distance, 0.0f);
        ASSERT_LE(near.stable_distance, cap);
        // Brute force: d1, d2 of the two nearest; the promise is min(cap, (min(d2, radius) - d1) / 2).
        float d1 = std::numeric_limits<float>::infinity(), d2 = d1;
        for (const auto& p : points) {
          const float d = (p - q).norm();
          if (d < d1) {
            d2 = d1;
            d1 = d;
          } else if (d < d2) {
            d2 = d;
          }
        }
        const float promise = std::min(cap, 0.5f * (std::min(d2, radius) - d1));
        EXPECT_NEAR(near.stable_distance, promise, 1e-6f) << k;
        if (near.stable_distance <= 0.0f) continue;
        ++stable_count;
        for (int trial = 0; trial < 5; ++trial) {  // moved queries keep the nearest point
          const Eigen::Vector3f q2 =
              q + 0.999f * near.stable_distance * Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
          float best = std::numeric_limits<float>::infinity();
          for (const auto& p : points) best = std::min(best, (p - q2).squaredNorm());
          EXPECT_NEAR((near.point - q2).squaredNorm(), best, 1e-9f) << k;
        }
      }
    }
  }
  EXPECT_GT(stable_count, 1000);
}

TEST(NearestNeighborTarget, RadiusIsRespectedAndBounded) {
  const std::vector<Eigen::Vector3f> points = {{0.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}};
  const NearestNeighborTarget target(points, {}, 0.5f);
  TargetPoint out;
  EXPECT_TRUE(target.find({0.25f, 0.0f, 0.0f}, 0.25f, out));  // exactly at the radius: found
  EXPECT_EQ(out.point, points[0]);
  EXPECT_TRUE(out.normal.array().isNaN().all());  // no normals given
  EXPECT_FLOAT_EQ(out.squared_distance, 0.0625f);
  EXPECT_FALSE(target.find({0.25f, 0.0f, 0.0f}, 0.2499f, out));
  EXPECT_FALSE(target.find({0.5f, 0.4f, 0.0f}, 0.5f, out));  // 0.64 m from both
  EXPECT_TRUE(target.find({0.9f, 0.1f, 0.0f}, 0.5f, out));
  EXPECT_EQ(out.point, points[1]);
  EXPECT_FALSE(target.find({kNan, 0.0f, 0.0f}, 0.5f, out));
  EXPECT_THROW(target.find({0.0f, 0.0f, 0.0f}, 0.6f, out), std::invalid_argument);  // beyond max_radius
  EXPECT_THROW(NearestNeighborTarget(points, {Eigen::Vector3f::UnitZ()}, 0.5f), std::invalid_argument);
  EXPECT_THROW(NearestNeighborTarget(points, {}, 0.0f), std::invalid_argument);
  const NearestNeighborTarget empty({}, {}, 1.0f);
  EXPECT_EQ(empty.size(), 0u);
  EXPECT_FALSE(empty.find({0.0f, 0.0f, 0.0f}, 1.0f, out));
}

// A 40 x 30 organized grid of the plane z = 1 (camera frame), NaN holes, normals (0, 0, -1).
struct Grid {
  Intrinsics K{40, 30, 50.0, 50.0, 19.5, 14.5};
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  Grid() {
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        points.emplace_back(static_cast<float>((u - K.cx) / K.fx), static_cast<float>((v - K.cy) / K.fy), 1.0f);
        normals.emplace_back(0.0f, 0.0f, -1.0f);
      }
  }
  size_t at(int u, int v) const { return static_cast<size_t>(v * K.width + u); }
};

TEST(ProjectiveTarget, FindsThePixelAndSearchesTheWindow) {
  Grid g;
  const ProjectiveTarget target(g.K, g.points, g.normals, {}, 2);
  EXPECT_EQ(target.size(), 1200u);
  EXPECT_TRUE(target.hasNormals());
  TargetPoint out;
  // A point slightly in front of pixel (10, 7): that pixel's point, its normal.
  const Eigen::Vector3f q = g.points[g.at(10, 7)] * 0.99f;
  ASSERT_TRUE(target.find(q, 0.05f, out));
  EXPECT_EQ(out.point, g.points[g.at(10, 7)]);
  EXPECT_EQ(out.normal, Eigen::Vector3f(0.0f, 0.0f, -1.0f));
  EXPECT_NEAR(out.squared_distance, (q - out.point).squaredNorm(), 1e-12);
  // Hole at (10, 7) and its 3 x 3 neighbourhood: the window (5 x 5) still finds a point 2 pixels off.
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du) g.points[g.at(10 + du, 7 + dv)] = Eigen::Vector3f::Constant(kNan);
  const ProjectiveTarget holed(g.K, g.points, g.normals, {}, 2);
  EXPECT_EQ(holed.size(), 1191u);
  ASSERT_TRUE(holed.find(q, 0.05f, out));
  // The closest finite point of the 5 x 5 window (brute force), two pixels off the centre.
  float best = std::numeric_limits<float>::infinity();
  size_t best_pixel = 0;
  for (int v = 5; v <= 9; ++v)
    for (int u = 8; u <= 12; ++u) {
      const float d = (g.points[g.at(u, v)] - q).squaredNorm();
      if (d < best) {
        best = d;
        best_pixel = g.at(u, v);
      }
    }
  EXPECT_EQ(out.point, g.points[best_pixel]);
  EXPECT_FLOAT_EQ(out.squared_distance, best);
  const int bu = static_cast<int>(best_pixel % 40), bv = static_cast<int>(best_pixel / 40);
  EXPECT_EQ(std::max(std::abs(bu - 10), std::abs(bv - 7)), 2);
  // Window 1 does not reach past the hole.
  const ProjectiveTarget narrow(g.K, g.points, g.normals, {}, 1);
  EXPECT_FALSE(narrow.find(q, 0.05f, out));
  // max_distance is respected.
  EXPECT_FALSE(holed.find(q, 0.03f, out));
}

TEST(ProjectiveTarget, UseMaskBehindCameraOutsideImage) {
  const Grid g;
  std::vector<std::uint8_t> use(g.points.size(), 1);
  use[g.at(20, 15)] = 0;
  const ProjectiveTarget target(g.K, g.points, {}, use, 0);
  EXPECT_EQ(target.size(), 1199u);
  EXPECT_FALSE(target.hasNormals());
  TargetPoint out;
  EXPECT_FALSE(target.find(g.points[g.at(20, 15)], 0.1f, out));  // excluded pixel, window 0
  ASSERT_TRUE(target.find(g.points[g.at(21, 15)], 0.1f, out));
  EXPECT_TRUE(out.normal.array().isNaN().all());
  EXPECT_FALSE(target.find({0.0f, 0.0f, 0.0f}, 0.1f, out));    // z = 0
  EXPECT_FALSE(target.find({0.0f, 0.0f, -1.0f}, 0.1f, out));   // behind the camera
  EXPECT_FALSE(target.find({2.0f, 0.0f, 1.0f}, 10.0f, out));   // projects outside the image
  EXPECT_FALSE(target.find({kNan, 0.0f, 1.0f}, 10.0f, out));
}

TEST(ProjectiveTarget, ValidatesSizes) {
  const Grid g;
  const std::vector<Eigen::Vector3f> short_points(g.points.begin(), g.points.end() - 1);
  EXPECT_THROW(ProjectiveTarget(g.K, short_points, {}), std::invalid_argument);
  EXPECT_THROW(ProjectiveTarget(g.K, g.points, short_points), std::invalid_argument);
  const std::vector<std::uint8_t> short_use(10, 1);
  EXPECT_THROW(ProjectiveTarget(g.K, g.points, {}, short_use), std::invalid_argument);
  EXPECT_THROW(ProjectiveTarget(g.K, g.points, {}, {}, -1), std::invalid_argument);
  Intrinsics bad = g.K;
  bad.fx = 0.0;
  EXPECT_THROW(ProjectiveTarget(bad, g.points, {}), std::invalid_argument);
}

double angleDeg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  // atan2 of |a x b| and a . b, in double: acos of a float dot cannot resolve below ~0.02 deg.
  const Eigen::Vector3d ad = a.cast<double>(), bd = b.cast<double>();
  return std::atan2(ad.cross(bd).norm(), ad.dot(bd)) * 180.0 / kPi;
}

TEST(EstimateNormals, PlaneIsExactAndOrientedToTheViewpoint) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  // z = 0.5 x + 0.2 y + 0.3: normal (-0.5, -0.2, 1) / |.|.
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 3000; ++i) {
    const float x = u(rng), y = u(rng);
    points.emplace_back(x, y, 0.5f * x + 0.2f * y + 0.3f);
  }
  const Eigen::Vector3f truth = Eigen::Vector3f(-0.5f, -0.2f, 1.0f).normalized();
  for (const float side : {1.0f, -1.0f}) {
    const Eigen::Vector3f viewpoint(0.0f, 0.0f, 0.3f + side * 1.0f);
    const std::vector<Eigen::Vector3f> normals = estimateNormals(points, 0.01f, 30, viewpoint);
    ASSERT_EQ(normals.size(), points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      ASSERT_TRUE(normals[i].allFinite()) << i;
      EXPECT_NEAR(normals[i].norm(), 1.0f, 1e-5f);
      EXPECT_LT(angleDeg(normals[i], side * truth), 0.01) << i;
    }
  }
}

TEST(EstimateNormals, SphereIsRadialNaNWhereTooFewNeighbours) {
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0.0f, 1.0f);
  const Eigen::Vector3f centre(0.1f, -0.2f, 0.8f);
  const float r = 0.1f;
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 20000; ++i) points.push_back(centre + r * Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized());
  points.push_back(centre + Eigen::Vector3f(0.5f, 0.0f, 0.0f));  // isolated: no neighbours
  points.push_back(Eigen::Vector3f::Constant(kNan));
  // Seen from the centre, normals point inwards.
  const std::vector<Eigen::Vector3f> normals = estimateNormals(points, 0.01f, 30, centre);
  double worst = 0.0;
  for (size_t i = 0; i + 2 < points.size(); ++i) {
    ASSERT_TRUE(normals[i].allFinite()) << i;
    worst = std::max(worst, angleDeg(normals[i], centre - points[i]));
  }
  // 30 neighbours of 20k on a 10 cm sphere span ~1.3 cm: the chord tilt is well below a degree; the
  // bound also catches a flipped (180 deg) or tangent (90 deg) normal.
  EXPECT_LT(worst, 1.5);
  EXPECT_TRUE(normals[points.size() - 2].array().isNaN().all());
  EXPECT_TRUE(normals[points.size() - 1].array().isNaN().all());
  EXPECT_THROW(estimateNormals(points, 0.0f), std::invalid_argument);
  EXPECT_THROW(estimateNormals(points, 0.01f, 2), std::invalid_argument);
}

TEST(VoxelDownsample, CentroidsCountsAndOrderOfFirstOccurrence) {
  const float voxel = 0.01f;
  const std::vector<Eigen::Vector3f> points = {
      {0.0012f, 0.0012f, 0.0012f},  // voxel (0, 0, 0)
      {-0.0005f, 0.0f, 0.0f},       // voxel (-1, 0, 0): floor, not truncation
      {0.0088f, 0.0088f, 0.0088f},  // voxel (0, 0, 0)
      {kNan, 0.0f, 0.0f},           // dropped
      {0.0150f, 0.0f, 0.0f},        // voxel (1, 0, 0)
      {-0.0015f, 0.0f, 0.0f},       // voxel (-1, 0, 0)
      {0.0050f, 0.0050f, 0.0050f},  // voxel (0, 0, 0)
  };
  const std::vector<Eigen::Vector3f> out = voxelDownsample(points, voxel);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_TRUE(out[0].isApprox(Eigen::Vector3f::Constant(0.005f), 1e-5f));
  EXPECT_TRUE(out[1].isApprox(Eigen::Vector3f(-0.001f, 0.0f, 0.0f), 1e-5f));
  EXPECT_TRUE(out[2].isApprox(Eigen::Vector3f(0.015f, 0.0f, 0.0f), 1e-5f));
  EXPECT_THROW(voxelDownsample(points, 0.0f), std::invalid_argument);
  EXPECT_THROW(voxelDownsample(points, -1.0f), std::invalid_argument);
  EXPECT_TRUE(voxelDownsample({}, voxel).empty());
}

TEST(VoxelDownsample, RandomCloudOnePointPerOccupiedVoxelInsideIt) {
  std::mt19937 rng(11);
  const std::vector<Eigen::Vector3f> points = uniformCloud(20000, 0.05f, rng);
  const float voxel = 0.01f;  // 10 x 10 x 10 voxels over the cube, each holding ~20 points
  const std::vector<Eigen::Vector3f> out = voxelDownsample(points, voxel);
  EXPECT_EQ(out.size(), 1000u);
  for (const auto& c : out) {
    const Eigen::Vector3f cell = (c / voxel).array().floor();
    const Eigen::Vector3f offset = c / voxel - cell;  // the centroid of ~20 uniform points: near 0.5
    EXPECT_TRUE((offset.array() > 0.15f).all() && (offset.array() < 0.85f).all()) << c.transpose();
  }
  EXPECT_EQ(voxelDownsample(points, voxel), out);  // deterministic
}

}  // namespace
}  // namespace tactex::solvers
