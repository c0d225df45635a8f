#pragma once
// The two interfaces the rock-sampling cycle talks to (rock sampling issue, part II), like the
// table-top line's Sensor and Manipulator (robot_interfaces.hpp): a range sensor that captures the
// terrain as it stands now, and a clam-shell gripper that runs one grasp and says whether it holds
// something. The simulator implements both (sim/rock_site.hpp); a rover would implement them through
// an adapter. Neither gives ground truth.

#include <tactex/models/pose.hpp>
#include <tactex/models/range_image.hpp>
#include <tactex/models/terrain.hpp>

#include <string>

namespace tactex {

class RangeSource {
 public:
  virtual ~RangeSource() = default;
  /// The calibrated sensor model (positions of C and P, intrinsics): what selection knows of it.
  virtual RangeSensorGeometry geometry() const = 0;
  /// One capture of the terrain as it stands now.
  virtual RangeImage capture() = 0;
};

/// The gripper's geometry, what grasp planning needs to know of it.
struct ClamshellGripperSpec {
  double jaw_radius = 0.045;               // m, the hemispherical jaws' radius
  double open_angle = 1.5707963267948966;  // rad between the open jaws' rims
};

/// How a grasp went, as the gripper reports it.
struct GraspReport {
  enum Status {
    kHolding,  // something was lifted and is still held: it goes into the sample bin
    kEmpty,    // the jaws closed and came up with nothing (or lost it during the hold)
    kFailed,   // the gripper (or the simulation) failed
  };
  Status status = kFailed;
  std::string detail;
  double seconds = 0.0;       // of the gripper's motion (simulated or real time)
  double wall_seconds = 0.0;  // computing it (simulation)
};

const char* toString(GraspReport::Status status);

class RockGripper {
 public:
  virtual ~RockGripper() = default;
  virtual ClamshellGripperSpec gripper() const = 0;
  /// Places the open gripper at T_world_gripper (x = hinge axis, z up, origin the jaws' centre),
  /// closes, lifts and holds; a held rock is put into the sample bin (it leaves the terrain).
  /// Throws std::invalid_argument for a non-finite pose.
  virtual GraspReport grasp(const Isometry3& T_world_gripper) = 0;
};

}  // namespace tactex
