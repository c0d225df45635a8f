// Scan registration without an initial guess on synthetic range scans of the canonical block-with-post
// object (tests/fixtures): two views that overlap register to their true relative pose; a scan of
// another object overlaps nothing and is reported unregistered instead of guessed.

#include <tactex/perception/scan_registration.hpp>

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace tactex {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// A sensor 35 cm from the origin at azimuth `azimuth_deg`, 25 cm up, looking at the origin
/// (x right, y down, z forward).
Isometry3 sensorPose(double azimuth_deg) {
  const double a = azimuth_deg * kDeg;
  const Vec3 eye(0.35 * std::cos(a), 0.35 * std::sin(a), 0.25);
  const Vec3 forward = (-eye).normalized();
  const Vec3 right = forward.cross(Vec3::UnitZ()).normalized();
  Isometry3 T = Isometry3::Identity();
  T.linear() << right, forward.cross(right), forward;
  T.translation() = eye;
  return T;
}

/// The faces of `object` (world frame) turned towards the sensor, in the sensor's frame.
perception::ScanInput scanOf(const std::string& name, const test::OrientedSamples& object, const Isometry3& T_world_sensor) {
  const Eigen::Isometry3f T_sensor_world = T_world_sensor.inverse().cast<float>();
  const Eigen::Vector3f eye = T_world_sensor.translation().cast<float>();
  perception::ScanInput scan;
  scan.name = name;
  for (size_t k = 0; k < object.points.size(); ++k)
    if (object.normals[k].dot(eye - object.points[k]) > 0.0f) scan.points.push_back(T_sensor_world * object.points[k]);
  return scan;
}

TEST(ScanRegistration, OverlappingScansRegisterAndAScanOfSomethingElseStaysUnregistered) {
  const test::OrientedSamples block = test::surfaceSamples(test::blockWithPost(), 0.0012, 3);
  Isometry3 T_world_ball = Isometry3::Identity();
  T_world_ball.translation() = Vec3(0.0, 0.0, 0.05);
  const test::OrientedSamples ball =
      test::surfaceSamples(transformed(makeSuperquadric(Vec3(0.05, 0.05, 0.05), Eigen::Vector2d(1.0, 1.0)), T_world_ball), 0.0012, 4);
  const Isometry3 T_w_a = sensorPose(10.0), T_w_b = sensorPose(50.0), T_w_c = sensorPose(90.0);
  const std::vector<perception::ScanInput> scans = {scanOf("a", block, T_w_a), scanOf("b", block, T_w_b),
                                                    scanOf("ball", ball, sensorPose(30.0)), scanOf("c", block, T_w_c)};
  perception::ScanRegistrationSettings settings;
  settings.sensor = Vec3::Zero();  // the scans are in their sensors' frames
  const perception::ScanRegistrationResult r = perception::registerScans(scans, settings);
  EXPECT_EQ(r.status, perception::ScanRegistrationStatus::kPartlyRegistered) << toString(r.status);
  ASSERT_EQ(r.registered.size(), 4u);
  EXPECT_TRUE(r.registered[0] && r.registered[1] && r.registered[3]);
  EXPECT_FALSE(r.registered[2]) << "the ball overlaps none of the block's scans";
  const auto check = [&](size_t k, const Isometry3& T_w_k, const char* what) {
    const Isometry3 truth = T_w_a.inverse() * T_w_k;
    for (const Isometry3* T : {&r.T_first_scan_sequential[k], &r.T_first_scan_refined[k]}) {
      EXPECT_LT(rotationAngle(T->linear(), truth.linear()) / kDeg, 0.2) << what;
      EXPECT_LT((T->translation() - truth.translation()).norm(), 0.0005) << what;
    }
  };
  check(1, T_w_b, "b");
  check(3, T_w_c, "c");
  for (const perception::ScanEdge& e : r.edges) {
    if (e.i == 2 || e.j == 2) {
      EXPECT_FALSE(e.accepted) << "edge " << e.i << "-" << e.j;
    }
  }
}

TEST(ScanRegistration, BadSettingsThrowAndTooFewScansIsAStatus) {
  perception::ScanRegistrationSettings bad;
  bad.icp_distances.clear();
  EXPECT_THROW(perception::registerScans({}, bad), std::invalid_argument);
  perception::ScanInput one;
  one.points = test::surfaceSamples(test::blockWithPost(), 0.003, 1).points;
  const perception::ScanRegistrationResult r = perception::registerScans({one, perception::ScanInput{}});
  EXPECT_EQ(r.status, perception::ScanRegistrationStatus::kTooFewScans);
  EXPECT_TRUE(r.registered[0]);
  EXPECT_FALSE(r.registered[1]);
}

}  // namespace
}  // namespace tactex
