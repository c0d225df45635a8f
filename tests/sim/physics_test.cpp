// Pushing with MuJoCo against the expectations: straight pushes translate, off-centre
// pushes rotate, misses move nothing, static and too heavy objects block the force-limited gripper.

#include <tactex/models/error.hpp>
#include <tactex/models/pose_error.hpp>
#include <tactex/sim/physics.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace tactex::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;


/// A box 10 x 10 x 8 cm (0.3 kg) at the table centre.
Scene boxScene(double mass = 0.3) {
  Scene scene = test::singleBoxScene({0.10, 0.10, 0.08}, 0.0, 0.0);
  scene.objects[0].mass = mass;
  return scene;
}

PushAction translate(const Eigen::Vector2d& contact, const Eigen::Vector2d& direction, double distance,
                     double height = 0.03) {
  PushAction a;
  a.type = PushAction::Type::kTranslate;
  a.contact = contact;
  a.direction = direction;
  a.distance = distance;
  a.height = height;
  return a;
}

TEST(Physics, ObjectsRestWhereTheScenePutsThem) {
  const Scene scene = test::defaultScene();
  PhysicsWorld world(scene);
  const auto poses = world.objectPoses();
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const PoseError e = poseError(poses[i], scene.objects[i].T_world_object, objectCentroid(scene.objects[i]));
    EXPECT_LT(e.translation, 0.002) << scene.objects[i].id;
    EXPECT_LT(e.rotation, 1.0 * kDeg) << scene.objects[i].id;
  }
}

TEST(Physics, StraightPushThroughTheCentreTranslatesTheBox) {
  const Scene scene = boxScene();
  PhysicsWorld world(scene);
  // The box's -x face is at x = -0.05; push along +x through its centre.
  const PushOutcome out = world.execute(translate({-0.05, 0.0}, {1.0, 0.0}, 0.10));
  ASSERT_EQ(out.status, PushStatus::kOk) << out.detail;
  const Vec3 moved = out.poses_after[0].translation() - out.poses_before[0].translation();
  EXPECT_NEAR(moved.x(), 0.10, 0.01);
  EXPECT_NEAR(moved.y(), 0.0, 0.01);
  EXPECT_LT(std::abs(yawOf(out.poses_after[0]) - yawOf(out.poses_before[0])), 2.0 * kDeg);
  EXPECT_GT(out.gripper_path.size(), 5u);
  EXPECT_GT(out.simulated_seconds, 5.0);  // 10 cm at 2 cm/s, plus approach and retreat
}

TEST(Physics, OffCentrePushRotatesTheBox) {
  PhysicsWorld world(boxScene());
  // The fingers are 6.6 cm apart: with the gripper centred 6 cm off the box's axis, one finger
  // misses and the other pushes 2.7 cm off-centre.
  const PushOutcome out = world.execute(translate({-0.05, 0.06}, {1.0, 0.0}, 0.08));
  ASSERT_EQ(out.status, PushStatus::kOk) << out.detail;
  // Pushed at +y of its centre along +x: it turns clockwise (negative yaw).
  EXPECT_LT(yawOf(out.poses_after[0]) - yawOf(out.poses_before[0]), -5.0 * kDeg);
}

TEST(Physics, APushThatMissesMovesNothing) {
  PhysicsWorld world(boxScene());
  const PushOutcome out = world.execute(translate({-0.05, 0.25}, {1.0, 0.0}, 0.10));
  ASSERT_EQ(out.status, PushStatus::kOk) << out.detail;
  EXPECT_LT((out.poses_after[0].translation() - out.poses_before[0].translation()).norm(), 0.001);
}

TEST(Physics, RotationalPushTurnsTheBox) {
  // A long box 20 x 5 cm, turned about a point near its far end (where a box pushed near one end
  // pivots): the arc is centred 1 cm in from the -x end on the -y face and starts on that face
  // 7.5 cm past the middle, where its tangent points into the face.
  Scene scene = test::singleBoxScene({0.20, 0.05, 0.06});
  scene.objects[0].mass = 0.3;
  PhysicsWorld world(scene);
  PushAction a;
  a.type = PushAction::Type::kRotate;
  a.center = {-0.09, -0.025};
  a.contact = {0.075, -0.025};
  a.angle = 30.0 * kDeg;  // counter-clockwise
  a.height = 0.03;
  const PushOutcome out = world.execute(a);
  ASSERT_EQ(out.status, PushStatus::kOk) << out.detail;
  EXPECT_NEAR(yawOf(out.poses_after[0]) - yawOf(out.poses_before[0]), 30.0 * kDeg, 6.0 * kDeg);
}

TEST(Physics, ARotationalPushWhoseYawCrossesPiTurnsTheShortWay) {
  // The rotational push above, turned by 75 deg about the origin: the push direction turns from
  // 165 to 195 deg, across the +-pi seam of the waypoints' yaw.
  const Eigen::Rotation2Dd R(75.0 * kDeg);
  Scene scene = test::singleBoxScene({0.20, 0.05, 0.06});
  scene.objects[0].mass = 0.3;
  scene.objects[0].T_world_object.linear() = Eigen::AngleAxisd(75.0 * kDeg, Vec3::UnitZ()).toRotationMatrix();
  PhysicsWorld world(scene);
  PushAction a;
  a.type = PushAction::Type::kRotate;
  a.center = R * Eigen::Vector2d(-0.09, -0.025);
  a.contact = R * Eigen::Vector2d(0.075, -0.025);
  a.angle = 30.0 * kDeg;
  a.height = 0.03;
  const PushOutcome out = world.execute(a);
  ASSERT_EQ(out.status, PushStatus::kOk) << out.detail;
  const double turned = std::remainder(yawOf(out.poses_after[0]) - yawOf(out.poses_before[0]), 2 * M_PI);
  EXPECT_NEAR(turned, 30.0 * kDeg, 6.0 * kDeg);
  for (size_t k = 1; k < out.gripper_path.size(); ++k)  // recorded yaws stay wrapped, and change little
    EXPECT_LT(std::abs(std::remainder(out.gripper_path[k].yaw - out.gripper_path[k - 1].yaw, 2 * M_PI)), 0.3) << k;
}

TEST(Physics, ADiagonalPushIsLimitedToTheSameForce) {
  // Friction 0.5 x 9.81 x 5 kg = 24.5 N: more than the 20 N limit in any direction, less than the
  // 28 N that limiting x and y separately would allow along a diagonal.
  PhysicsWorld world(boxScene(5.0));
  const Eigen::Vector2d d = Eigen::Vector2d(1.0, 1.0).normalized();
  const PushOutcome out = world.execute(translate(-0.05 * Eigen::Vector2d(1.0, 1.0), d, 0.10));
  EXPECT_EQ(out.status, PushStatus::kBlocked) << out.detail;
}

TEST(Physics, PushingAStaticObjectIsBlockedAndNothingMoves) {
  Scene scene = boxScene();
  scene.objects[0].is_static = true;
  PhysicsWorld world(scene);
  const PushOutcome out = world.execute(translate({-0.05, 0.0}, {1.0, 0.0}, 0.10));
  EXPECT_EQ(out.status, PushStatus::kBlocked) << out.detail;
  EXPECT_TRUE(out.poses_after[0].isApprox(out.poses_before[0]));
}

TEST(Physics, AnObjectTooHeavyForTheForceLimitBlocks) {
  // Friction 0.5 x 9.81 x 10 kg = 49 N > 20 N.
  PhysicsWorld world(boxScene(10.0));
  const PushOutcome out = world.execute(translate({-0.05, 0.0}, {1.0, 0.0}, 0.10));
  EXPECT_EQ(out.status, PushStatus::kBlocked) << out.detail;
  EXPECT_LT((out.poses_after[0].translation() - out.poses_before[0].translation()).norm(), 0.01);
}

TEST(Physics, TheGripperEndsParkedAboveTheObjectsAndOutOfTheCamerasView) {
  const Scene scene = boxScene();
  PhysicsWorld world(scene);
  const GripperWaypoint start = world.gripperPose();
  world.execute(translate({-0.05, 0.0}, {1.0, 0.0}, 0.10));
  const GripperWaypoint g = world.gripperPose();
  EXPECT_NEAR(g.x, start.x, 0.005);
  EXPECT_NEAR(g.y, start.y, 0.005);
  EXPECT_LE(std::hypot(g.x - scene.robot.base.x(), g.y - scene.robot.base.y()), scene.robot.reach_max);
  EXPECT_GT(world.gripperHeight(), 0.08 + scene.robot.gripper.finger_length / 2);  // above the box
  const Vec3 p = scene.camera.T_world_camera.inverse() * Vec3(g.x, g.y, world.gripperHeight());
  const Vec2 uv = scene.camera.project(p);
  EXPECT_TRUE(p.z() <= 0 || uv.x() < 0 || uv.x() > scene.camera.K.width || uv.y() < 0 || uv.y() > scene.camera.K.height)
      << "parked gripper at pixel " << uv.transpose();
}

TEST(Physics, SameActionsSamePoses) {
  const Scene scene = boxScene();
  PhysicsWorld a(scene), b(scene);
  const PushOutcome oa = a.execute(translate({-0.05, 0.02}, {1.0, 0.0}, 0.06));
  const PushOutcome ob = b.execute(translate({-0.05, 0.02}, {1.0, 0.0}, 0.06));
  EXPECT_TRUE(oa.poses_after[0].isApprox(ob.poses_after[0], 1e-12));
}

TEST(Physics, APushedObjectPushesTheNextOneAndFreezingDistantObjectsChangesNothing) {
  // Box A pushed 15 cm into box B, which starts out of the fingers' reach (frozen at first).
  Scene scene = boxScene();
  SceneObject b = scene.objects[0];
  b.id = "b";
  b.mask_value = 2;
  b.T_world_object.translation().x() = 0.20;
  scene.objects.push_back(b);
  const PushAction push = translate({-0.05, 0.0}, {1.0, 0.0}, 0.15);
  PhysicsSettings all_free;
  all_free.freeze_distant_objects = false;
  PhysicsWorld frozen(scene), free(scene, all_free);
  const PushOutcome f = frozen.execute(push), a = free.execute(push);
  ASSERT_EQ(f.status, PushStatus::kOk) << f.detail;
  ASSERT_EQ(a.status, PushStatus::kOk) << a.detail;
  EXPECT_GT(f.poses_after[1].translation().x() - f.poses_before[1].translation().x(), 0.03);  // B was pushed
  for (size_t i = 0; i < 2; ++i) {
    const PoseError e = poseError(f.poses_after[i], a.poses_after[i], objectCentroid(scene.objects[i]));
    EXPECT_LT(e.translation, 0.002) << scene.objects[i].id;
    EXPECT_LT(e.rotation, 1.0 * kDeg) << scene.objects[i].id;
  }
}

TEST(Physics, ATallBoxPushedOnItsBroadFaceSlidesWhereverItStands) {
  // MuJoCo's box-box collider gives a box resting face to face on the table slab, in some poses,
  // phantom contacts a box's width deep (google-deepmind/mujoco#3476); unguarded, the solver flung
  // the box of the seventh pose here at 28 m/s. sim drops them (box_box_guard.hpp).
  for (int i = 0; i < 12; ++i) {
    Scene scene = test::singleBoxScene({0.19, 0.07, 0.28}, 0.3 * std::sin(0.37 * i), 0.2 * std::cos(0.53 * i));
    SceneObject& box = scene.objects[0];
    box.mass = 0.4;
    box.friction = 0.5;
    box.T_world_object.linear() = Eigen::AngleAxisd(3.0 * i * kDeg, Vec3::UnitZ()).toRotationMatrix();
    PhysicsWorld world(scene);
    const Isometry3 before = world.objectPoses()[0];
    const Vec2 normal = (before.linear() * Vec3::UnitY()).head<2>().normalized();
    const PushOutcome out = world.execute(translate(before.translation().head<2>() - 0.035 * normal, normal, 0.05, 0.025));
    ASSERT_EQ(out.status, PushStatus::kOk) << "pose " << i << ": " << out.detail;
    const Vec3 moved = out.poses_after[0].translation() - before.translation();
    EXPECT_NEAR(moved.head<2>().dot(normal), 0.05, 0.01) << "pose " << i;
    EXPECT_LT(std::abs(moved.z()), 0.002) << "pose " << i;
  }
}

TEST(Physics, ActionsThatCannotRunAreErrorsBeforeAnythingMoves) {
  PhysicsWorld world(boxScene());
  PushAction unknown = translate({-0.05, 0.0}, {1.0, 0.0}, 0.1);
  unknown.target = "no_such_object";
  EXPECT_THROW(world.execute(unknown), InputError);
  EXPECT_THROW(world.execute(translate({2.0, 0.0}, {1.0, 0.0}, 0.1)), InputError);
  EXPECT_EQ(world.time(), PhysicsWorld(boxScene()).time());
}

}  // namespace
}  // namespace tactex::sim
