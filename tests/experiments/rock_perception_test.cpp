// The rock perception chain on flat sand with rocks placed in code: a large rock's contour, stopped
// short of its far side by the centre force about an off-centre start, is grown again from the
// object's centre and covers the rock.

#include <tactex/experiments/rock_perception.hpp>
#include <tactex/sim/rock_site.hpp>
#include <tactex_test/terrain.hpp>

#include <gtest/gtest.h>

#include <cstdio>

namespace tactex::experiments {
namespace {

TEST(RockPerception, ALargeRocksContourGrownAgainFromItsCentreCoversIt) {
  int cases = 0, recentred = 0;
  for (const double yaw : {0.0, 0.6, 1.3}) {
    test::RockPlacement p;
    p.a = Eigen::Vector3d(0.039, 0.03, 0.024);  // 7.8 cm long
    p.yaw = yaw;
    p.burial = 0.1;
    p.irregularity = 0.06;
    sim::SimulatedRockSite site(test::flatTerrain({p}, 5));
    const RangeImage image = site.capture();
    RockPerceptionSettings once;
    once.recentre = false;
    const RockPerceptionScores without = scoreRockPerception(perceiveRocks(image, site.geometry(), once), site.initialScene(), site.lastRockIds());
    const RockPerceptionResult perceived = perceiveRocks(image, site.geometry());
    const RockPerceptionScores with = scoreRockPerception(perceived, site.initialScene(), site.lastRockIds());
    ASSERT_FALSE(with.detections.empty()) << yaw;
    ASSERT_FALSE(without.detections.empty()) << yaw;
    std::printf("yaw %.1f: contour IoU %.3f once, %.3f grown again (%d recentred)\n", yaw, without.detections.front().iou,
                with.detections.front().iou, perceived.recentred);
    recentred += perceived.recentred;
    EXPECT_GE(with.detections.front().iou, without.detections.front().iou - 1e-9) << yaw;
    EXPECT_GE(with.detections.front().iou, 0.85) << yaw;
    ++cases;
  }
  EXPECT_EQ(cases, 3);
  EXPECT_GE(recentred, 1);
}

}  // namespace
}  // namespace tactex::experiments
