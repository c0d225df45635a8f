// The scene generator drawing YCB meshes ($TACTEX_DATA_DIR/objects/ycb): placed apart within reach,
// with their convex collision pieces.

#include <tactex/models/footprint.hpp>
#include <tactex/models/scene_generator.hpp>
#include <tactex/models/scene_io.hpp>
#include <tactex_test/fixtures.hpp>

#include "generated_scene_checks.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tactex {
namespace {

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
