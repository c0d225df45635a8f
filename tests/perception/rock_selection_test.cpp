// Automatic object selection (rock paper Sec. 5) and features (Sec. 2) on flat sand with rocks
// placed in code: the starting point lies inside the occluding rock, noise-sized shadows are dropped,
// and discontinuity features gather at the rocks' outlines, not on the sand.

#include <tactex/perception/rock_features.hpp>
#include <tactex/perception/rock_selection.hpp>
#include <tactex/sim/range_sensor.hpp>
#include <tactex_test/terrain.hpp>

#include <gtest/gtest.h>

#include <algorithm>

namespace tactex {
namespace {

TEST(RockSelection, TheStartingPointLiesInsideTheOccludingRock) {
  int cases = 0;
  for (const double size : {0.03, 0.05, 0.07})
    for (const double yaw : {0.0, 0.7, 1.9}) {
      test::RockPlacement rock;
      rock.a = Eigen::Vector3d(0.5 * size, 0.4 * size, 0.3 * size);
      rock.e = Eigen::Vector2d(0.8, 0.8);
      rock.yaw = yaw;
      rock.burial = 0.15;
      rock.irregularity = 0.06;
      const TerrainScene scene = test::flatTerrain({rock});
      const sim::RangeSensor sensor(scene);
      const sim::RangeCapture c = sensor.capture();
      const perception::ObjectSelection s = perception::selectObjects(c.image, sensor.geometry());
      // One start from the rock's shadow (first), and any from its occluding edges on it too.
      ASSERT_GE(s.starts.size(), 1u) << "size " << size << " yaw " << yaw;
      EXPECT_EQ(s.starts.size() - static_cast<size_t>(s.edge_starts), 1u);
      for (const perception::StartPoint& q : s.starts) EXPECT_EQ(c.rock_ids(q.u, q.v), 1) << "size " << size << " yaw " << yaw;
      const perception::StartPoint& p = s.starts[0];
      EXPECT_EQ(c.rock_ids(p.u, p.v), 1) << "size " << size << " yaw " << yaw << " at " << p.u << ", " << p.v;
      const perception::ShadowRegion& r = s.shadows[static_cast<size_t>(p.shadow)];
      EXPECT_EQ(r.verdict, perception::ShadowVerdict::kKept);
      // The implied occluder height is of the order of the rock's exposed height.
      const double exposed = (1.0 - rock.burial) * rockHeight(scene.rocks[0]);
      EXPECT_GT(r.implied_height, 0.4 * exposed) << size;
      EXPECT_LT(r.implied_height, 1.6 * exposed) << size;
      // The light comes from the projector's side: S is nearer the projector than B.
      EXPECT_LT((p.point - sensor.geometry().projector).head<2>().norm(), (r.B - sensor.geometry().projector).head<2>().norm());
      ++cases;
    }
  EXPECT_EQ(cases, 9);
}

TEST(RockSelection, PebblesTooSmallAndBouldersTooLargeAreDropped) {
  test::RockPlacement pebble, boulder;
  pebble.a = Eigen::Vector3d(0.004, 0.004, 0.002);
  pebble.x = -0.08;
  boulder.a = Eigen::Vector3d(0.07, 0.06, 0.06);
  boulder.x = 0.08;
  const TerrainScene scene = test::flatTerrain({pebble, boulder});
  const sim::RangeSensor sensor(scene);
  const sim::RangeCapture c = sensor.capture();
  const perception::ObjectSelection s = perception::selectObjects(c.image, sensor.geometry());
  EXPECT_TRUE(s.starts.empty()) << s.starts.size();
  bool too_large = false;
  for (const perception::ShadowRegion& r : s.shadows) too_large |= r.verdict == perception::ShadowVerdict::kTooLarge;
  EXPECT_TRUE(too_large);
}

TEST(RockSelection, HeightPeaksFindSmallRocksAndNotTheSandsRelief) {
  // Small rocks (2-2.4 cm) a quarter buried, whose shadows are a few pixels.
  std::vector<test::RockPlacement> rocks(3);
  rocks[0].a = Eigen::Vector3d(0.010, 0.009, 0.008), rocks[0].x = -0.06;
  rocks[1].a = Eigen::Vector3d(0.012, 0.010, 0.008), rocks[1].x = 0.05, rocks[1].y = 0.04, rocks[1].yaw = 0.8;
  rocks[2].a = Eigen::Vector3d(0.011, 0.011, 0.009), rocks[2].y = -0.05, rocks[2].yaw = 2.0;
  for (test::RockPlacement& r : rocks) r.burial = 0.25, r.irregularity = 0.06;
  // On the default terrain's sand: its relief (1 mm RMS roughness, 5 mm RMS dunes) and range noise.
  TerrainScene scene = test::flatTerrain(rocks);
  scene.terrain = TerrainSpec{};  // configs/scenes/rocks.yaml's sand
  scene.terrain.size = Eigen::Vector2d(0.4, 0.4);
  scene.heightfield = makeHeightfield(scene.terrain, 3);
  scene.sensor.noise = RangeSensorSpec{}.noise;
  for (size_t i = 0; i < rocks.size(); ++i) buryRock(scene.rocks[i], scene.heightfield, rocks[i].x, rocks[i].y, rocks[i].yaw, rocks[i].burial);
  const sim::RangeSensor sensor(scene);
  const sim::RangeCapture c = sensor.capture();
  const perception::ObjectSelection s = perception::selectObjects(c.image, sensor.geometry());
  // Each rock stands out as one piece of the height map, and nothing else does.
  EXPECT_EQ(s.peak_regions, 3);
  for (std::uint16_t id = 1; id <= 3; ++id)
    EXPECT_TRUE(std::any_of(s.starts.begin(), s.starts.end(), [&](const perception::StartPoint& p) { return c.rock_ids(p.u, p.v) == id; }))
        << "rock " << id;
  for (const perception::StartPoint& p : s.starts)
    if (p.source == perception::StartSource::kHeightPeak) {
      EXPECT_NE(c.rock_ids(p.u, p.v), 0) << p.u << ", " << p.v;
    }
  // The same sand with no rock: no peak at all.
  TerrainScene empty = scene;
  empty.rocks.clear();
  empty.heightfield = makeHeightfield(empty.terrain, 3);
  const sim::RangeSensor empty_sensor(empty);
  EXPECT_EQ(perception::selectObjects(empty_sensor.capture().image, empty_sensor.geometry()).peak_regions, 0);
}

TEST(RockFeatures, DiscontinuitiesGatherAtRockOutlinesNotOnTheSand) {
  test::RockPlacement a, b;
  a.a = Eigen::Vector3d(0.025, 0.02, 0.015), a.x = -0.05;
  b.a = Eigen::Vector3d(0.02, 0.02, 0.012), b.x = 0.06, b.y = 0.03;
  TerrainScene scene = test::flatTerrain({a, b});
  scene.sensor.noise = 0.0003;
  const sim::RangeSensor sensor(scene);
  const sim::RangeCapture c = sensor.capture();
  const perception::RockFeatures f = perception::extractRockFeatures(c.image, sensor.geometry());
  // Distance (pixels) to the nearest rock pixel or shadow, by brute force over a ring.
  const auto nearRock = [&](int u, int v) {
    for (int dv = -4; dv <= 4; ++dv)
      for (int du = -4; du <= 4; ++du) {
        const int uu = u + du, vv = v + dv;
        if (c.image.status.contains(uu, vv) && (c.rock_ids(uu, vv) != 0 || c.image.shadow(uu, vv))) return true;
      }
    return false;
  };
  int at_rocks = 0, on_sand = 0, sand = 0;
  for (int v = 0; v < c.image.height(); ++v)
    for (int u = 0; u < c.image.width(); ++u) {
      const bool near = nearRock(u, v);
      sand += !near && c.image.valid(u, v);
      if (!(f.kinds(u, v) & (perception::kDiscontinuityFeature | perception::kNormalFeature))) continue;
      (near ? at_rocks : on_sand)++;
    }
  EXPECT_GT(at_rocks, 40);
  EXPECT_LT(on_sand, sand / 500) << on_sand << " feature pixels on " << sand << " sand pixels";
  int shadow_features = 0;
  for (int v = 0; v < c.image.height(); ++v)
    for (int u = 0; u < c.image.width(); ++u) shadow_features += ((f.kinds(u, v) & perception::kShadowFeature) != 0) == c.image.shadow(u, v);
  EXPECT_GT(shadow_features, c.image.width() * c.image.height() - 10);  // the sensor's shadows (small regions aside)
}

}  // namespace
}  // namespace tactex
