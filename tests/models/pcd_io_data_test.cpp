// PCD reader on PCL's own test clouds (real/pcl): organized Kinect / stereo captures stored as
// binary_compressed XYZRGBA, an ascii bunny with normals and a compressed object model.

#include <tactex/models/pcd_io.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <string>

namespace tactex {
namespace {

struct Stats {
  std::size_t finite = 0;
  std::size_t z_in_range = 0;
  std::size_t coloured = 0;  // finite points whose colour is not black
};

Stats stats(const OrganizedCloud& c, float z_min, float z_max) {
  Stats s;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const auto& p = c.points[i];
    if (!p.allFinite()) {
      EXPECT_TRUE(p.array().isNaN().all()) << i;
      continue;
    }
    ++s.finite;
    if (p.z() >= z_min && p.z() <= z_max) ++s.z_in_range;
    if (!c.colors.empty() && !(c.colors[i] == Rgb8{})) ++s.coloured;
  }
  return s;
}

TEST(PcdData, MilkCartoonKinectScene) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const OrganizedCloud c = readPcd(data + "/real/pcl/milk_cartoon_all_small_clorox.pcd");
  ASSERT_EQ(c.width, 640);
  ASSERT_EQ(c.height, 480);
  ASSERT_EQ(c.points.size(), 640u * 480u);
  ASSERT_EQ(c.colors.size(), c.points.size());
  EXPECT_EQ(c.frame, OrganizedCloud::Frame::kCamera);
  const Stats s = stats(c, 0.5f, 2.2f);
  EXPECT_EQ(s.finite, c.finiteCount());
  EXPECT_GT(s.finite, c.points.size() * 6 / 10);
  EXPECT_GT(s.z_in_range, s.finite * 95 / 100);
  EXPECT_GT(s.coloured, s.finite * 9 / 10);
}

TEST(PcdData, TableSceneMugStereo) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const OrganizedCloud c = readPcd(data + "/real/pcl/table_scene_mug_stereo_textured.pcd");
  ASSERT_EQ(c.width, 640);
  ASSERT_EQ(c.height, 480);
  ASSERT_EQ(c.colors.size(), c.points.size());
  const Stats s = stats(c, 0.5f, 1.5f);
  const double nan_fraction = 1.0 - static_cast<double>(s.finite) / static_cast<double>(c.points.size());
  EXPECT_GT(nan_fraction, 0.2);
  EXPECT_LT(nan_fraction, 0.45);
  // The table and mug (0.7-1.2 m) are most of the finite points; the rest is background up to
  // about 2.6 m (checked against an independent decode: z from 0.69 to 2.59 m, ~68% below 1.5 m).
  EXPECT_GT(s.z_in_range, s.finite * 6 / 10);
  EXPECT_EQ(stats(c, 0.5f, 3.0f).z_in_range, s.finite);
  EXPECT_GT(s.coloured, s.finite * 9 / 10);
}

TEST(PcdData, BunnyAsciiWithNormals) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const OrganizedCloud c = readPcd(data + "/real/pcl/bun0.pcd");
  EXPECT_EQ(c.width, 397);
  EXPECT_EQ(c.height, 1);
  EXPECT_TRUE(c.colors.empty());
  EXPECT_EQ(c.finiteCount(), 397u);
  // First line of the file: 0.0054215998 0.11349 0.040748999 (normals follow and are skipped).
  EXPECT_NEAR(c.points[0].x(), 0.0054216f, 1e-6);
  EXPECT_NEAR(c.points[0].y(), 0.11349f, 1e-6);
  EXPECT_NEAR(c.points[0].z(), 0.040749f, 1e-6);
  for (const auto& p : c.points) EXPECT_LT(p.norm(), 0.5f);  // a ~15 cm bunny, not a normal
}

TEST(PcdData, MilkModelCompressed) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const OrganizedCloud c = readPcd(data + "/real/pcl/milk.pcd");
  EXPECT_EQ(c.width, 13704);
  EXPECT_EQ(c.height, 1);
  ASSERT_EQ(c.points.size(), 13704u);
  EXPECT_TRUE(c.colors.empty());
  EXPECT_EQ(c.finiteCount(), 13704u);
  Eigen::Vector3f lo = c.points[0], hi = c.points[0];
  for (const auto& p : c.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3f extent = hi - lo;
  EXPECT_GT(extent.maxCoeff(), 0.05f);  // a carton: several cm, well under a metre
  EXPECT_LT(extent.maxCoeff(), 1.0f);
}

}  // namespace
}  // namespace tactex
