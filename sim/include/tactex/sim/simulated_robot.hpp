#pragma once
// The simulated world behind the exploration loop's two interfaces: the Embree RGB-D sensor sees
// the scene where MuJoCo's physics has put it, and pushes run in MuJoCo. Ground truth (object
// poses, instance masks in the frames) is available for recording and scoring only.

#include <tactex/models/robot_interfaces.hpp>
#include <tactex/sim/physics.hpp>
#include <tactex/sim/rgbd_sensor.hpp>

#include <memory>

namespace tactex::sim {

struct SimulatedRobotSettings {
  RgbdSensorSettings sensor;
  PhysicsSettings physics;
  double frame_period = 1.0 / 30.0;  // s between frames
  double max_object_jump = 0.5;      // m: a push that moves an object farther is a simulation failure
  double min_timestep = 0.001;       // s: a diverged push is run again with half the step, down to this
  std::string validate() const;
};

class SimulatedRobot final : public Sensor, public Manipulator, public GroundTruth {
 public:
  /// Builds the sensor and the physics (objects settle on the table first).
  SimulatedRobot(const Scene& scene, const SimulatedRobotSettings& settings = {});
  ~SimulatedRobot() override;

  PinholeCamera camera() const override { return scene_.camera; }
  /// Renders `count` frames (each with the next frame index: temporal noise differs, the seed's
  /// static noise does not), instance masks included.
  std::vector<RgbdFrame> sense(int count) override;

  RobotSpec robot() const override { return scene_.robot; }
  /// Runs the push in MuJoCo. When MuJoCo diverges (or flings an object), the push is run again
  /// from the same poses with half the time step (down to min_timestep; the detail says so); when
  /// that fails too, the world is rebuilt with every object where it stood before the push and
  /// std::runtime_error is thrown.
  ExecutionReport execute(const PushAction& action) override;

  const std::vector<SceneObject>& objects() const override { return scene_.objects; }
  std::vector<Isometry3> objectPoses() const override;

  const Scene& scene() const { return scene_; }
  double simulatedSeconds() const { return simulated_seconds_; }
  double physicsWallSeconds() const { return physics_seconds_; }
  double renderingWallSeconds() const { return rendering_seconds_; }
  int reruns() const { return reruns_; }  // pushes simulated again with a smaller step

 private:
  Scene scene_;
  SimulatedRobotSettings settings_;
  RgbdSensor sensor_;
  std::unique_ptr<PhysicsWorld> physics_;
  std::uint64_t frame_index_ = 0;
  int reruns_ = 0;
  double simulated_seconds_ = 0.0, physics_seconds_ = 0.0, rendering_seconds_ = 0.0;
};

}  // namespace tactex::sim
