#pragma once
// A capture played back through the exploration loop's interfaces (exploration issue): sense()
// returns the recorded frames of one state after another, execute() the recorded push's status.
// A loop run with the same configuration makes the same decisions as the run that recorded the
// capture, so a replay reproduces its models without a simulator; a push that differs from the
// recorded one is refused (a replay cannot show what another push would have done).

#include <tactex/models/capture.hpp>
#include <tactex/models/robot_interfaces.hpp>

#include <optional>

namespace tactex {

class CaptureReplay final : public Sensor, public Manipulator {
 public:
  /// `robot`: the arm's base, reach and gripper (a capture does not record them).
  CaptureReplay(Capture capture, const RobotSpec& robot);

  PinholeCamera camera() const override { return capture_.camera(); }
  /// The frames of the next recorded state. InputError when the capture has no more states or
  /// fewer frames of it than `count`.
  std::vector<RgbdFrame> sense(int count) override;

  RobotSpec robot() const override { return robot_; }
  /// The recorded push after the state last sensed: its status and gripper path. CannotContinue
  /// when none was recorded there or it differs from `action` (type, contact by more than 1 mm).
  ExecutionReport execute(const PushAction& action) override;

  int statesSensed() const { return next_state_; }

 private:
  Capture capture_;
  RobotSpec robot_;
  int next_state_ = 0;
};

/// Depth as a capture stores it: each value rounded to a multiple of `depth_scale` (the float the
/// reader computes), 0 (no measurement) where it does not fit 16 bits. A live run quantises its
/// frames like this so that its replay sees exactly the same numbers.
void quantizeDepth(RgbdFrame& frame, double depth_scale);

}  // namespace tactex
