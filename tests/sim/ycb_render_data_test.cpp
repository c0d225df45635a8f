// Real meshes from $TACTEX_DATA_DIR: the YCB objects load and render with their instance masks.

#include <tactex/models/error.hpp>
#include <tactex/models/mesh_io.hpp>
#include <tactex/sim/rgbd_sensor.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <filesystem>

namespace tactex::sim {
namespace {

TEST(YcbData, MeshesLoadWithPlausibleSize) {
  TACTEX_REQUIRE_DATA_DIR(data);
  for (const std::string& name : test::ycbObjectNames()) {
    const std::string dir = data + "/objects/ycb/" + name;
    const TriangleMesh mesh = loadMesh(dir + "/textured_simple_reoriented.obj");
    EXPECT_EQ(mesh.validate(), "") << name;
    EXPECT_GT(mesh.triangles.size(), 5000u) << name;
    const Eigen::Vector3d extent = bounds(mesh).extent();
    EXPECT_GT(extent.minCoeff(), 0.02) << name;  // metres: every YCB object is 2..30 cm
    EXPECT_LT(extent.maxCoeff(), 0.30) << name;
    const std::vector<TriangleMesh> pieces = loadMeshPieces(dir + "/collision_vhacd.obj");
    EXPECT_GE(pieces.size(), 1u) << name;
  }
}

TEST(YcbData, DefaultSceneWithSixYcbObjectsRendersEveryObject) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const Scene scene = test::defaultSceneWithYcb(data, 6);
  ASSERT_EQ(scene.objects.size(), 11u);
  RgbdSensorSettings settings;
  settings.seed = 3;
  RgbdSensor sensor(scene, settings);
  const RgbdFrame frame = sensor.render(0);
  std::vector<size_t> pixels(scene.objects.size() + 1, 0);
  for (std::uint16_t m : frame.instance.data) ++pixels[m];
  for (const SceneObject& object : scene.objects)
    EXPECT_GT(pixels[object.mask_value], 300u) << object.id << " is not visible";
  EXPECT_GT(frame.validCount(), frame.depth.size() / 2);
}

TEST(YcbData, MissingMeshIsAnInputErrorNamingTheFile) {
  TACTEX_REQUIRE_DATA_DIR(data);
  try {
    loadMesh(data + "/objects/ycb/NoSuchObject/textured_simple_reoriented.obj");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("NoSuchObject/textured_simple_reoriented.obj"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos);
  }
}

}  // namespace
}  // namespace tactex::sim
