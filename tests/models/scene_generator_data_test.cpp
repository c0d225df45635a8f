// The scene generator drawing YCB meshes ($TACTEX_DATA_DIR/objects/ycb): placed apart within reach,
// with their convex collision pieces.

#include <tactex/models/footprint.hpp>
#include <tactex/models/scene_generator.hpp>
#include <tactex/models/scene_io.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace tactex {
namespace {

void expectPlaced(const Scene& scene, const SceneGeneratorSettings& s) {
  ASSERT_EQ(static_cast<int>(scene.objects.size()), s.num_objects);
  EXPECT_EQ(checkScene(scene), "");
  for (size_t k = 0; k < scene.objects.size(); ++k) {
    const SceneObject& o = scene.objects[k];
    EXPECT_EQ(o.mask_value, k + 1);
    const double r = std::hypot(o.rest.x - scene.robot.base.x(), o.rest.y - scene.robot.base.y());
    EXPECT_GT(r, scene.robot.reach_min + s.reach_margin - 1e-9) << o.id;
    EXPECT_LT(r, scene.robot.reach_max - s.reach_margin + 1e-9) << o.id;
    for (size_t j = 0; j < k; ++j)
      EXPECT_GT(polygonDistance(footprint(o.mesh, o.T_world_object), footprint(scene.objects[j].mesh, scene.objects[j].T_world_object)),
                s.min_gap)
          << o.id << " and " << scene.objects[j].id;
  }
}

TEST(SceneGenerator, YcbMeshesJoinThePoolWithTheirCollisionPieces) {
  TACTEX_REQUIRE_DATA_DIR(data);
  SceneGeneratorSettings s;
  s.num_objects = 5;
  s.procedural = false;
  s.ycb_folder = data + "/objects/ycb";
  const Scene scene = generateScene(test::defaultScene(), s, 2);
  expectPlaced(scene, s);
  for (const SceneObject& o : scene.objects) {
    EXPECT_EQ(o.shape.type, ShapeSpec::Type::kMesh) << o.id;
    EXPECT_FALSE(o.convex_pieces.empty()) << o.id;
  }
}

}  // namespace
}  // namespace tactex
