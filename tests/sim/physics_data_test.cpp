// Pushing real YCB objects from $TACTEX_DATA_DIR (collision: their collision_vhacd.obj pieces; mass
// and friction from model.urdf), each alone at the table centre: they rest where they are put, the
// cracker box pushed on its narrow face and the soup can pushed through its centre slide the pushed
// distance, and when the cracker box pushed on its broad face tips, the push says so.

#include <tactex/models/pose_error.hpp>
#include <tactex/sim/physics.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

namespace tactex::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;


/// Angle of the object's vertical axis from the world's.
double tiltOf(const Isometry3& T) { return std::acos(std::clamp(T.linear().col(2).z(), -1.0, 1.0)); }

struct Moved {
  double distance = 0.0;  // m, horizontal, of the centre of mass
  double yaw = 0.0;       // rad
  double tilt = 0.0;      // rad, after the push
};

/// How the push moved scene object 0, printed and recorded as test properties.
Moved moved(const SceneObject& object, const PushOutcome& out, const std::string& label) {
  const Vec3 c = objectCentroid(object);
  Moved m;
  m.distance = (out.poses_after[0] * c - out.poses_before[0] * c).head<2>().norm();
  m.yaw = std::remainder(yawOf(out.poses_after[0]) - yawOf(out.poses_before[0]), 2 * M_PI);
  m.tilt = tiltOf(out.poses_after[0]);
  std::cout << "[ measured ] " << label << ": " << toString(out.status) << ", moved " << m.distance * 1000
            << " mm, yaw " << m.yaw / kDeg << " deg, tilt " << m.tilt / kDeg << " deg\n";
  ::testing::Test::RecordProperty("push_status", toString(out.status));
  ::testing::Test::RecordProperty("moved_mm", std::to_string(m.distance * 1000));
  ::testing::Test::RecordProperty("yaw_deg", std::to_string(m.yaw / kDeg));
  ::testing::Test::RecordProperty("tilt_deg", std::to_string(m.tilt / kDeg));
  return m;
}

/// A translational push along the object's horizontal axis `axis` (0: x, 1: y, object frame) through
/// its centre of mass, with the fingers meeting it `depth` behind that centre and their centres at
/// `height_fraction` of its height.
PushAction pushThroughCentre(const SceneObject& object, int axis, double depth, double height_fraction) {
  const Vec3 centre = object.T_world_object * massProperties(object.mesh, object.mass).center;
  PushAction a;
  a.type = PushAction::Type::kTranslate;
  a.direction = object.T_world_object.linear().col(axis).head<2>().normalized();
  a.contact = centre.head<2>() - depth * a.direction;
  a.distance = 0.10;
  a.height = height_fraction * bounds(object.mesh).extent().z();
  a.target = object.id;
  return a;
}

/// Object-frame bounds of the collision pieces (what the fingers meet).
Aabb collisionBounds(const SceneObject& object) {
  TriangleMesh all;
  for (const TriangleMesh& piece : object.convex_pieces) append(all, piece);
  return bounds(all);
}

/// A box's flat face across `axis`, from its centre of mass.
double faceDepth(const SceneObject& object, int axis) {
  return massProperties(object.mesh, object.mass).center[axis] - collisionBounds(object).min[axis];
}

/// The box's shorter horizontal axis (its thickness): pushing along it meets the broad face.
int shortAxis(const SceneObject& object) {
  const Eigen::Vector3d e = collisionBounds(object).extent();
  return e.x() < e.y() ? 0 : 1;
}

TEST(YcbPhysics, ObjectsRestWhereTheyArePut) {
  TACTEX_REQUIRE_DATA_DIR(data);
  for (const std::string name : {"YcbCrackerBox", "YcbTomatoSoupCan"}) {
    const Scene scene = test::loneYcbScene(data, name);
    PhysicsWorld world(scene);
    const SceneObject& object = scene.objects[0];
    const PoseError e = poseError(world.objectPoses()[0], object.T_world_object, objectCentroid(object));
    std::cout << "[ measured ] " << name << " at rest: moved " << e.translation * 1000 << " mm, turned "
              << e.rotation / kDeg << " deg\n";
    EXPECT_LT(e.translation, 0.003) << name;
    EXPECT_LT(e.rotation, 2.0 * kDeg) << name;
  }
}

TEST(YcbPhysics, CrackerBoxPushedOnItsNarrowFaceSlides) {
  TACTEX_REQUIRE_DATA_DIR(data);
  Scene scene = test::loneYcbScene(data, "YcbCrackerBox");
  // The narrow face is 6.2 cm wide (collision box): with 3 cm between them, the fingers' centres
  // (4.6 cm apart) both land on it. The default 5 cm gap straddles its edges: see the next test.
  scene.robot.gripper.finger_gap = 0.03;
  const SceneObject& box = scene.objects[0];
  PhysicsWorld world(scene);
  // Along the long horizontal axis, below the centre of mass (0.4 of the 21 cm height).
  const int axis = 1 - shortAxis(box);
  const PushOutcome out = world.execute(pushThroughCentre(box, axis, faceDepth(box, axis), 0.4));
  const Moved m = moved(box, out, "cracker box, narrow face");
  ASSERT_EQ(out.status, PushStatus::kOk) << out.detail;
  EXPECT_NEAR(m.distance, 0.10, 0.02);
  EXPECT_LT(std::abs(m.yaw), 5.0 * kDeg);
  EXPECT_LT(m.tilt, 2.0 * kDeg);
}

TEST(YcbPhysics, DefaultFingersStraddlingTheNarrowFaceStillSlideTheBox) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const Scene scene = test::loneYcbScene(data, "YcbCrackerBox");
  const SceneObject& box = scene.objects[0];
  PhysicsWorld world(scene);
  // Finger centres 6.6 cm apart on a 6.2 cm face: they push its edges and the box may turn between
  // them (measured: about 16 deg); it still slides upright.
  const int axis = 1 - shortAxis(box);
  const PushOutcome out = world.execute(pushThroughCentre(box, axis, faceDepth(box, axis), 0.4));
  const Moved m = moved(box, out, "cracker box, narrow face, default fingers");
  ASSERT_EQ(out.status, PushStatus::kOk) << out.detail;
  EXPECT_NEAR(m.distance, 0.10, 0.02);
  EXPECT_LT(m.tilt, 2.0 * kDeg);
}

TEST(YcbPhysics, SoupCanPushedThroughItsCentreSlidesUpright) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const Scene scene = test::loneYcbScene(data, "YcbTomatoSoupCan");
  const SceneObject& can = scene.objects[0];
  PhysicsWorld world(scene);
  // The fingers (centres o = gap / 2 + r across the push) straddle the can of radius R: they meet it
  // sqrt((R + r)^2 - o^2) behind its axis, not at its front.
  const GripperSpec& g = scene.robot.gripper;
  const double R = collisionBounds(can).extent().x() / 2, r = g.finger_radius, o = g.finger_gap / 2 + r;
  const double depth = std::sqrt((R + r) * (R + r) - o * o) - r;
  // Low on the can: with friction 0.8 it would tip when pushed above ~R / 0.8 = 4 cm.
  const PushOutcome out = world.execute(pushThroughCentre(can, 1, depth, 0.3));
  const Moved m = moved(can, out, "soup can, through the centre");
  ASSERT_EQ(out.status, PushStatus::kOk) << out.detail;
  EXPECT_NEAR(m.distance, 0.10, 0.02);
  EXPECT_LT(m.tilt, 2.0 * kDeg);
}

TEST(YcbPhysics, CrackerBoxPushedOnItsBroadFaceReportsTipping) {
  TACTEX_REQUIRE_DATA_DIR(data);
  // Across its 6.2 cm thickness: low it slides, high it falls over. Whatever happens is reported,
  // and a box whose vertical axis ends up more than tip_angle_deg from vertical is kTipped.
  for (const double height : {0.4, 0.6}) {
    const Scene scene = test::loneYcbScene(data, "YcbCrackerBox");
    const SceneObject& box = scene.objects[0];
    PhysicsWorld world(scene);
    const int axis = shortAxis(box);
    const PushOutcome out = world.execute(pushThroughCentre(box, axis, faceDepth(box, axis), height));
    const std::string label = "cracker box, broad face at " + std::to_string(std::lround(100 * height)) + " % height";
    const Moved m = moved(box, out, label);
    const bool tipped = m.tilt > PhysicsSettings{}.tip_angle_deg * kDeg;
    EXPECT_EQ(out.status == PushStatus::kTipped, tipped) << toString(out.status) << ": " << out.detail;
  }
}

}  // namespace
}  // namespace tactex::sim
