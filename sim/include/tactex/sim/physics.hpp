#pragma once
// Contact physics for pushing (thesis Sec. 2.1, 4.3, 5.1): MuJoCo plays the table, the objects and a
// force-limited two-finger gripper. MuJoCo stays inside physics_world.cpp and mjcf_builder.cpp.

#include <tactex/models/push_action.hpp>
#include <tactex/models/scene.hpp>

#include <memory>
#include <string>
#include <vector>

namespace tactex::sim {

struct PhysicsSettings {
  double timestep = 0.004;        // s
  double push_speed = 0.02;       // m/s along the push path (quasi-static)
  double transit_speed = 0.25;    // m/s for moves in the air
  double clearance = 0.08;        // m above the tallest object for moves in the air
  double approach_setback = 0.015;  // m behind the first contact where the fingers come down
  double position_gain = 2000.0;  // N/m of the x, y, z position actuators (x, y limited to max_push_force)
  double yaw_gain = 20.0;         // N m / rad
  double max_yaw_torque = 2.0;    // N m
  double gripper_mass = 0.5;      // kg
  double blocked_time = 0.25;     // s the actuators stay saturated before the push counts as blocked
  double settle_speed = 0.001;    // m/s: after a push, wait until every object is slower
  double max_settle_time = 3.0;   // s
  double tip_angle_deg = 20.0;    // deg of an object's vertical axis from its start: tipped
  double path_sample = 0.01;      // m between recorded gripper-path samples
  bool freeze_distant_objects = true;  // simulate only objects the push can reach (re-run when it
                                       // reaches a frozen one): the same result, several times faster

  std::string validate() const;  // "" when usable
};

/// How a push went. Ground truth: the poses of every scene object (scene order) before and after.
struct PushOutcome {
  PushStatus status = PushStatus::kOk;
  std::string detail;                          // e.g. which object tipped
  bool landed = false;                         // kBlocked on the way down: the fingers met something there
  std::vector<GripperWaypoint> gripper_path;  // where the gripper went while pushing
  std::vector<Isometry3> poses_before, poses_after;
  double simulated_seconds = 0.0;  // of the run that counts (the last, when a push is re-run)
  double wall_seconds = 0.0;       // all of it: building the models and any re-run
  long steps = 0;                  // of the run that counts
};

class PhysicsWorld {
 public:
  /// Builds the MuJoCo model from the scene (objects at their scene poses, the gripper parked beside
  /// the robot base, above the objects and out of the camera's view) and lets it settle.
  explicit PhysicsWorld(const Scene& scene, const PhysicsSettings& settings = {});
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  /// T_world_object of every scene object, scene order (static objects never move).
  std::vector<Isometry3> objectPoses() const;
  /// Gripper pose (x, y, yaw) and height z of the fingers' centre.
  GripperWaypoint gripperPose() const;
  double gripperHeight() const;

  /// Approaches from above, follows the action's waypoints at push_speed, lifts, retracts to the park
  /// position and waits for the objects to come to rest. Throws InputError when checkAction() rejects the action.
  PushOutcome execute(const PushAction& action);

  double time() const;            // simulated s
  const std::string& mjcf() const;  // the generated MuJoCo model

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tactex::sim
