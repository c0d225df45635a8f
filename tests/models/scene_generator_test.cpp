// Random table-top scenes: k objects within reach, apart by the gap, resting on the table, valid;
// the same seed gives the same scene, another seed another; impossible requests are errors.

#include <tactex/models/error.hpp>
#include <tactex/models/footprint.hpp>
#include <tactex/models/scene_generator.hpp>
#include <tactex/models/scene_io.hpp>
#include <tactex_test/fixtures.hpp>

#include "generated_scene_checks.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tactex {
namespace {

TEST(SceneGenerator, ProceduralObjectsArePlacedApartWithinReach) {
  const Scene base = test::defaultScene();
  SceneGeneratorSettings s;
  for (const int k : {0, 1, 4, 8}) {
    s.num_objects = k;
    expectPlaced(generateScene(base, s, 11), s);
  }
}

TEST(SceneGenerator, TheSeedDecidesTheScene) {
  const Scene base = test::defaultScene();
  SceneGeneratorSettings s;
  s.num_objects = 5;
  const Scene a = generateScene(base, s, 3), b = generateScene(base, s, 3), c = generateScene(base, s, 4);
  for (size_t k = 0; k < a.objects.size(); ++k) {
    EXPECT_TRUE(a.objects[k].T_world_object.isApprox(b.objects[k].T_world_object, 0.0)) << k;
    EXPECT_EQ(a.objects[k].mesh.vertices.size(), b.objects[k].mesh.vertices.size());
  }
  EXPECT_FALSE(a.objects[0].T_world_object.isApprox(c.objects[0].T_world_object));
}

TEST(SceneGenerator, ObjectsRestOnTheTable) {
  SceneGeneratorSettings s;
  s.num_objects = 6;
  for (const SceneObject& o : generateScene(test::defaultScene(), s, 5).objects) {
    double lowest = 1e9;
    for (const auto& v : o.mesh.vertices) lowest = std::min(lowest, (o.T_world_object * v.cast<double>()).z());
    EXPECT_NEAR(lowest, 0.0, 1e-9) << o.id;
  }
}

TEST(SceneGenerator, ImpossibleRequestsAreErrors) {
  SceneGeneratorSettings s;
  s.num_objects = 40;
  s.min_size = s.max_size = 0.12;
  s.attempts = 20;
  s.restarts = 2;
  EXPECT_NE(test::inputError([&] { generateScene(test::defaultScene(), s, 1); }).find("cannot place 40 objects"), std::string::npos);
  SceneGeneratorSettings none;
  none.procedural = false;
  EXPECT_FALSE(none.validate().empty());
  EXPECT_THROW(generateScene(test::defaultScene(), none, 1), std::invalid_argument);
}

}  // namespace
}  // namespace tactex
