#pragma once
// The checks a generated scene must pass (the generator's unit and data tests).

#include <tactex/models/footprint.hpp>
#include <tactex/models/scene_generator.hpp>
#include <tactex/models/scene_io.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace tactex {

/// k objects, mask values 1..k, within reach less the margin, footprints apart by the gap, valid.
inline void expectPlaced(const Scene& scene, const SceneGeneratorSettings& s) {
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

}  // namespace tactex
