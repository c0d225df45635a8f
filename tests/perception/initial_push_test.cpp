// The initial push (thesis Sec. 4.2): region growing gives one region per visible face of a box,
// and on the default scene the push lands on a side face of an object and pushes into it.

#include <tactex/perception/initial_push.hpp>
#include <tactex/perception/scene_perception.hpp>
#include <tactex/sim/rgbd_sensor.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <map>

namespace tactex::perception {
namespace {

RgbdFrame renderOnce(const Scene& scene, std::uint64_t seed) {
  sim::RgbdSensorSettings settings;
  settings.seed = seed;
  sim::RgbdSensor sensor(scene, settings);
  return sensor.render(0);
}

TEST(InitialPush, RegionGrowingGivesOneRegionPerVisibleFaceOfABox) {
  // Yaw 0: the camera straight in front sees the top and the -y face; yaw 35 deg: also a side.
  for (const auto& [yaw_deg, faces] : std::vector<std::pair<double, size_t>>{{0.0, 2}, {35.0, 3}}) {
    Scene scene = test::singleBoxScene({0.12, 0.12, 0.12});
    scene.sensor.noise = SensorSpec::Noise::kNone;
    const double yaw = yaw_deg * M_PI / 180.0;
    scene.objects[0].T_world_object = fromPose2({0.0, 0.0, yaw}, 0.06);
    const RgbdFrame frame = renderOnce(scene, 0);
    const OrganizedCloud cloud = toCameraCloud(frame, scene.camera);
    std::vector<std::uint8_t> box(frame.instance.size(), 0);
    for (size_t i = 0; i < box.size(); ++i) box[i] = frame.instance.data[i] == 1;
    RegionSettings settings;
    settings.min_points = 200;
    const std::vector<Region> regions = growRegions(cloud, organizedNormals(cloud, settings.normal_radius), box, settings);
    ASSERT_EQ(regions.size(), faces) << "yaw " << yaw_deg;
    // Each region's normal is one of the box's face normals (camera frame), each face once.
    const Mat3 R_camera_object = scene.camera.T_world_camera.linear().transpose() * scene.objects[0].T_world_object.linear();
    std::map<int, int> matched;
    for (const Region& r : regions) {
      int best = -1;
      double best_dot = 0.0;
      for (int f = 0; f < 6; ++f) {
        Vec3 n = Vec3::Zero();
        n[f / 2] = f % 2 ? -1.0 : 1.0;
        const double d = r.normal.dot(R_camera_object * n);
        if (d > best_dot) best_dot = d, best = f;
      }
      EXPECT_GT(best_dot, std::cos(3.0 * M_PI / 180.0)) << "yaw " << yaw_deg;
      ++matched[best];
    }
    for (const auto& [face, count] : matched) EXPECT_EQ(count, 1) << "face " << face;
  }
}

TEST(InitialPush, OnTheDefaultSceneThePushLandsOnASideFaceAndPushesIntoTheObject) {
  const Scene scene = test::defaultScene();
  sim::RgbdSensorSettings settings;
  settings.seed = 6;
  sim::RgbdSensor sensor(scene, settings);
  std::vector<RgbdFrame> frames;
  std::vector<const RgbdFrame*> pointers;
  for (int k = 0; k < 5; ++k) frames.push_back(sensor.render(k));
  for (const RgbdFrame& f : frames) pointers.push_back(&f);
  const ScenePerception seen = perceiveScene(pointers, scene.camera, {}, scene.camera.T_world_camera, &scene.robot);
  const PlaneFitResult& plane = seen.plane;
  ASSERT_EQ(plane.status, PlaneFitStatus::kOk);
  const InitialPushResult push = initialPush(seen.cloud, plane.plane, seen.candidates, scene.camera.T_world_camera);
  ASSERT_EQ(push.status, InitialPushStatus::kOk);
  // A side face: its normal far from the plane's.
  EXPECT_LT(std::abs(push.face.normal.dot(plane.plane.normal)), std::cos(60.0 * M_PI / 180.0));
  // On a real object, and into it.
  std::map<std::uint16_t, size_t> votes;
  for (size_t i : push.face.pixels) ++votes[frames[0].instance.data[i]];
  const auto object = std::max_element(votes.begin(), votes.end(), [](auto& a, auto& b) { return a.second < b.second; })->first;
  ASSERT_NE(object, 0);
  const SceneObject& target = scene.objects[object - 1u];
  const Vec3 centre = target.T_world_object * objectCentroid(target);
  EXPECT_GT((centre.head<2>() - push.action.contact).dot(push.action.direction), 0.0) << target.id;
  EXPECT_EQ(checkAction(push.action, scene), "");
  std::cout << "[ measured ] initial push: candidate " << push.candidate << " (" << target.id << "), "
            << push.face.pixels.size() << " face points, contact " << push.action.contact.transpose() << ", direction "
            << push.action.direction.transpose() << ", height " << push.action.height << " m\n";
}

TEST(InitialPush, NothingReachableIsAStatus) {
  CandidateResult none;
  OrganizedCloud cloud;
  EXPECT_EQ(initialPush(cloud, Plane{}, none, Isometry3::Identity()).status, InitialPushStatus::kNoReachableCandidate);
}

}  // namespace
}  // namespace tactex::perception
