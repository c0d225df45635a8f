// Terrain scenes: the sand's relief, generated rocks (sizes, burial, apart or touching), the
// tactex-scene/2 reader and its errors, and the 16-bit range image coding.

#include <tactex/models/error.hpp>
#include <tactex/models/range_image.hpp>
#include <tactex/models/scene_io.hpp>
#include <tactex/models/terrain_io.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace tactex {
namespace {

TEST(Terrain, TheSandHasTheRequestedReliefAndFollowsTheSeed) {
  TerrainSpec spec;
  spec.roughness = 0.001, spec.undulation = 0.0;
  const Heightfield h = makeHeightfield(spec, 3);
  double sum_sq = 0.0, sum = 0.0;
  for (const float z : h.z) sum += z, sum_sq += static_cast<double>(z) * z;
  const double n = static_cast<double>(h.z.size());
  EXPECT_NEAR(sum / n, 0.0, 2e-4);
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.001, 3e-4);  // a finite sum of sinusoids: RMS within 30 %
  EXPECT_EQ(makeHeightfield(spec, 3).z, h.z);
  EXPECT_NE(makeHeightfield(spec, 4).z, h.z);
  EXPECT_EQ(h.nx, 251);
  EXPECT_NEAR(h.height(h.x0 + 10 * h.cell, h.y0 + 7 * h.cell), h.at(10, 7), 1e-7);
  const TriangleMesh mesh = h.mesh();
  EXPECT_EQ(mesh.triangles.size(), 2u * 250u * 250u);
  EXPECT_TRUE(mesh.validate().empty());
}

TEST(Terrain, GeneratedRocksHaveTheirSizesAndBurialAndNeverOverlap) {
  RockGeneratorSpec spec;
  TerrainSpec terrain;
  int touching = 0, total = 0;
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    TerrainScene scene;
    scene.terrain = terrain;
    scene.heightfield = makeHeightfield(terrain, seed);
    scene.rocks = generateRocks(spec, scene.heightfield, seed);
    EXPECT_GE(static_cast<int>(scene.rocks.size()), spec.min_count - 1) << seed;  // a full patch may drop one
    EXPECT_LE(static_cast<int>(scene.rocks.size()), spec.max_count) << seed;
    EXPECT_EQ(checkTerrainScene(scene), "") << seed;
    for (const Rock& r : scene.rocks) {
      ++total;
      EXPECT_GE(rockSize(r), 0.95 * spec.min_size) << r.id;
      EXPECT_LE(rockSize(r), 1.05 * spec.max_size) << r.id;
      EXPECT_LE(r.burial, spec.max_burial);
      // The lowest point is `burial` of the height below the sand at the rock's centre.
      double z_min = 1.0;
      for (const Eigen::Vector3f& v : r.mesh.vertices) z_min = std::min(z_min, (r.T_world_rock * v.cast<double>()).z());
      const Vec3 c = r.T_world_rock.translation();
      EXPECT_NEAR(z_min, scene.heightfield.height(c.x(), c.y()) - r.burial * rockHeight(r), 1e-6);
      EXPECT_GT(r.mass, 0.0);
    }
    // Touching: two rocks' closest vertices within 2 mm.
    for (size_t i = 0; i < scene.rocks.size(); ++i)
      for (size_t j = 0; j < i; ++j) {
        double d = 1.0;
        for (const Eigen::Vector3f& a : scene.rocks[i].mesh.vertices)
          for (const Eigen::Vector3f& b : scene.rocks[j].mesh.vertices)
            d = std::min(d, ((scene.rocks[i].T_world_rock * a.cast<double>()) - (scene.rocks[j].T_world_rock * b.cast<double>())).head<2>().norm());
        touching += d < 0.002;
      }
  }
  EXPECT_GT(total, 40);
  EXPECT_GT(touching, 3) << "some rocks touch";
}

TEST(Terrain, TheDefaultTerrainFileReadsAndItsSeedCanBeReplaced) {
  const std::string path = test::sourcePath("configs/scenes/rocks.yaml");
  const TerrainScene a = loadTerrainScene(path);
  EXPECT_EQ(a.seed, 0u);
  EXPECT_GE(a.rocks.size(), 3u);
  EXPECT_EQ(a.sensor.width, 256);
  const TerrainScene b = loadTerrainScene(path, 5);
  EXPECT_EQ(b.seed, 5u);
  EXPECT_NE(a.heightfield.z, b.heightfield.z);
  const RangeSensorGeometry g = sensorGeometry(a.sensor);
  EXPECT_NEAR(g.camera.T_world_camera.translation().z(), 0.8, 1e-9);
  const Vec3 axis = g.camera.T_world_camera.linear().col(2);
  EXPECT_NEAR(std::asin(-axis.z()) * 180.0 / M_PI, 60.0, 0.01);  // looking down at 60 degrees
  EXPECT_NEAR((g.projector - g.camera.T_world_camera.translation()).norm(), 0.3, 1e-9);
  // A table-top command refuses a terrain file with a pointer to the right one.
  EXPECT_NE(test::inputError([&] { loadScene(path); }).find("tactex rocks"), std::string::npos);
}

TEST(Terrain, BadTerrainFilesAreOneLineErrorsNamingFileLineAndKey) {
  const std::string head = "format: tactex-scene/2\nterrain: {size: [0.4, 0.4]}\n";
  const auto error = [](const std::string& text) { return test::inputError([&] { parseTerrainScene(text, "t.yaml"); }); };
  EXPECT_NE(error("format: tactex-scene/1\nterrain: {}\n").find("t.yaml:1: format: unsupported format"), std::string::npos);
  EXPECT_NE(error("format: tactex-scene/2\n").find("missing required key 'terrain'"), std::string::npos);
  EXPECT_NE(error(head + "wind: 3\n").find("t.yaml:3: wind: unknown key"), std::string::npos);
  EXPECT_NE(error(head + "range_sensor: {projector_offset: 0}\n").find("must not be 0"), std::string::npos);
  EXPECT_NE(error(head + "rocks: {generate: {max_burial: 1.2}}\n").find("rocks.generate.max_burial"), std::string::npos);
  EXPECT_NE(error(head + "rocks:\n  - {id: a, a: [0.02, 0.02, 0.01], pose: {x: 0, y: 0}}\n  - {id: b, a: [0.02, 0.02, 0.01], pose: {x: 0.01, y: 0}}\n")
                .find("overlaps rocks[0]"),
            std::string::npos);
  EXPECT_NE(error(head + "rocks:\n  - {id: a, a: [0.02, 0.02, 0.01], pose: {x: 0.3, y: 0}}\n").find("outside the terrain patch"),
            std::string::npos);
  EXPECT_NE(error(head + "rocks:\n  - {id: a, a: [0.02, 0.02, 0.01], e: [3, 1], pose: {x: 0, y: 0}}\n").find("exponents must be in [0.1, 2]"),
            std::string::npos);
  EXPECT_NE(error("format: tactex-scene/2\nterrain: [1\n").find("malformed YAML"), std::string::npos);
  EXPECT_NE(test::inputError([] { loadTerrainScene("/nonexistent/t.yaml"); }).find("file not found"), std::string::npos);
}

TEST(RangeImage, CodesRoundTripThroughFilesAndInconsistentImagesAreRefused) {
  RangeImage im;
  im.volume_origin = Vec3(-0.5, -0.5, -0.2);
  im.code_step = 2e-5;
  im.intensity = Image<std::uint8_t>(3, 2, 7);
  im.status = Image<std::uint8_t>(3, 2, 0);
  im.x = Image<std::uint16_t>(3, 2, 0);
  im.y = im.x, im.z = im.x;
  for (int u = 0; u < 3; ++u) {
    im.x(u, 0) = encodeCoordinate(0.1 * u, im.volume_origin.x(), im.code_step);
    im.y(u, 0) = encodeCoordinate(-0.2, im.volume_origin.y(), im.code_step);
    im.z(u, 0) = encodeCoordinate(0.0123, im.volume_origin.z(), im.code_step);
  }
  im.status(1, 1) = static_cast<std::uint8_t>(RangeStatus::kShadow);
  im.x(1, 1) = im.y(1, 1) = im.z(1, 1) = RangeImage::kNoCode;
  EXPECT_EQ(im.validate(), "");
  EXPECT_NEAR(im.point(2, 0).x(), 0.2, 1e-5);
  EXPECT_NEAR(im.point(2, 0).z(), 0.0123, 1e-5);
  EXPECT_TRUE(std::isnan(im.point(1, 1).x()));
  EXPECT_THROW(encodeCoordinate(2.0, im.volume_origin.x(), im.code_step), std::out_of_range);
  const std::string dir = test::scratchFolder("range_image") + "/capture";
  writeRangeImage(im, dir);
  const RangeImage back = readRangeImage(dir);
  EXPECT_EQ(back.x.data, im.x.data);
  EXPECT_EQ(back.status.data, im.status.data);
  EXPECT_EQ(back.intensity.data, im.intensity.data);
  EXPECT_DOUBLE_EQ(back.code_step, im.code_step);
  RangeImage bad = im;
  bad.status(0, 0) = static_cast<std::uint8_t>(RangeStatus::kShadow);  // but coded
  EXPECT_NE(bad.validate().find("disagree"), std::string::npos);
  std::filesystem::remove(dir + "/z.png");
  EXPECT_NE(test::inputError([&] { readRangeImage(dir); }).find("z.png: file not found"), std::string::npos);
}

}  // namespace
}  // namespace tactex
