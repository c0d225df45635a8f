// The rock-sampling cycle (rock paper Sec. 1, 6) on simulated terrains: an isolated rock is found,
// planned for and picked up, and the next capture finds nothing left; a rock too big for the jaws is
// not attempted and says why; two touching rocks make the planner re-orient or skip naming the
// neighbour; the measured sand matches the true one. The simulator (sim) only provides the data.

#include <tactex/experiments/rock_cycle.hpp>
#include <tactex/sim/rock_site.hpp>
#include <tactex_test/terrain.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace tactex::experiments {
namespace {

TerrainScene isolatedRock() {
  test::RockPlacement p;
  p.a = Eigen::Vector3d(0.02, 0.015, 0.0125);
  p.yaw = 0.4;
  return test::flatTerrain({p});
}

TEST(RockCycle, AnIsolatedRockIsPickedUpAndNothingIsLeft) {
  sim::SimulatedRockSite site(isolatedRock());
  int sensed = 0, grasped = 0;
  RockCycleRecorder recorder;
  recorder.sensed = [&](int step) { EXPECT_EQ(step, sensed++); };
  recorder.grasped = [&](int, const GraspReport&) { ++grasped; };
  const RockCycleResult r = runRockCycle(site, site, {}, recorder);
  EXPECT_EQ(r.stop, RockCycleStop::kNothingLeft);
  EXPECT_EQ(r.grasps, 1);
  EXPECT_EQ(r.holding, 1);
  EXPECT_EQ(grasped, 1);
  ASSERT_EQ(r.steps.size(), 2u);
  EXPECT_EQ(sensed, 2);
  // The first capture: one detection, planned at the nominal yaw, grasped; the rock is in the bin.
  const RockCycleStep& first = r.steps[0];
  ASSERT_EQ(first.perception.detections.size(), 1u);
  ASSERT_EQ(first.chosen, 0);
  const GraspCandidate& c = first.candidates[0];
  EXPECT_EQ(c.plan.status, planning::GraspPlanStatus::kOk);
  EXPECT_EQ(c.plan.yaws_tried, 1);
  // Hinge along the rock's long axis (yaw 0.4), centred on it (within the perceived centre's error).
  EXPECT_LT(std::abs(std::remainder(c.plan.yaw - 0.4, 3.14159265358979)), 0.15);
  EXPECT_LT(c.target.center_of_mass.head<2>().norm(), 0.006);
  EXPECT_EQ(first.report.status, GraspReport::kHolding) << first.report.detail;
  EXPECT_TRUE(site.picked()[0]);
  // The second capture: the sand only.
  EXPECT_TRUE(r.steps[1].perception.detections.empty());
  EXPECT_EQ(r.steps[1].chosen, -1);
  EXPECT_GT(r.seconds_perception, 0.0);
  EXPECT_GT(r.wall_seconds_gripper, 0.0);
  EXPECT_GT(r.seconds_gripper, 1.0);
}

TEST(RockCycle, SurfaceModelPicksTheRockToo) {
  sim::SimulatedRockSite site(isolatedRock());
  RockCycleSettings settings;
  settings.model = RockModel::kSurface;
  const RockCycleResult r = runRockCycle(site, site, settings);
  EXPECT_EQ(r.holding, 1);
  ASSERT_FALSE(r.steps.empty());
  ASSERT_EQ(r.steps[0].chosen, 0);
  EXPECT_NE(r.steps[0].perception.detections[0].surface.status, perception::DeformableSurfaceStatus::kNoData);
  EXPECT_TRUE(site.picked()[0]);
}

TEST(RockCycle, ARockTooBigForTheJawsIsNotAttemptedAndSaysWhy) {
  test::RockPlacement big;
  big.a = Eigen::Vector3d(0.055, 0.04, 0.02);  // 11 cm long: beyond the jaws' 8 cm
  sim::SimulatedRockSite site(test::flatTerrain({big}));
  const RockCycleResult r = runRockCycle(site, site);
  EXPECT_EQ(r.grasps, 0);
  EXPECT_TRUE(site.grasps().empty());
  EXPECT_EQ(r.stop, RockCycleStop::kNothingLeft);
  ASSERT_EQ(r.steps.size(), 1u);
  ASSERT_FALSE(r.steps[0].candidates.empty());
  bool reported = false;
  for (const GraspCandidate& c : r.steps[0].candidates)
    if (c.has_model && c.plan.status == planning::GraspPlanStatus::kTooLarge) {
      reported = true;
      EXPECT_NE(c.skipped.find("above max_size"), std::string::npos) << c.skipped;
    }
  EXPECT_TRUE(reported);
}

TEST(RockCycle, TwoTouchingRocksAreReorientedOrSkippedNamingTheNeighbour) {
  // Long axes along x, end to end: the nominal hinge (along x) puts each jaw pair over the other rock.
  test::RockPlacement a;
  a.a = Eigen::Vector3d(0.025, 0.018, 0.015);
  a.x = -0.0255;
  test::RockPlacement b = a;
  b.x = 0.0255;
  sim::SimulatedRockSite site(test::flatTerrain({a, b}));
  const RangeImage image = site.capture();
  RockCycleSettings settings;
  const RockPerceptionResult perceived = perceiveRocks(image, site.geometry(), settings.perception);
  ASSERT_EQ(perceived.detections.size(), 2u);
  const Heightfield sand = sandFromRange(image, perceived.detections, settings.sand);
  const std::vector<GraspCandidate> candidates = planGrasps(perceived, sand, settings);
  ASSERT_EQ(candidates.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    const GraspCandidate& c = candidates[k];
    ASSERT_TRUE(c.has_model);
    const std::string other = "detection " + std::to_string(1 - k);
    ASSERT_FALSE(c.plan.blocking.empty()) << "the nominal yaw should hit the neighbour";
    EXPECT_EQ(c.plan.blocking.front(), other);
    if (c.plan.status == planning::GraspPlanStatus::kOk) {
      EXPECT_GT(c.plan.yaws_tried, 1);  // re-oriented
      EXPECT_GT(std::abs(std::remainder(c.plan.yaw - c.plan.nominal_yaw, 3.14159265358979)), 0.2);
    } else {
      EXPECT_EQ(c.plan.status, planning::GraspPlanStatus::kBlocked);
      EXPECT_NE(c.skipped.find(other), std::string::npos) << c.skipped;
    }
  }
  std::printf("touching rocks: %s (%d yaws), %s (%d yaws)\n", planning::toString(candidates[0].plan.status),
              candidates[0].plan.yaws_tried, planning::toString(candidates[1].plan.status), candidates[1].plan.yaws_tried);
  // Deterministic.
  const std::vector<GraspCandidate> again = planGrasps(perceived, sand, settings);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(again[k].plan.status, candidates[k].plan.status);
    EXPECT_EQ(again[k].plan.yaw, candidates[k].plan.yaw);
  }
}

TEST(RockCycle, MeasuredSandMatchesTheTrueSand) {
  // Undulating, rough sand with two rocks: the sand rebuilt from the range image (the rocks' regions
  // left out, the lower envelope) within 3 mm of the truth at 95 % of the points around the rocks
  // and under the rocks (interpolated) within 6 mm.
  TerrainScene scene = test::flatTerrain({});
  scene.terrain.undulation = 0.005;
  scene.terrain.roughness = 0.001;
  scene.heightfield = makeHeightfield(scene.terrain, 3);
  scene.sensor.noise = 0.0003;
  for (const auto& [x, y] : {std::pair{-0.05, 0.0}, std::pair{0.05, 0.03}}) {
    Rock rock;
    rock.id = "rock" + std::to_string(scene.rocks.size());
    rock.a = Eigen::Vector3d(0.025, 0.02, 0.015);
    rock.shape_seed = scene.rocks.size() + 1;
    rock.mesh = makeRockMesh(rock);
    buryRock(rock, scene.heightfield, x, y, 0.0, 0.1);
    rock.mask_value = static_cast<std::uint16_t>(scene.rocks.size() + 1);
    scene.rocks.push_back(rock);
  }
  sim::SimulatedRockSite site(scene);
  const RangeImage image = site.capture();
  const RockPerceptionResult perceived = perceiveRocks(image, site.geometry());
  ASSERT_EQ(perceived.detections.size(), 2u);
  const Heightfield sand = sandFromRange(image, perceived.detections);
  int within = 0, n = 0;
  double worst_under = 0.0;
  for (const Rock& r : scene.rocks) {
    const Vec3 c = r.T_world_rock.translation();
    for (int k = 0; k < 16; ++k) {
      const double angle = k * 3.14159265358979 / 8;
      const double x = c.x() + 0.035 * std::cos(angle), y = c.y() + 0.035 * std::sin(angle);
      within += std::abs(sand.height(x, y) - scene.heightfield.height(x, y)) <= 0.003;
      ++n;
    }
    worst_under = std::max(worst_under, std::abs(sand.height(c.x(), c.y()) - scene.heightfield.height(c.x(), c.y())));
  }
  EXPECT_GE(within, 0.95 * n) << within << " of " << n;
  EXPECT_LT(worst_under, 0.006);  // interpolated below the rocks (measured 4.2 mm: the 1 mm roughness)
  std::printf("measured sand: %d of %d points around the rocks within 3 mm; %.1f mm worst under a rock\n", within, n,
              1000 * worst_under);
  // Without a valid point there is no sand.
  RangeImage empty = image;
  std::fill(empty.status.data.begin(), empty.status.data.end(), static_cast<std::uint8_t>(RangeStatus::kNoReturn));
  EXPECT_THROW(sandFromRange(empty, {}), std::invalid_argument);
}

TEST(RockCycle, InvalidSettingsAndModelNamesThrow) {
  sim::SimulatedRockSite site(isolatedRock());
  RockCycleSettings s;
  s.max_grasps = 0;
  EXPECT_NE(s.validate(), "");
  EXPECT_THROW(runRockCycle(site, site, s), std::invalid_argument);
  s = {};
  s.same_place = -1.0;
  EXPECT_NE(s.validate(), "");
  EXPECT_EQ(RockCycleSettings{}.validate(), "");
  EXPECT_EQ(rockModelFromString("surface"), RockModel::kSurface);
  EXPECT_STREQ(toString(rockModelFromString("superquadric")), "superquadric");
  EXPECT_THROW(rockModelFromString("mesh"), std::invalid_argument);
}

}  // namespace
}  // namespace tactex::experiments
