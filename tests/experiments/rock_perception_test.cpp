// The rock perception chain on flat sand with rocks placed in code: a large rock's contour, stopped
// short of its far side by the centre force about an off-centre start, is grown again from the
// object's centre and covers the rock; a small rock's object is cut again at the sand around it; the
// superquadrics' semi-axes are raised to the extents their points show.

#include <tactex/experiments/rock_perception.hpp>
#include <tactex/sim/rock_site.hpp>
#include <tactex_test/terrain.hpp>

#include <gtest/gtest.h>

#include <array>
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

TEST(RockPerception, ASmallRocksObjectIsCutAgainAtTheSandAroundIt) {
  // A 2.4 cm rock on the default terrain's dunes, inside a contour that took in a 10-pixel ring of
  // sand: the plane fitted to the contour's band can lie off the sand at the rock (then sand stands
  // above it and joins the object); refitted around the first piece, it lies nearer. The refits never
  // make the object worse, and help where the first plane was off.
  int improved = 0, cases = 0;
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    test::RockPlacement p;
    p.a = Eigen::Vector3d(0.012, 0.011, 0.009);
    p.burial = 0.2;
    TerrainScene scene = test::flatTerrain({p}, seed);
    scene.terrain = TerrainSpec{};  // configs/scenes/rocks.yaml's sand: dunes of 5 mm RMS over 20 cm, 1 mm roughness
    scene.terrain.size = Eigen::Vector2d(0.4, 0.4);
    scene.heightfield = makeHeightfield(scene.terrain, seed);
    buryRock(scene.rocks[0], scene.heightfield, p.x, p.y, p.yaw, p.burial);
    sim::SimulatedRockSite site(scene);
    const RangeImage image = site.capture();
    const Image<std::uint16_t>& ids = site.lastRockIds();
    perception::ContourResult wide;
    wide.status = perception::ContourStatus::kOk;
    wide.region = test::nearRock(image, ids, 1, 10);
    for (int v = 0; v < image.height(); ++v)
      for (int u = 0; u < image.width(); ++u)
        if (wide.region(u, v)) wide.points.push_back(image.point(u, v).cast<double>());
    perception::StartPoint s;  // the rock's highest measured pixel
    float top = -1.0f;
    for (int v = 0; v < image.height(); ++v)
      for (int u = 0; u < image.width(); ++u)
        if (ids(u, v) == 1 && image.valid(u, v) && image.point(u, v).z() > top) top = image.point(u, v).z(), s.u = u, s.v = v;
    const auto iou = [&](const Image<std::uint8_t>& region) {
      int inter = 0, uni = 0;
      for (size_t i = 0; i < region.data.size(); ++i) {
        const bool on = ids.data[i] == 1 && image.valid(static_cast<int>(i) % image.width(), static_cast<int>(i) / image.width());
        inter += on && region.data[i], uni += on || region.data[i];
      }
      return static_cast<double>(inter) / uni;
    };
    RockPerceptionSettings once;
    once.terrain_refits = 0;
    const double before = iou(objectInContour(image, wide, s, once).region), after = iou(objectInContour(image, wide, s).region);
    std::printf("seed %d: object IoU %.3f with the contour's plane, %.3f refitted\n", static_cast<int>(seed), before, after);
    EXPECT_GE(after, before - 0.02) << seed;
    improved += after > before + 0.05;
    ++cases;
  }
  EXPECT_EQ(cases, 4);
  EXPECT_GE(improved, 1);
}

TEST(RockPerception, ARocksSuperquadricHoldsTheExtentsItsPointsShow) {
  // Irregular rocks (6 % bumps) of 3-7 cm, 10-25 % buried, at several yaws. The fit to the visible
  // top and its footprints passes through the bumps and its volume factor pulls the unseen side in:
  // its semi-axes fall short of the exposed part's extents. Raised to the points' extents
  // (enclose_points, the default), the size error falls; the fit underneath is the same.
  double sum_on = 0.0, sum_off = 0.0;
  int cases = 0;
  const std::array<Eigen::Vector3d, 4> sizes = {Eigen::Vector3d(0.035, 0.025, 0.02), Eigen::Vector3d(0.02, 0.016, 0.014),
                                                Eigen::Vector3d(0.028, 0.028, 0.018), Eigen::Vector3d(0.016, 0.012, 0.011)};
  for (size_t k = 0; k < sizes.size(); ++k) {
    test::RockPlacement p;
    p.a = sizes[k];
    p.yaw = 0.4 * static_cast<double>(k);
    p.burial = 0.1 + 0.05 * static_cast<double>(k);
    p.irregularity = 0.06;
    sim::SimulatedRockSite site(test::flatTerrain({p}, 20 + k));
    const RangeImage image = site.capture();
    RockPerceptionSettings off;
    off.fit.enclose_points = false;
    const RockPerceptionResult fitted = perceiveRocks(image, site.geometry(), off);
    const RockPerceptionResult enclosed = perceiveRocks(image, site.geometry());
    const RockPerceptionScores without = scoreRockPerception(fitted, site.initialScene(), site.lastRockIds(), {}, off.fit);
    const RockPerceptionScores with = scoreRockPerception(enclosed, site.initialScene(), site.lastRockIds());
    ASSERT_FALSE(with.detections.empty()) << k;
    ASSERT_FALSE(without.detections.empty()) << k;
    ASSERT_TRUE(with.detections.front().matched && without.detections.front().matched) << k;
    const solvers::SuperquadricFit& f = enclosed.detections.front().fit;
    EXPECT_TRUE(f.fitted_a.isApprox(fitted.detections.front().fit.superquadric.a, 1e-9)) << k;
    EXPECT_TRUE((f.superquadric.a.array() >= f.fitted_a.array() - 1e-12).all()) << k;
    const double on = with.detections.front().size_error, off_error = without.detections.front().size_error;
    std::printf("rock %zu (%.1f cm long): size error %.3f fitted, %.3f enclosing its points\n", k, 200.0 * p.a.x(), off_error, on);
    sum_on += on, sum_off += off_error, ++cases;
  }
  ASSERT_EQ(cases, 4);
  EXPECT_LT(sum_on / cases, sum_off / cases - 0.05);
  EXPECT_LT(sum_on / cases, 0.12);
}

}  // namespace
}  // namespace tactex::experiments
