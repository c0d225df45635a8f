// Scoring the rock perception against ground truth: the full-view size error (the same superquadric
// fit on the true exposed part's vertices) is near zero for a smooth rock, below what the sensor's
// partial view scores there, and grows with the rock's bumps.

#include <tactex/experiments/rock_perception.hpp>
#include <tactex/sim/rock_site.hpp>
#include <tactex_test/terrain.hpp>

#include <gtest/gtest.h>

#include <cstdio>

namespace tactex::experiments {
namespace {

DetectionScore scoreOneRock(double irregularity) {
  test::RockPlacement p;
  p.a = Eigen::Vector3d(0.02, 0.015, 0.0125);
  p.yaw = 0.4;
  p.irregularity = irregularity;
  sim::SimulatedRockSite site(test::flatTerrain({p}, 3));
  const RangeImage image = site.capture();
  const RockPerceptionResult perceived = perceiveRocks(image, site.geometry());
  const RockPerceptionScores scores = scoreRockPerception(perceived, site.initialScene(), site.lastRockIds());
  EXPECT_EQ(scores.detections_matched, 1);
  if (scores.detections.empty()) return {};
  return scores.detections.front();
}

TEST(RockScoring, TheFullViewSizeErrorIsTheShapeModelsOwnError) {
  const DetectionScore smooth = scoreOneRock(0.0);
  ASSERT_TRUE(smooth.matched);
  ASSERT_GE(smooth.size_error_full_view, 0.0);
  EXPECT_LT(smooth.size_error_full_view, 0.03) << "an ellipsoid's exposed part is nearly a superquadric";
  EXPECT_LE(smooth.size_error_full_view, smooth.size_error) << "the sensor's partial view cannot beat every side";
  const DetectionScore bumpy = scoreOneRock(0.15);
  std::printf("size error: smooth %.3f (full view %.3f), bumpy %.3f (full view %.3f)\n", smooth.size_error, smooth.size_error_full_view,
              bumpy.size_error, bumpy.size_error_full_view);
  ASSERT_TRUE(bumpy.matched);
  EXPECT_GT(bumpy.size_error_full_view, smooth.size_error_full_view) << "bumps widen the extents a superquadric cannot follow";
}

}  // namespace
}  // namespace tactex::experiments
