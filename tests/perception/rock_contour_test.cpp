// Deformable contours (rock paper Sec. 3.1): a contour started inside a disc outlined by sparse
// features grows to the disc's boundary; without features it stays small; the ellipse distance of
// Eq. (3) is the Euclidean one near a circle; the terrain cut drops the sand and closes the bottom.

#include <tactex/perception/rock_contour.hpp>
#include <tactex/sim/range_sensor.hpp>
#include <tactex_test/terrain.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace tactex {
namespace {

/// Flat sand seen by the default sensor, and features drawn by hand: every `every`-th pixel of a
/// circle of `radius` pixels about (cu, cv).
struct DiscScene {
  TerrainScene scene = test::flatTerrain({});
  sim::RangeSensor sensor{scene};
  sim::RangeCapture capture = sensor.capture();
  perception::RockFeatures features;

  DiscScene(int cu, int cv, double radius, int every) {
    const int W = capture.image.width(), H = capture.image.height();
    features.kinds = Image<std::uint8_t>(W, H, 0);
    const int steps = static_cast<int>(std::ceil(2.0 * M_PI * radius));
    for (int k = 0; k < steps; k += every) {
      const double a = 2.0 * M_PI * k / steps;
      features.kinds(static_cast<int>(std::lround(cu + radius * std::cos(a))), static_cast<int>(std::lround(cv + radius * std::sin(a)))) =
          perception::kDiscontinuityFeature;
    }
  }
};

double discIou(const Image<std::uint8_t>& region, int cu, int cv, double radius) {
  int inter = 0, uni = 0;
  for (int v = 0; v < region.height; ++v)
    for (int u = 0; u < region.width; ++u) {
      const bool in_disc = std::hypot(u - cu, v - cv) < radius;
      inter += in_disc && region(u, v);
      uni += in_disc || region(u, v);
    }
  return uni ? static_cast<double>(inter) / uni : 0.0;
}

TEST(RockContour, AContourGrowsToADiscsBoundaryFromSparseFeatures) {
  for (const int every : {1, 3, 5}) {
    const DiscScene d(128, 140, 16.0, every);
    perception::StartPoint s;
    s.u = 126, s.v = 143;  // off centre
    const perception::ContourResult c = perception::growContour(d.capture.image, d.features, d.sensor.geometry(), s);
    EXPECT_EQ(c.status, perception::ContourStatus::kOk) << every;
    EXPECT_GT(discIou(c.region, 128, 140, 16.0), 0.85) << "features every " << every << " pixels";
    EXPECT_NEAR(c.ellipse.mean_radius, 16.0, 2.5) << every;
    EXPECT_EQ(c.points.size(), static_cast<size_t>(std::count(c.region.data.begin(), c.region.data.end(), 1)));
  }
}

TEST(RockContour, WithoutFeaturesTheContourStaysAtItsStart) {
  const DiscScene d(128, 140, 16.0, 1000000);  // no feature at all (one pixel: every-th beyond the circle)
  perception::RockFeatures none;
  none.kinds = Image<std::uint8_t>(d.capture.image.width(), d.capture.image.height(), 0);
  perception::StartPoint s;
  s.u = 128, s.v = 140;
  const perception::ContourResult c = perception::growContour(d.capture.image, none, d.sensor.geometry(), s);
  EXPECT_EQ(c.status, perception::ContourStatus::kOk);
  EXPECT_LE(std::count(c.region.data.begin(), c.region.data.end(), 1), 40);  // the 3-pixel start circle
}

TEST(RockContour, EllipseDistanceIsTheEuclideanDistanceNearACircle) {
  perception::Ellipse2 e;
  e.center = Eigen::Vector2d(5, -3);
  e.A = Eigen::Matrix2d::Identity() / 100.0;  // radius 10
  e.mean_radius = 10;
  EXPECT_NEAR(perception::ellipseDistance(e, Eigen::Vector2d(5 + 10.5, -3)), 0.5, 0.02);
  EXPECT_NEAR(perception::ellipseDistance(e, Eigen::Vector2d(5, -3 - 9.5)), 0.5, 0.02);
  EXPECT_NEAR(perception::ellipseDistance(e, Eigen::Vector2d(5 + 10, -3)), 0.0, 1e-12);
}

TEST(RockContour, TheTerrainCutKeepsTheRockClosesItsBottomAndTrimsTheRegionToIt) {
  test::RockPlacement rock;
  rock.a = Eigen::Vector3d(0.025, 0.02, 0.015);
  const TerrainScene scene = test::flatTerrain({rock});
  const sim::RangeSensor sensor(scene);
  const sim::RangeCapture c = sensor.capture();
  // A region: the rock's pixels and a 3-pixel ring of sand around them.
  perception::ContourResult region;
  region.region = test::nearRock(c.image, c.rock_ids, 1, 3);
  for (int v = 0; v < c.image.height(); ++v)
    for (int u = 0; u < c.image.width(); ++u)
      if (region.region(u, v)) region.points.push_back(c.image.point(u, v).cast<double>());
  const perception::TerrainCut cut = perception::cutAtTerrain(c.image, region);
  ASSERT_TRUE(cut.has_plane);
  EXPECT_NEAR(cut.plane[2], 0.0, 5e-4);  // the flat sand, z = 0
  ASSERT_GT(cut.above.size(), 50u);
  for (const Eigen::Vector3d& p : cut.above) EXPECT_GT(p.z(), 0.002);
  EXPECT_LT(cut.above.size(), region.points.size());  // the ring of sand is gone
  ASSERT_EQ(cut.footprint.size(), cut.above.size());
  for (size_t i = 0; i < cut.footprint.size(); ++i) {
    EXPECT_NEAR(cut.footprint[i].z(), 0.0, 5e-4);
    EXPECT_DOUBLE_EQ(cut.footprint[i].x(), cut.above[i].x());
  }
  // The object within the region: the rock's pixels again, the ring of sand gone.
  perception::StartPoint s;
  for (int v = 0; v < c.image.height() && s.u == 0; ++v)
    for (int u = 0; u < c.image.width(); ++u)
      if (c.rock_ids(u, v) == 1 && c.image.valid(u, v)) {
        s.u = u, s.v = v;
        break;
      }
  const Image<std::uint8_t> object = perception::objectInRegion(c.image, region, cut, s);
  int inter = 0, uni = 0;
  for (size_t i = 0; i < object.data.size(); ++i) {
    const bool on_rock = c.rock_ids.data[i] == 1 && c.image.status.data[i] == 0;
    inter += on_rock && object.data[i], uni += on_rock || object.data[i];
  }
  EXPECT_GT(static_cast<double>(inter) / uni, 0.85) << inter << " / " << uni;
}

TEST(RockContour, TheObjectInARegionSpanningTwoTouchingRocksIsTheStartsRock) {
  // Two 3 cm rocks a fifth buried, side by side, their flanks meeting 11-12 mm above the sand (their
  // tops at 19 mm); the region takes in both and a ring of sand.
  test::RockPlacement left, right;
  left.a = right.a = Eigen::Vector3d(0.015, 0.013, 0.012);
  left.burial = right.burial = 0.2;
  left.x = -0.014, right.x = 0.014;
  const TerrainScene scene = test::flatTerrain({left, right});
  const sim::RangeSensor sensor(scene);
  const sim::RangeCapture c = sensor.capture();
  perception::ContourResult region;
  region.region = Image<std::uint8_t>(c.image.width(), c.image.height(), 0);
  const Image<std::uint8_t> both1 = test::nearRock(c.image, c.rock_ids, 1, 3), both2 = test::nearRock(c.image, c.rock_ids, 2, 3);
  for (size_t i = 0; i < region.region.data.size(); ++i) region.region.data[i] = both1.data[i] || both2.data[i];
  for (int v = 0; v < c.image.height(); ++v)
    for (int u = 0; u < c.image.width(); ++u)
      if (region.region(u, v)) region.points.push_back(c.image.point(u, v).cast<double>());
  const perception::TerrainCut cut = perception::cutAtTerrain(c.image, region);
  ASSERT_TRUE(cut.has_plane);
  const auto iouWith = [&](const Image<std::uint8_t>& object, std::uint16_t id) {
    int inter = 0, uni = 0;
    for (size_t i = 0; i < object.data.size(); ++i) {
      const bool on = c.rock_ids.data[i] == id && c.image.status.data[i] == 0;
      inter += on && object.data[i], uni += on || object.data[i];
    }
    return static_cast<double>(inter) / uni;
  };
  const auto shareOf = [&](const Image<std::uint8_t>& object, std::uint16_t id) {  // of rock id's pixels in object
    int in = 0, all = 0;
    for (size_t i = 0; i < object.data.size(); ++i)
      if (c.rock_ids.data[i] == id && c.image.status.data[i] == 0) all++, in += object.data[i] != 0;
    return static_cast<double>(in) / all;
  };
  for (const std::uint16_t id : {std::uint16_t{1}, std::uint16_t{2}}) {
    // The start: the rock's highest measured pixel.
    perception::StartPoint s;
    float top = -1.0f;
    for (int v = 0; v < c.image.height(); ++v)
      for (int u = 0; u < c.image.width(); ++u)
        if (c.rock_ids(u, v) == id && c.image.valid(u, v) && c.image.point(u, v).z() > top) top = c.image.point(u, v).z(), s.u = u, s.v = v;
    // Connected pieces alone keep both rocks; split at the saddle, the start's rock alone.
    const Image<std::uint8_t> joined = perception::objectInRegion(c.image, region, cut, s, 1, 0.0015);
    const Image<std::uint8_t> split = perception::objectInRegion(c.image, region, cut, s, 1, 0.0015, perception::HeightBasinSettings{});
    const std::uint16_t other = id == 1 ? 2 : 1;
    EXPECT_GT(shareOf(joined, other), 0.5) << "rock " << id;
    EXPECT_LT(shareOf(split, other), 0.1) << "rock " << id;
    EXPECT_GT(iouWith(split, id), 0.8) << "rock " << id;
  }
}

}  // namespace
}  // namespace tactex
