// The free-space test against hand-made views: a point in front of a measured surface is seen
// through, one on it is not, and one on a pixel no frame measured (a face at grazing light) is not
// counted, even where the table beside it is measured behind.

#include <tactex/perception/free_space.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace tactex::perception {
namespace {

constexpr int kW = 40, kH = 30;

/// A view of a wall 1 m away, every frame measuring it, but the columns from `dark_u` on: there no
/// frame measured anything (samples 0, status no measurement).
Observation wallView(int dark_u) {
  Observation o;
  o.intrinsics.width = kW, o.intrinsics.height = kH;
  o.intrinsics.fx = o.intrinsics.fy = 50.0, o.intrinsics.cx = (kW - 1) / 2.0, o.intrinsics.cy = (kH - 1) / 2.0;
  o.frame.depth = Image<float>(kW, kH, 1.0f);
  o.frame.status = Image<DepthStatus>(kW, kH, DepthStatus::kValid);
  o.samples = Image<std::uint8_t>(kW, kH, 5);
  for (int v = 0; v < kH; ++v)
    for (int u = dark_u; u < kW; ++u) {
      o.frame.depth(u, v) = 0.0f;
      o.frame.status(u, v) = DepthStatus::kNoMeasurement;
      o.samples(u, v) = 0;
    }
  return o;
}

/// The camera-frame point at depth z that projects onto pixel (u, v).
Eigen::Vector3f at(const Observation& o, int u, int v, float z) {
  const Intrinsics& K = o.intrinsics;
  return {static_cast<float>((u - K.cx) / K.fx * z), static_cast<float>((v - K.cy) / K.fy * z), z};
}

TEST(FreeSpace, PointsInFrontOfTheMeasuredSurfaceAreSeenThroughAndUnmeasuredPixelsAreNotCounted) {
  const Observation view = wallView(30);  // columns 30-39 unmeasured
  const ChangeSetSettings cs;
  const double margin = 0.01, lateral = 0.006;  // m; at 0.8 m a 6 mm window is the 3 x 3 neighbours
  const std::vector<Eigen::Vector3f> points = {
      at(view, 10, 15, 0.8f),   // 20 cm in front of the wall: seen through
      at(view, 10, 15, 1.0f),   // on the wall
      at(view, 30, 15, 0.8f),   // in front, on an unmeasured pixel beside measured wall (column 29 is
                                // within its window): not counted
      at(view, 35, 15, 0.8f),   // in front, deep in the unmeasured part: not counted
      at(view, 29, 15, 0.8f),   // in front on the last measured column: seen through
      at(view, -5, 15, 0.8f),   // outside the image
  };
  const std::vector<std::int8_t> f = seenThrough(points, view, view.intrinsics, cs, margin, lateral);
  ASSERT_EQ(f.size(), points.size());
  EXPECT_EQ(f[0], 1);
  EXPECT_EQ(f[1], 0);
  EXPECT_EQ(f[2], -1);
  EXPECT_EQ(f[3], -1);
  EXPECT_EQ(f[4], 1);
  EXPECT_EQ(f[5], -1);
  EXPECT_DOUBLE_EQ(freeSpaceFraction(points, view, view.intrinsics, cs, margin, lateral), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(freeSpaceFraction({}, view, view.intrinsics, cs, margin, lateral), 0.0);
}

TEST(FreeSpace, PointsOnAFaceSeenEdgeOnAreNotCountedWhenTheirNormalsAreGiven) {
  // Four points 20 cm in front of the wall, all seen through: their normals face the camera, lie 10
  // and 20 deg off perpendicular to the ray, and are unknown. With grazing_deg 15 only the one
  // within 15 deg of perpendicular drops out.
  const Observation view = wallView(kW);
  const ChangeSetSettings cs;
  const double margin = 0.01, lateral = 0.006, kDeg = M_PI / 180.0;
  const std::vector<Eigen::Vector3f> points = {at(view, 10, 15, 0.8f), at(view, 12, 15, 0.8f), at(view, 14, 15, 0.8f),
                                               at(view, 16, 15, 0.8f)};
  // A normal at `off` rad from perpendicular to point k's ray (turned from the ray's perpendicular
  // towards the camera).
  const auto tilted = [&](size_t k, double off) {
    const Eigen::Vector3f ray = points[k].normalized();
    const Eigen::Vector3f side = ray.cross(Eigen::Vector3f::UnitY()).normalized();
    return (static_cast<float>(std::cos(off)) * side - static_cast<float>(std::sin(off)) * ray).eval();
  };
  const std::vector<Eigen::Vector3f> normals = {-points[0].normalized(), tilted(1, 10.0 * kDeg), tilted(2, 20.0 * kDeg),
                                                Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN())};
  const std::vector<std::int8_t> all = seenThrough(points, view, view.intrinsics, cs, margin, lateral);
  EXPECT_EQ(all, (std::vector<std::int8_t>{1, 1, 1, 1}));
  EXPECT_EQ(seenThrough(points, view, view.intrinsics, cs, margin, lateral, &normals, 0.0), all) << "0 deg: every point";
  EXPECT_EQ(seenThrough(points, view, view.intrinsics, cs, margin, lateral, &normals, 15.0),
            (std::vector<std::int8_t>{1, -1, 1, 1}));
  EXPECT_EQ(seenThrough(points, view, view.intrinsics, cs, margin, lateral, &normals, 25.0),
            (std::vector<std::int8_t>{1, -1, -1, 1}));
  EXPECT_DOUBLE_EQ(freeSpaceFraction(points, view, view.intrinsics, cs, margin, lateral, &normals, 25.0), 1.0);
  const std::vector<Eigen::Vector3f> too_few(2, Eigen::Vector3f::UnitZ());
  EXPECT_THROW(seenThrough(points, view, view.intrinsics, cs, margin, lateral, &too_few, 15.0), std::invalid_argument);
}

}  // namespace
}  // namespace tactex::perception
