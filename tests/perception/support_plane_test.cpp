// The support plane (thesis Sec. 3.3, App. B.2) against known planes: hand-made clouds with boxes,
// a tilted camera, an empty table, no valid points, and the simulated Kinect on the default scene.

#include <tactex/perception/support_plane.hpp>
#include <tactex/sim/rgbd_sensor.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace tactex::perception {
namespace {

/// Angle (rad) between the fitted and the true plane's normals, and the largest distance (m) of
/// the true plane's `corners` from the fitted plane.
struct PlaneError {
  double angle = 0.0;
  double distance = 0.0;
};
PlaneError planeError(const Plane& fitted, const Eigen::Vector3d& true_normal, const std::vector<Eigen::Vector3d>& corners) {
  PlaneError e;
  e.angle = std::acos(std::clamp(std::abs(fitted.normal.dot(true_normal.normalized())), 0.0, 1.0));
  for (const auto& c : corners) e.distance = std::max(e.distance, std::abs(fitted.signedDistance(c)));
  return e;
}

/// An organized cloud seen by a camera at `T_world_camera` of the plane z = 0 with boxes on it,
/// each point with Gaussian depth noise of `sigma`.
OrganizedCloud syntheticCloud(const Isometry3& T_world_camera, double sigma, bool boxes, std::uint64_t seed) {
  PinholeCamera camera;
  camera.T_world_camera = T_world_camera;
  OrganizedCloud cloud;
  cloud.width = camera.K.width;
  cloud.height = camera.K.height;
  cloud.points.assign(static_cast<size_t>(cloud.width) * cloud.height,
                      Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  const Vec3 o = T_world_camera.translation();
  for (int v = 0; v < cloud.height; ++v)
    for (int u = 0; u < cloud.width; ++u) {
      const Vec3 d = T_world_camera.linear() * camera.backProject(u, v, 1.0);  // z-depth 1 direction
      if (d.z() >= 0) continue;
      double t = -o.z() / d.z();  // hit of z = 0
      const Vec3 hit = o + t * d;
      if (std::abs(hit.x()) > 0.6 || std::abs(hit.y()) > 0.4) continue;
      // Boxes 10 cm tall over |x - cx| < 0.05, |y| < 0.05 at cx = -0.2, 0.2: the top face is hit
      // first where the ray crosses z = 0.1 above the box.
      if (boxes) {
        const double t_top = (0.1 - o.z()) / d.z();
        const Vec3 top = o + t_top * d;
        for (double cx : {-0.2, 0.2})
          if (std::abs(top.x() - cx) < 0.05 && std::abs(top.y()) < 0.05) t = t_top;
      }
      t += noise(rng);  // along a unit-z-depth ray, t is the z-depth
      cloud.points[static_cast<size_t>(v) * cloud.width + u] = camera.backProject(u, v, t).cast<float>();
    }
  return cloud;
}

/// The true plane (world z = 0) in the camera frame: normal and the four table corners.
std::pair<Eigen::Vector3d, std::vector<Eigen::Vector3d>> truePlane(const Isometry3& T_world_camera) {
  const Isometry3 T_camera_world = T_world_camera.inverse();
  std::vector<Eigen::Vector3d> corners;
  for (double x : {-0.6, 0.6})
    for (double y : {-0.4, 0.4}) corners.push_back(T_camera_world * Vec3(x, y, 0.0));
  return {T_camera_world.linear() * Vec3::UnitZ(), corners};
}

TEST(SupportPlane, HandMadeCloudWithBoxesUnderATiltedCamera) {
  for (const Vec3& eye : {Vec3(0.0, -0.9, 0.9), Vec3(0.5, -0.7, 0.6), Vec3(-0.3, -0.4, 1.2)}) {
    const Isometry3 T_world_camera = lookAt(eye, Vec3(0.0, 0.0, 0.0));
    const OrganizedCloud cloud = syntheticCloud(T_world_camera, 0.002, true, 1);
    const PlaneFitResult fit = fitSupportPlane(cloud);
    ASSERT_EQ(fit.status, PlaneFitStatus::kOk) << eye.transpose();
    const auto [normal, corners] = truePlane(T_world_camera);
    const PlaneError e = planeError(fit.plane, normal, corners);
    EXPECT_LT(e.angle, 0.1 * M_PI / 180.0) << eye.transpose();
    EXPECT_LT(e.distance, 0.002) << eye.transpose();
    EXPECT_GT(fit.plane.normal.dot(normal), 0.0) << "normal towards the camera";
    EXPECT_GT(fit.plane.d, 0.0);
    EXPECT_NEAR(fit.rms, 0.002 * std::abs(normal.z()), 0.0015);
    // The box tops are 10 cm above the plane: none of them is an inlier.
    size_t box_inliers = 0;
    for (size_t i = 0; i < cloud.points.size(); ++i)
      if (fit.inliers[i] && std::abs(fit.plane.signedDistance(cloud.points[i].cast<double>())) > 0.05) ++box_inliers;
    EXPECT_EQ(box_inliers, 0u);
  }
}

TEST(SupportPlane, EmptyTableStillHasAPlaneAndSameSeedSameResult) {
  const Isometry3 T_world_camera = lookAt(Vec3(0.0, -0.9, 0.9), Vec3::Zero());
  const OrganizedCloud cloud = syntheticCloud(T_world_camera, 0.001, false, 2);
  const PlaneFitResult a = fitSupportPlane(cloud), b = fitSupportPlane(cloud);
  ASSERT_EQ(a.status, PlaneFitStatus::kOk);
  EXPECT_EQ(a.plane.normal, b.plane.normal);
  EXPECT_EQ(a.inlier_count, b.inlier_count);
  EXPECT_GT(a.inlier_count, a.valid_count * 99 / 100);
}

TEST(SupportPlane, NoValidPointsIsAStatusNotACrash) {
  OrganizedCloud nan_cloud;
  nan_cloud.width = 64;
  nan_cloud.height = 48;
  nan_cloud.points.assign(64 * 48, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  EXPECT_EQ(fitSupportPlane(nan_cloud).status, PlaneFitStatus::kTooFewPoints);
  OrganizedCloud empty;
  EXPECT_EQ(fitSupportPlane(empty).status, PlaneFitStatus::kTooFewPoints);
  // Points on a line: no plane.
  OrganizedCloud line = nan_cloud;
  for (int u = 0; u < 64; ++u) line.points[static_cast<size_t>(u)] = Eigen::Vector3f(0.01f * static_cast<float>(u), 0.0f, 1.0f);
  EXPECT_NE(fitSupportPlane(line).status, PlaneFitStatus::kOk);
  PlaneFitSettings bad;
  bad.inlier_threshold = 0.0;
  EXPECT_THROW(fitSupportPlane(line, bad), std::invalid_argument);
}

TEST(SupportPlane, SimulatedKinectOnTheDefaultScene) {
  const Scene scene = test::defaultScene();
  sim::RgbdSensorSettings settings;
  settings.seed = 9;
  sim::RgbdSensor sensor(scene, settings);
  const OrganizedCloud cloud = toCameraCloud(sensor.render(0), scene.camera);
  const PlaneFitResult fit = fitSupportPlane(cloud);
  ASSERT_EQ(fit.status, PlaneFitStatus::kOk);
  const auto [normal, corners] = truePlane(scene.camera.T_world_camera);
  const PlaneError e = planeError(fit.plane, normal, corners);
  EXPECT_LT(e.angle, 0.3 * M_PI / 180.0);  // the targets, one scene
  EXPECT_LT(e.distance, 0.003);
  std::cout << "[ measured ] default scene: angle " << e.angle * 180 / M_PI << " deg, corner distance "
            << e.distance * 1000 << " mm, " << fit.inlier_count << " inliers, rms " << fit.rms * 1000 << " mm\n";
}

}  // namespace
}  // namespace tactex::perception
