// The simulated rock-sampling site behind the cycle's interfaces: captures show the rocks still on the
// terrain, a grasp that holds a rock puts it in the bin (gone from the next capture), a missed one
// leaves every rock where the physics left it.

#include <tactex/models/mesh.hpp>
#include <tactex/sim/rock_site.hpp>
#include <tactex_test/terrain.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tactex::sim {
namespace {

TerrainScene twoRocks() {
  test::RockPlacement p;
  p.a = Eigen::Vector3d(0.02, 0.015, 0.0125);
  p.x = -0.04;
  test::RockPlacement n = p;
  n.x = 0.06;
  return test::flatTerrain({p, n});
}

int pixelsOf(const Image<std::uint16_t>& ids, std::uint16_t value) {
  return static_cast<int>(std::count(ids.data.begin(), ids.data.end(), value));
}

Isometry3 gripperOver(const TerrainScene& scene, const Rock& rock) {
  const Vec3 c = rock.T_world_rock * massProperties(rock.mesh, rock.mass).center;
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(c.x(), c.y(), scene.heightfield.height(c.x(), c.y()) + 0.045 * std::cos(0.25 * 3.14159265358979));
  return T;
}

TEST(SimulatedRockSite, AHeldRockLeavesTheTerrain) {
  const TerrainScene scene = twoRocks();
  SimulatedRockSite site(scene);
  const RangeImage before = site.capture();
  EXPECT_GT(pixelsOf(site.lastRockIds(), 1), 100);
  EXPECT_GT(pixelsOf(site.lastRockIds(), 2), 100);
  EXPECT_EQ(site.geometry().projector, sensorGeometry(scene.sensor).projector);

  const GraspReport report = site.grasp(gripperOver(scene, scene.rocks[0]));
  EXPECT_EQ(report.status, GraspReport::kHolding) << report.detail;
  EXPECT_GT(report.seconds, 1.0);
  ASSERT_EQ(site.grasps().size(), 1u);
  EXPECT_EQ(site.grasps()[0].picked, std::vector<int>{0});
  EXPECT_EQ(site.grasps()[0].execution.rock, 0);
  EXPECT_TRUE(site.picked()[0]);
  EXPECT_FALSE(site.picked()[1]);
  std::vector<int> kept;
  EXPECT_EQ(site.currentScene(&kept).rocks.size(), 1u);
  EXPECT_EQ(kept, std::vector<int>{1});

  const RangeImage after = site.capture();
  EXPECT_EQ(pixelsOf(site.lastRockIds(), 1), 0);  // in the bin
  EXPECT_GT(pixelsOf(site.lastRockIds(), 2), 100);
  // Each capture has its own noise frame, and the picked rock's place now shows sand.
  EXPECT_NE(before.z.data, after.z.data);
}

TEST(SimulatedRockSite, AMissedGraspLeavesTheRocks) {
  const TerrainScene scene = twoRocks();
  SimulatedRockSite site(scene);
  Isometry3 T = gripperOver(scene, scene.rocks[0]);
  T.translation().y() += 0.10;  // beside both
  const GraspReport report = site.grasp(T);
  EXPECT_EQ(report.status, GraspReport::kEmpty) << report.detail;
  EXPECT_FALSE(site.picked()[0]);
  EXPECT_FALSE(site.picked()[1]);
  for (size_t i = 0; i < 2; ++i)  // settled only
    EXPECT_LT((site.rockPoses()[i].translation() - scene.rocks[i].T_world_rock.translation()).norm(), 0.003);
  site.capture();
  EXPECT_GT(pixelsOf(site.lastRockIds(), 1), 100);
}

TEST(SimulatedRockSite, BadInputThrows) {
  const TerrainScene scene = twoRocks();
  GraspExecutionSettings bad;
  bad.jaw_radius = -1.0;
  EXPECT_THROW(SimulatedRockSite(scene, bad), std::invalid_argument);
  SimulatedRockSite site(scene);
  Isometry3 T = Isometry3::Identity();
  T.translation().x() = std::nan("");
  EXPECT_THROW(site.grasp(T), std::invalid_argument);
}

}  // namespace
}  // namespace tactex::sim
