#pragma once
// The MuJoCo model (MJCF text) of a scene: table, objects, and the force-limited gripper.

#include <tactex/models/scene.hpp>
#include <tactex/sim/physics.hpp>

#include <string>

namespace tactex::sim::mjcf {

// Names in the generated model.
inline std::string objectBody(size_t i) { return "object_" + std::to_string(i); }
inline std::string objectGeomPrefix(size_t i) { return "object_" + std::to_string(i) + "_piece_"; }
inline const char* kGripperBody = "gripper";
inline const char* kFingers[2] = {"finger_left", "finger_right"};
inline const char* kGripperJoints[4] = {"gripper_x", "gripper_y", "gripper_z", "gripper_yaw"};

/// Where the gripper waits between pushes (finger centres, m): within reach of the robot base, above
/// every object, and outside the camera's view, so that the sensor sees the scene unobstructed.
Eigen::Vector3d parkPosition(const Scene& scene, const PhysicsSettings& settings);

std::string buildMjcf(const Scene& scene, const PhysicsSettings& settings);

}  // namespace tactex::sim::mjcf
