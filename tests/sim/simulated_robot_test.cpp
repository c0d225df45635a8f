// The simulated world behind the exploration loop's interfaces: sensing where physics put the
// objects, pushes reported as an arm would, ground truth kept apart.

#include <tactex/models/error.hpp>
#include <tactex/sim/simulated_robot.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

namespace tactex::sim {
namespace {

TEST(SimulatedRobot, SensesFramesWithGroundTruthMasksAndPushesTheBox) {
  const Scene scene = test::singleBoxScene({0.10, 0.10, 0.08}, 0.0, 0.05);
  SimulatedRobot robot(scene);
  EXPECT_EQ(robot.camera().K.width, scene.camera.K.width);
  EXPECT_DOUBLE_EQ(robot.robot().reach_max, scene.robot.reach_max);
  ASSERT_EQ(robot.objects().size(), 1u);
  const std::vector<RgbdFrame> frames = robot.sense(3);
  ASSERT_EQ(frames.size(), 3u);
  size_t box_pixels = 0;
  for (const std::uint16_t v : frames[0].instance.data) box_pixels += v == scene.objects[0].mask_value;
  EXPECT_GT(box_pixels, 500u);
  EXPECT_NE(frames[0].depth.data, frames[1].depth.data);  // each frame draws its own temporal noise

  const Isometry3 before = robot.objectPoses()[0];
  PushAction push;
  push.type = PushAction::Type::kTranslate;
  push.contact = {0.0, 0.0};  // the box's near face (it spans y 0.0 .. 0.1)
  push.direction = {0.0, 1.0};
  push.distance = 0.06;
  push.height = 0.03;
  const ExecutionReport report = robot.execute(push);
  EXPECT_EQ(report.status, PushStatus::kOk) << report.detail;
  EXPECT_FALSE(report.landed);
  EXPECT_FALSE(report.gripper_path.empty());
  EXPECT_GT(report.seconds, 0.0);
  const Isometry3 after = robot.objectPoses()[0];
  EXPECT_NEAR(after.translation().y() - before.translation().y(), 0.05, 0.02);
  EXPECT_GT(robot.simulatedSeconds(), 0.0);
}

TEST(SimulatedRobot, FingersComingDownOnTheBoxReportALanding) {
  const Scene scene = test::singleBoxScene({0.10, 0.10, 0.08}, 0.0, 0.05);
  SimulatedRobot robot(scene);
  PushAction push;
  push.type = PushAction::Type::kTranslate;
  push.contact = {0.0, 0.09};  // inside the box's footprint: the fingers land on its top
  push.direction = {0.0, 1.0};
  push.distance = 0.05;
  push.height = 0.03;
  const ExecutionReport report = robot.execute(push);
  EXPECT_EQ(report.status, PushStatus::kBlocked);
  EXPECT_TRUE(report.landed) << report.detail;
}

TEST(SimulatedRobot, APushOffTheTableIsRefusedAsBadInput) {
  SimulatedRobot robot(test::singleBoxScene({0.10, 0.10, 0.08}));
  PushAction push;
  push.contact = {2.0, 0.0};
  EXPECT_NE(test::inputError([&] { robot.execute(push); }).find("push:"), std::string::npos);
}

}  // namespace
}  // namespace tactex::sim
