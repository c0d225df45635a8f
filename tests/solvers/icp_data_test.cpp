// ICP on real scans ($TACTEX_DATA_DIR): PCL's own ICP regression pair (bun0 -> bun4) and two
// Stanford bunny range scans against the ground truth of bun.conf.

#include <tactex/models/pcd_io.hpp>
#include <tactex/solvers/icp.hpp>
#include <tactex_test/fixtures.hpp>

#include "stanford_bunny.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

namespace tactex::solvers {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<Eigen::Vector3f> finitePoints(const OrganizedCloud& cloud) {
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : cloud.points)
    if (p.allFinite()) out.push_back(p);
  return out;
}

// PCL's test/registration/test_registration.cpp, TEST (PCL, IterativeClosestPoint): source bun0,
// target bun4 (setInputSource(bun0), setInputTarget(bun4)), 50 iterations, transformation epsilon
// 1e-8, max correspondence distance 0.05; its (now commented-out) regression values, 4 digits:
Eigen::Matrix4d pclRegression() {
  Eigen::Matrix4d T;
  T << 0.8806, 0.03648, -0.4724, 0.03453,  //
      -0.02354, 0.9992, 0.03326, -0.001519,  //
      0.4732, -0.01817, 0.8808, 0.04116,  //
      0.0, 0.0, 0.0, 1.0;
  return T;
}

TEST(IcpData, PclRegressionPairBun0ToBun4) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const std::vector<Eigen::Vector3f> source = finitePoints(readPcd(data + "/real/pcl/bun0.pcd"));
  const std::vector<Eigen::Vector3f> target = finitePoints(readPcd(data + "/real/pcl/bun4.pcd"));
  ASSERT_EQ(source.size(), 397u);
  ASSERT_EQ(target.size(), 361u);
  // Point-to-point without a robust loss: the plain ICP PCL runs there (SVD per iteration).
  IcpSettings settings;
  settings.metric = IcpMetric::kPointToPoint;
  settings.loss = RobustLoss::kNone;
  settings.max_correspondence_distance = 0.05;
  settings.max_iterations = 50;
  const NearestNeighborTarget search(target, {}, 0.05f);
  const IcpResult r = alignIcp(source, search, Isometry3::Identity(), settings);
  const Eigen::Matrix4d T = r.T_target_source.matrix();
  std::cout << "  bun0 -> bun4: " << toString(r.status) << " after " << r.iterations << " iterations, fitness "
            << r.fitness << ", rmse " << r.inlier_rmse << " m\n"
            << T << "\n";
  EXPECT_EQ(r.status, IcpStatus::kOk);
  const Eigen::Matrix4d expected = pclRegression();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(T(i, j), expected(i, j), 1e-2) << "(" << i << ", " << j << ")";
  // The other direction is the inverse, not PCL's matrix: the pair's direction is as stated.
  EXPECT_GT((r.T_target_source.inverse().matrix() - expected).cwiseAbs().maxCoeff(), 0.1);
}

// (Point-to-plane on this pair, with PCA normals of the sparse bun4, settles ~2 deg away from PCL's
// point-to-point result: a different objective with its own minimum, so it is not compared here.)

// Stanford bun045 -> bun000 (stanford_bunny.hpp: 2 mm voxels, normals on the target), point-to-plane
// with 1 cm then 5 mm gates from 3 deg / 4 mm off the truth. Errors against bun.conf, the translation
// measured at the source cloud's centroid.
TEST(IcpData, StanfordBun045ToBun000FineRegistration) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const test::BunnyPair pair = test::loadBunnyPair(data);
  EXPECT_GT(pair.source.size(), 5000u);
  EXPECT_LT(pair.source.size(), 10000u);
  EXPECT_NEAR(Eigen::AngleAxisd(pair.T_true.linear()).angle() * 180.0 / kPi, 34.3, 0.2);  // the data README's
  const test::BunnyPair::Error start = pair.error(pair.T_initial);
  EXPECT_NEAR(start.rotation_deg, 3.0, 1e-6);
  const NearestNeighborTarget search(pair.target, pair.target_normals, 0.01f);
  const IcpResult r = alignIcpMultiScale(pair.source, search, pair.T_initial, {0.01, 0.005});  // Tukey
  const test::BunnyPair::Error e = pair.error(r.T_target_source);
  std::cout << "  bun045 -> bun000: " << pair.source.size() << " -> " << pair.target.size() << " points, from "
            << start.rotation_deg << " deg / " << start.translation_mm << " mm: " << toString(r.status) << " after "
            << r.iterations << " iterations, " << e.rotation_deg << " deg, " << e.translation_mm << " mm, fitness "
            << r.fitness << ", " << 1e3 * r.seconds << " ms\n";
  EXPECT_EQ(r.status, IcpStatus::kOk);
  EXPECT_LE(e.rotation_deg, 0.1);
  EXPECT_LE(e.translation_mm, 0.1);
  EXPECT_GT(r.fitness, 0.8);
}

// From the raw scan poses (identity: 34 deg, 35 mm at the centroid), a coarse-to-fine schedule.
TEST(IcpData, StanfordBun045ToBun000FromIdentityCoarseToFine) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const test::BunnyPair pair = test::loadBunnyPair(data);
  const NearestNeighborTarget search(pair.target, pair.target_normals, 0.05f);
  const IcpResult fine_only = alignIcpMultiScale(pair.source, search, Isometry3::Identity(), {0.01, 0.005});
  EXPECT_GT(pair.error(fine_only.T_target_source).rotation_deg, 1.0);  // a 1 cm gate cannot start here
  const IcpResult r = alignIcpMultiScale(pair.source, search, Isometry3::Identity(), {0.05, 0.02, 0.01, 0.005});
  const test::BunnyPair::Error e = pair.error(r.T_target_source);
  std::cout << "  bun045 -> bun000 from identity: " << toString(r.status) << " after " << r.iterations
            << " iterations, " << e.rotation_deg << " deg, " << e.translation_mm << " mm\n";
  EXPECT_EQ(r.status, IcpStatus::kOk);
  EXPECT_LE(e.rotation_deg, 0.1);
  EXPECT_LE(e.translation_mm, 0.1);
}

}  // namespace
}  // namespace tactex::solvers
