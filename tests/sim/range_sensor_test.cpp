// The paper's range sensor simulated: range shadows of a box-like rock on flat sand where the sensor
// geometry says (the segment from the lit point to the projector passes through the rock), measured
// coordinates on the true surfaces within the 16-bit coding's step, and seeded noise.

#include <tactex/sim/range_sensor.hpp>
#include <tactex_test/terrain.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace tactex {
namespace {

/// rock paper Eq. (5) for an unposed superquadric (no noise on the rock).
double insideOutside(const Rock& rock, const Vec3& p_world) {
  const Vec3 p = rock.T_world_rock.inverse() * p_world;
  const double e1 = rock.e[0], e2 = rock.e[1];
  const double xy = std::pow(std::abs(p.x() / rock.a.x()), 2.0 / e2) + std::pow(std::abs(p.y() / rock.a.y()), 2.0 / e2);
  return std::pow(xy, e2 / e1) + std::pow(std::abs(p.z() / rock.a.z()), 2.0 / e1);
}

TEST(RangeSensor, ShadowsOfABoxOnAPlaneLieWhereTheSensorGeometrySays) {
  test::RockPlacement box;
  box.a = Eigen::Vector3d(0.03, 0.02, 0.02);
  box.e = Eigen::Vector2d(0.3, 0.3);  // box-like
  box.yaw = 0.4;
  const TerrainScene scene = test::flatTerrain({box});
  const sim::RangeSensor sensor(scene);
  const sim::RangeCapture c = sensor.capture();
  const RangeSensorGeometry& g = sensor.geometry();
  const Rock& rock = scene.rocks[0];
  int checked = 0, agree = 0, shadows = 0;
  for (int v = 0; v < c.image.height(); ++v)
    for (int u = 0; u < c.image.width(); ++u) {
      if (c.rock_ids(u, v) != 0) continue;
      // Where the camera ray meets the flat sand (z = 0).
      const Vec3 C = g.camera.T_world_camera.translation();
      const Vec3 d = g.camera.T_world_camera.linear() * g.camera.backProject(u, v, 1.0);
      if (!(d.z() < 0.0)) continue;
      const Vec3 X = C - C.z() / d.z() * d;
      if (std::abs(X.x()) > 0.19 || std::abs(X.y()) > 0.19) continue;
      double lowest = 1e9;
      for (int k = 1; k < 400; ++k) lowest = std::min(lowest, insideOutside(rock, X + (g.projector - X) * (k / 400.0)));
      if (lowest > 0.8 && lowest < 1.25) continue;  // the ray grazes the tessellated surface: either answer
      const bool expected = lowest <= 0.8;
      ++checked;
      shadows += expected;
      agree += expected == c.image.shadow(u, v);
      if (!c.image.shadow(u, v)) {
        ASSERT_TRUE(c.image.valid(u, v)) << u << " " << v;
        EXPECT_NEAR(c.image.point(u, v).z(), 0.0, 2e-5);  // the coding's step, no noise configured
      }
    }
  EXPECT_GT(shadows, 100);
  EXPECT_GE(agree, checked - checked / 200) << agree << " of " << checked;  // 99.5 %
}

TEST(RangeSensor, NoiseFollowsTheSeedAndTheFrameAndStaysAlongTheRay) {
  test::RockPlacement rock;
  TerrainScene scene = test::flatTerrain({rock}, 3);
  scene.sensor.noise = 0.0005;
  const sim::RangeSensor sensor(scene);
  const sim::RangeCapture a = sensor.capture(0), b = sensor.capture(0), c = sensor.capture(1);
  EXPECT_EQ(a.image.z.data, b.image.z.data);
  EXPECT_NE(a.image.z.data, c.image.z.data);
  double sum_sq = 0.0;
  int n = 0;
  for (int v = 0; v < a.image.height(); ++v)
    for (int u = 0; u < a.image.width(); ++u)
      if (a.image.valid(u, v) && a.rock_ids(u, v) == 0) {
        const Vec3 p = a.image.point(u, v).cast<double>();
        const Vec3 C = sensor.geometry().camera.T_world_camera.translation();
        const double along = p.z() / ((C - p).normalized().z());  // distance to z = 0 along the ray
        sum_sq += along * along, ++n;
      }
  ASSERT_GT(n, 1000);
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.0005, 0.00005);
}

}  // namespace
}  // namespace tactex
