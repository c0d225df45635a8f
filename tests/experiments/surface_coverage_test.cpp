// Completeness against a true mesh (exploration issue): the resting face is not counted, and the
// share follows the area the points cover, on a cube whose faces are known.

#include <tactex/experiments/surface_coverage.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace tactex::experiments {
namespace {

TEST(SurfaceCoverage, ACubesTopCoversAFifthOfItsExposedSurfacePlusTheBandWithinReach) {
  // A 10 cm cube resting on the table: five faces of 100 cm^2 count, the bottom one does not.
  Isometry3 T_world_cube = Isometry3::Identity();
  T_world_cube.translation() = Vec3(0.2, -0.1, 0.05);
  const TriangleMesh cube = makeBox(Vec3(0.1, 0.1, 0.1));
  const SurfaceCoverage coverage(cube, T_world_cube);
  // About 500 cm^2 / (2 mm)^2 samples.
  EXPECT_NEAR(static_cast<double>(coverage.samples()), 0.05 / (SurfaceCoverage::kSpacing * SurfaceCoverage::kSpacing), 1500.0);

  const std::vector<Eigen::Vector3f> everywhere = surfaceSamples(cube, T_world_cube, 0.001, false);
  EXPECT_DOUBLE_EQ(coverage.share(everywhere), 1.0);
  EXPECT_DOUBLE_EQ(coverage.share({}), 0.0);
  // Points on the bottom face only: they reach the sides' lowest 5 mm (4 x 10 cm x 5 mm = 20 cm^2).
  std::vector<Eigen::Vector3f> bottom, top;
  for (const Eigen::Vector3f& p : everywhere) {
    if (p.z() < 1e-6) bottom.push_back(p);
    if (p.z() > 0.1 - 1e-6) top.push_back(p);
  }
  ASSERT_FALSE(bottom.empty());
  ASSERT_FALSE(top.empty());
  EXPECT_NEAR(coverage.share(bottom), 20.0 / 500.0, 0.01);
  // The top face (100 cm^2) and the same band at the top of the sides.
  EXPECT_NEAR(coverage.share(top), 120.0 / 500.0, 0.01);
}

}  // namespace
}  // namespace tactex::experiments
