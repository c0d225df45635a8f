#pragma once
// The two interfaces the exploration loop talks to (exploration issue): a sensor that captures
// frames of the current scene state, and a manipulator that executes a push and reports how it
// went. The simulator implements both (sim/simulated_robot.hpp), a capture replays a sensor (and
// the statuses of its recorded pushes), a real robot would implement them through an adapter.
// Neither gives ground truth: what the loop sees is what a real camera and arm would report.

#include <tactex/models/camera.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/push_action.hpp>
#include <tactex/models/rgbd_frame.hpp>
#include <tactex/models/scene.hpp>

#include <string>
#include <vector>

namespace tactex {

class Sensor {
 public:
  virtual ~Sensor() = default;
  /// Intrinsics and the calibrated T_world_camera (the robot's calibration, not ground truth).
  virtual PinholeCamera camera() const = 0;
  /// `count` static frames of the scene as it stands now. A simulator may also fill the frames'
  /// ground-truth fields (instance mask, noise-free depth): they are recorded into captures for
  /// scoring, and cleared before perception sees the frames.
  virtual std::vector<RgbdFrame> sense(int count) = 0;
};

/// Ground truth of a simulated run, recorded into the run's capture for scoring only: the loop
/// never decides anything from it.
class GroundTruth {
 public:
  virtual ~GroundTruth() = default;
  /// Id, instance mask value and symmetry of every object (scene order).
  virtual const std::vector<SceneObject>& objects() const = 0;
  /// T_world_object of every object now (scene order).
  virtual std::vector<Isometry3> objectPoses() const = 0;
};

/// How an executed push went, as the arm reports it.
struct ExecutionReport {
  PushStatus status = PushStatus::kOk;   // kBlocked: the fingers stalled; kTouchedStatic: a fixed
                                         // obstacle was felt; kTipped / kOffTable where the arm can tell
  std::string detail;
  bool landed = false;                   // kBlocked coming down: something stands where the fingers
                                         // were to come down (the arm felt it before the push began)
  std::vector<GripperWaypoint> gripper_path;  // where the gripper went
  double seconds = 0.0;                  // of the arm's motion (simulated or real time)
};

/// Thrown by a manipulator that cannot give the outcome of the push it is asked for and cannot go on
/// (a replay asked for a push it did not record). The run ends with this error; a refused push
/// (InputError from execute) only skips that push.
class CannotContinue : public InputError {
 public:
  using InputError::InputError;
};

class Manipulator {
 public:
  virtual ~Manipulator() = default;
  /// Base, reach and gripper of the arm (world frame), what planning needs to know of it.
  virtual RobotSpec robot() const = 0;
  /// Executes the push (world frame). Throws InputError when the action cannot be run at all
  /// (checkAction) and std::runtime_error when the arm (or simulation) fails.
  virtual ExecutionReport execute(const PushAction& action) = 0;
};

}  // namespace tactex
