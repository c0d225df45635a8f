// supportColumns: what an object standing on its support hides below its model's points is filled
// from the footprint's rim down to the plane, and nothing else.

#include <tactex/perception/support_columns.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace tactex::perception {
namespace {

constexpr double kStep = 0.002;  // m
constexpr double kA = 0.04, kB = 0.03, kHeight = 0.12;  // half-sizes and height of the box, m

Eigen::Vector3f f3(double x, double y, double z) { return Eigen::Vector3d(x, y, z).cast<float>(); }

/// Points of a box standing on z = 0 (frame: centred on its footprint), every 2 mm: its top and, of
/// its sides, only what lies above `side_from` (m).
std::vector<Eigen::Vector3f> boxPoints(double side_from) {
  std::vector<Eigen::Vector3f> p;
  for (double x = -kA; x <= kA + 1e-9; x += kStep)
    for (double y = -kB; y <= kB + 1e-9; y += kStep) p.push_back(f3(x, y, kHeight));
  for (double z = side_from; z < kHeight; z += kStep) {
    for (double x = -kA; x <= kA + 1e-9; x += kStep) p.push_back(f3(x, -kB, z)), p.push_back(f3(x, kB, z));
    for (double y = -kB; y <= kB + 1e-9; y += kStep) p.push_back(f3(-kA, y, z)), p.push_back(f3(kA, y, z));
  }
  return p;
}

Plane floorPlane() { return Plane{Eigen::Vector3d::UnitZ(), 0.0}; }

double nearest(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& q) {
  double best = 1e9;
  for (const Eigen::Vector3f& p : points) best = std::min(best, static_cast<double>((p - q).norm()));
  return best;
}

TEST(SupportColumns, FillABoxsSidesBelowWhatTheModelHoldsDownToThePlane) {
  const std::vector<Eigen::Vector3f> model = boxPoints(0.07);  // sides measured above 7 cm only
  const std::vector<Eigen::Vector3f> columns = supportColumns(model, floorPlane(), kStep);
  ASSERT_FALSE(columns.empty());
  for (const Eigen::Vector3f& p : columns) {
    // In the footprint's rim (within a cell of the sides), between the plane and the sides' lowest point.
    EXPECT_LE(std::abs(p.x()), kA + 1e-6);
    EXPECT_LE(std::abs(p.y()), kB + 1e-6);
    EXPECT_TRUE(std::abs(p.x()) >= kA - 2 * kStep || std::abs(p.y()) >= kB - 2 * kStep) << p.transpose() << " is inside";
    EXPECT_GE(p.z(), -1e-6);
    // Below the sides' lowest point, or along a side the model holds (a rim cell the side's points
    // fell just beside, holding only the top's).
    if (p.z() > 0.07 + 1e-6) {
      EXPECT_LE(nearest(model, p), 1.5 * kStep) << p.transpose();
    }
  }
  // Every point of the sides below 7 cm is within a step of a column.
  double worst = 0.0;
  for (double z = 0.004; z < 0.07; z += 0.01) {
    for (double x = -kA; x <= kA; x += 0.01) {
      worst = std::max(worst, nearest(columns, f3(x, -kB, z)));
      worst = std::max(worst, nearest(columns, f3(x, kB, z)));
    }
    for (double y = -kB; y <= kB; y += 0.01) worst = std::max(worst, nearest(columns, f3(kA, y, z)));
  }
  EXPECT_LE(worst, 1.5 * kStep);
}

TEST(SupportColumns, AModelThatReachesThePlaneAddsNothing) {
  EXPECT_TRUE(supportColumns(boxPoints(0.001), floorPlane(), kStep).empty());
  EXPECT_TRUE(supportColumns({}, floorPlane(), kStep).empty());
  // Points at or under the plane add nothing either.
  EXPECT_TRUE(supportColumns({f3(0, 0, 0), f3(0.01, 0, -0.02)}, floorPlane(), kStep).empty());
}

TEST(SupportColumns, FollowTheSupportInTheModelsFrame) {
  // The same box seen in a frame where the support is tilted and offset: the columns are the same
  // points, moved with it.
  const Eigen::Isometry3d T_obj_box = Eigen::Translation3d(0.3, -0.1, 0.9) *
                                      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, 0.5).normalized());
  std::vector<Eigen::Vector3f> moved;
  for (const Eigen::Vector3f& p : boxPoints(0.07)) moved.push_back((T_obj_box * p.cast<double>()).cast<float>());
  const Plane plane_obj = planeInFrame(floorPlane(), T_obj_box.inverse());
  const std::vector<Eigen::Vector3f> columns = supportColumns(moved, plane_obj, kStep);
  ASSERT_GT(columns.size(), 100u);
  for (const Eigen::Vector3f& p : columns) {
    const Eigen::Vector3d q = T_obj_box.inverse() * p.cast<double>();  // back in the box's frame
    EXPECT_GE(q.z(), -1e-5);
    // Below the sides' lowest point, or within the rim's wide cell (2 steps) of a side the model holds.
    if (q.z() > 0.07 + 1e-5) {
      EXPECT_LE(nearest(moved, p), 2.0 * 2.0 * kStep) << q.transpose();
    }
    EXPECT_LE(std::abs(q.x()), kA + kStep);
    EXPECT_LE(std::abs(q.y()), kB + kStep);
  }
}

TEST(SupportColumns, PlaneInFrameKeepsSignedDistances) {
  const Plane plane_a{Eigen::Vector3d(0.1, -0.7, 0.5).normalized(), 0.4};
  const Eigen::Isometry3d T_a_b = Eigen::Translation3d(-0.2, 0.5, 1.1) * Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitY());
  const Plane plane_b = planeInFrame(plane_a, T_a_b);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d p_b(u(rng), u(rng), u(rng));
    EXPECT_NEAR(plane_b.signedDistance(p_b), plane_a.signedDistance(T_a_b * p_b), 1e-12);
  }
}

TEST(SupportColumns, FillMisuseThrows) {
  ProjectedMask mask, columns;
  mask.mask = Image<std::uint8_t>(4, 4, 0), mask.depth = Image<float>(4, 4, 0.0f);
  columns.mask = Image<std::uint8_t>(3, 3, 0), columns.depth = Image<float>(3, 3, 0.0f);
  EXPECT_THROW(fillToSupport(mask, columns, Observation{}, floorPlane()), std::invalid_argument);  // sizes differ
  SupportFillSettings bad;
  bad.min_dark_width = 0;
  EXPECT_THROW(fillToSupport(mask, mask, Observation{}, floorPlane(), bad), std::invalid_argument);
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_TRUE(SupportFillSettings{}.validate().empty());
}

TEST(SupportColumns, MisuseThrows) {
  EXPECT_THROW(supportColumns(boxPoints(0.07), floorPlane(), 0.0), std::invalid_argument);
  EXPECT_THROW(supportColumns(boxPoints(0.07), floorPlane(), std::nan("")), std::invalid_argument);
  EXPECT_THROW(supportColumns(boxPoints(0.07), Plane{Eigen::Vector3d(0.0, 0.0, 2.0), 0.0}, kStep), std::invalid_argument);
}

}  // namespace
}  // namespace tactex::perception
