// Clam-shell grasps executed in MuJoCo on terrain scenes (rock paper Sec. 6): a centred grasp lifts
// the rock and holds it, a grasp beside it misses, the sand holds rocks where the scene puts them.

#include <tactex/models/mesh.hpp>
#include <tactex/models/terrain_io.hpp>
#include <tactex/sim/grasp_world.hpp>
#include <tactex_test/fixtures.hpp>
#include <tactex_test/terrain.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace tactex::sim {
namespace {

/// One 4 x 3 x 2.5 cm rock (long axis along x) on flat sand at the patch centre.
TerrainScene oneRock() {
  test::RockPlacement p;
  p.a = Eigen::Vector3d(0.02, 0.015, 0.0125);
  return test::flatTerrain({p});
}

/// That rock and a second one 8 cm along x: just beyond the jaws' reach (4.5 cm + 2 cm).
TerrainScene rockAndNeighbour() {
  test::RockPlacement p;
  p.a = Eigen::Vector3d(0.02, 0.015, 0.0125);
  test::RockPlacement n = p;
  n.x = 0.08;
  return test::flatTerrain({p, n});
}

Vec3 rockCenter(const Rock& rock) { return rock.T_world_rock * massProperties(rock.mesh, rock.mass).center; }

/// The open gripper centred over (x, y), hinge along world x, lowered until the rims touch the sand.
Isometry3 gripperAt(const TerrainScene& scene, double x, double y, const GraspExecutionSettings& s = {}) {
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(x, y, scene.heightfield.height(x, y) + s.jaw_radius * std::cos(s.open_angle / 2));
  return T;
}

TEST(GraspWorld, CentredGraspLiftsAndHoldsTheRock) {
  const TerrainScene scene = oneRock();
  const Vec3 c = rockCenter(scene.rocks[0]);
  const GraspExecutionSettings s;
  const GraspExecutionResult r = executeClamshellGrasp(scene, 0, gripperAt(scene, c.x(), c.y()), s);
  EXPECT_EQ(r.status, GraspExecutionResult::kLifted) << r.detail;
  EXPECT_EQ(r.rock, 0);
  EXPECT_FALSE(r.open_jaws_touched);
  EXPECT_GE(r.lifted_height, 0.045) << r.detail;
  EXPECT_LT(r.lifted_height, 0.09);  // it rose with the gripper, no more
  EXPECT_NEAR(r.held_seconds, s.hold, 0.01);
  ASSERT_EQ(r.displacement.size(), 1u);
  EXPECT_GE(r.displacement[0], 0.045);
  EXPECT_GT(r.seconds, s.hold);
  // Deterministic.
  const GraspExecutionResult again = executeClamshellGrasp(scene, 0, gripperAt(scene, c.x(), c.y()), s);
  EXPECT_EQ(again.lifted_height, r.lifted_height);
  EXPECT_EQ(again.steps, r.steps);
  std::printf("centred grasp: %s; %.1f mm, %.2f s simulated, %ld steps, %.2f s wall\n", r.detail.c_str(),
              1000 * r.lifted_height, r.seconds, r.steps, r.wall_seconds);
}

TEST(GraspWorld, WithoutATargetTheLiftedRockIsFound) {
  // As a gripper runs it: not told which rock is meant. The second rock stays; the first is the one
  // that rose, and the final poses say where each ended.
  const TerrainScene scene = rockAndNeighbour();
  const Vec3 c = rockCenter(scene.rocks[0]);
  const GraspExecutionResult r = executeClamshellGrasp(scene, gripperAt(scene, c.x(), c.y()));
  EXPECT_EQ(r.status, GraspExecutionResult::kLifted) << r.detail;
  EXPECT_EQ(r.rock, 0);
  EXPECT_EQ(r.lifted_rocks, std::vector<int>{0});
  ASSERT_EQ(r.final_poses.size(), 2u);
  EXPECT_GE(r.final_poses[0].translation().z() - scene.rocks[0].T_world_rock.translation().z(), 0.045);
  EXPECT_LT((r.final_poses[1].translation() - scene.rocks[1].T_world_rock.translation()).norm(), 0.002);
  // The same grasp told its target gives the same outcome.
  const GraspExecutionResult told = executeClamshellGrasp(scene, 0, gripperAt(scene, c.x(), c.y()));
  EXPECT_EQ(told.lifted_height, r.lifted_height);
  // Beside both rocks: nothing lifted, the target is whichever rose most, and it missed.
  const GraspExecutionResult none = executeClamshellGrasp(scene, gripperAt(scene, c.x(), c.y() + 0.10));
  EXPECT_EQ(none.status, GraspExecutionResult::kMissed) << none.detail;
  EXPECT_TRUE(none.lifted_rocks.empty());
}

TEST(GraspWorld, GraspBesideTheRockMisses) {
  const TerrainScene scene = oneRock();
  const Vec3 c = rockCenter(scene.rocks[0]);
  const GraspExecutionResult r = executeClamshellGrasp(scene, 0, gripperAt(scene, c.x(), c.y() + 0.10));
  EXPECT_EQ(r.status, GraspExecutionResult::kMissed) << r.detail;
  EXPECT_LT(r.max_lifted_height, 0.005);
  EXPECT_LT(r.displacement[0], 0.002);  // untouched: the jaws pass through the sand, not the rock
  EXPECT_EQ(r.held_seconds, 0.0);
  EXPECT_FALSE(r.open_jaws_touched);
}

TEST(GraspWorld, GraspLeavesTheNeighbourInPlace) {
  // The second rock lies along the hinge axis, beyond the jaws' reach.
  const TerrainScene scene = rockAndNeighbour();
  const Vec3 c = rockCenter(scene.rocks[0]);
  const GraspExecutionResult r = executeClamshellGrasp(scene, 0, gripperAt(scene, c.x(), c.y()));
  EXPECT_EQ(r.status, GraspExecutionResult::kLifted) << r.detail;
  EXPECT_FALSE(r.open_jaws_touched);
  ASSERT_EQ(r.displacement.size(), 2u);
  EXPECT_GE(r.displacement[0], 0.045);
  EXPECT_LT(r.displacement[1], 0.002);  // settling only (measured 0.7 mm)
  EXPECT_EQ(r.max_other_displacement, r.displacement[1]);
}

TEST(GraspWorld, OpenJawsPlacedOnTheRockAreReported) {
  // 4 cm to the side, the open jaw -y's rim lies inside the rock's footprint, under the sand.
  const TerrainScene scene = oneRock();
  const Vec3 c = rockCenter(scene.rocks[0]);
  const GraspExecutionResult r = executeClamshellGrasp(scene, 0, gripperAt(scene, c.x(), c.y() + 0.04));
  EXPECT_TRUE(r.open_jaws_touched);
  EXPECT_NE(r.status, GraspExecutionResult::kLifted) << r.detail;
}

TEST(GraspWorld, RocksRestWhereTheScenePutsThemOnUndulatingSand) {
  // Undulating sand (checks the hfield's orientation: a rock on the wrong heights would move), one
  // irregular rock on the surface and one 30 % buried (on its hidden support); the gripper far from
  // both.
  TerrainScene scene;
  scene.terrain.size = Eigen::Vector2d(0.3, 0.3);
  scene.terrain.roughness = 0.0;
  scene.terrain.undulation = 0.008;
  scene.terrain.undulation_scale = 0.15;
  scene.heightfield = makeHeightfield(scene.terrain, 7);
  for (int k = 0; k < 2; ++k) {
    Rock rock;
    rock.id = "rock" + std::to_string(k);
    rock.a = Eigen::Vector3d(0.02, 0.015, 0.0125);
    rock.shape_seed = static_cast<std::uint64_t>(k + 1);
    rock.mesh = makeRockMesh(rock);
    buryRock(rock, scene.heightfield, k == 0 ? -0.06 : 0.05, k == 0 ? 0.03 : -0.04, 0.3 * k, k == 0 ? 0.0 : 0.3);
    scene.rocks.push_back(rock);
  }
  GraspExecutionSettings s;
  s.hold = 0.2;
  const GraspExecutionResult r = executeClamshellGrasp(scene, 0, gripperAt(scene, 0.09, 0.09, s), s);
  EXPECT_EQ(r.status, GraspExecutionResult::kMissed) << r.detail;
  ASSERT_EQ(r.displacement.size(), 2u);
  // Irregular rocks rock onto a stable pose (measured 1.4 and 3.3 mm); on heights mirrored in y
  // rock 0 would fall 15 mm and rock 1 start 13 mm inside the sand.
  EXPECT_LT(r.displacement[0], 0.005);
  EXPECT_LT(r.displacement[1], 0.005);
  EXPECT_LT(r.max_other_displacement, 0.005);
}

TEST(GraspWorld, TheDefaultTerrainsRocksStayOnTheirSupports) {
  // Seeds 0 and 1 of the default terrain, the gripper far away: buried rocks stand in their hidden
  // wells. On a bare floor rock3 of seed 0 rolled off and fell through the world (38 m in 2 s).
  // Over seeds 0-49 (measured): 5 of 297 rocks settle by more than 5 mm, the most by 16.5 mm (seed 1).
  for (const std::uint64_t seed : {0u, 1u}) {
    const TerrainScene scene = loadTerrainScene(test::sourcePath("configs/scenes/rocks.yaml"), seed);
    Isometry3 far = Isometry3::Identity();
    far.translation() = Vec3(0.2, 0.2, 0.1);
    GraspExecutionSettings s;
    s.hold = 0.5;
    const GraspExecutionResult r = executeClamshellGrasp(scene, far, s);
    ASSERT_EQ(r.displacement.size(), scene.rocks.size());
    double worst = 0.0;
    for (size_t i = 0; i < scene.rocks.size(); ++i) {
      EXPECT_LT(r.displacement[i], 0.02) << "seed " << seed << " " << scene.rocks[i].id << " burial " << scene.rocks[i].burial;
      worst = std::max(worst, r.displacement[i]);
    }
    EXPECT_TRUE(r.lifted_rocks.empty());
    std::printf("seed %llu: %zu rocks, largest settling %.1f mm\n", static_cast<unsigned long long>(seed), scene.rocks.size(),
                1000 * worst);
  }
}

TEST(GraspWorld, InvalidInputsThrow) {
  const TerrainScene scene = oneRock();
  const Isometry3 T = gripperAt(scene, 0.0, 0.0);
  auto with = [](auto change) {
    GraspExecutionSettings s;
    change(s);
    return s;
  };
  EXPECT_EQ(GraspExecutionSettings{}.validate(), "");
  const GraspExecutionSettings bad[] = {
      with([](GraspExecutionSettings& s) { s.open_angle = 0.0; }),
      with([](GraspExecutionSettings& s) { s.open_angle = 3.2; }),
      with([](GraspExecutionSettings& s) { s.jaw_radius = -0.01; }),
      with([](GraspExecutionSettings& s) { s.lift = 0.0; }),
      with([](GraspExecutionSettings& s) { s.hold = -1.0; }),
      with([](GraspExecutionSettings& s) { s.jaw_torque = 0.0; }),
      with([](GraspExecutionSettings& s) { s.lift_force = 1.0; }),  // cannot carry the gripper
      with([](GraspExecutionSettings& s) { s.timestep = 0.0; }),
      with([](GraspExecutionSettings& s) { s.jaw_thickness = 0.05; }),
      with([](GraspExecutionSettings& s) { s.lift = std::nan(""); }),
  };
  for (const GraspExecutionSettings& s : bad) {
    EXPECT_NE(s.validate(), "");
    EXPECT_THROW(executeClamshellGrasp(scene, 0, T, s), std::invalid_argument);
  }
  EXPECT_THROW(executeClamshellGrasp(scene, 1, T), std::invalid_argument);
  EXPECT_THROW(executeClamshellGrasp(scene, -1, T), std::invalid_argument);
  TerrainScene empty = scene;
  empty.heightfield = Heightfield{};
  EXPECT_THROW(executeClamshellGrasp(empty, 0, T), std::invalid_argument);
}

}  // namespace
}  // namespace tactex::sim
