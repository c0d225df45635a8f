#pragma once
// Push actions: what the robot does between two scene states (thesis Sec. 4.3). An action is turned
// into gripper waypoints (x, y, yaw) in the world; the physics executes them and reports how it went.
// Format (actions files and a capture's `actions` list): notebooks_docs/actions-format.md.

#include <tactex/models/pose.hpp>
#include <tactex/models/scene.hpp>

#include <optional>
#include <string>
#include <vector>

namespace tactex {

/// Gripper pose in the world: the midpoint between the two fingers, yaw of the push direction
/// (the fingers sit side by side across it, `finger_gap` apart).
struct GripperWaypoint {
  double x = 0.0;    // m
  double y = 0.0;    // m
  double yaw = 0.0;  // rad
};

enum class PushStatus { kOk, kBlocked, kTipped, kOffTable, kTouchedStatic };
const char* toString(PushStatus status);  // "ok", "blocked", "tipped", "off_table", "touched_static"
/// The status toString names `name`, or nullopt.
std::optional<PushStatus> parsePushStatus(const std::string& name);

struct PushAction {
  enum class Type { kTranslate, kRotate, kWaypoints } type = Type::kTranslate;
  Eigen::Vector2d contact{0.0, 0.0};    // translate, rotate: m, world xy where the fingers meet the object
  Eigen::Vector2d direction{1.0, 0.0};  // translate: push direction (normalised on read)
  double distance = 0.10;               // translate: m
  Eigen::Vector2d center{0.0, 0.0};     // rotate: m, centre of the arc
  double angle = 0.0;                   // rotate: rad, counter-clockwise positive (file: angle_deg)
  std::vector<GripperWaypoint> waypoints;  // waypoints: given directly
  double height = 0.02;                 // m above the table top at which the fingers push
  std::string target;                   // optional: the object the planner meant to move

  // Filled in after execution.
  bool executed = false;
  PushStatus status = PushStatus::kOk;
  bool landed = false;                  // kBlocked coming down: the fingers met something where they came down
  std::vector<GripperWaypoint> gripper_path;  // where the gripper actually went
};

const char* toString(PushAction::Type type);  // "translate", "rotate", "waypoints"
/// The type toString names `name`, or nullopt.
std::optional<PushAction::Type> parsePushType(const std::string& name);

/// The gripper path of an action, `step` m (or the equivalent arc length) apart, from the pose where
/// the fingers touch the contact point (set back by `finger_radius` against the push direction) to
/// the end of the push.
/// translate: a straight line of length `distance` at yaw atan2(direction). rotate: an arc about
/// `center` through `contact`, sweeping `angle` past the contact (plus the set-back), yaw along the
/// tangent. waypoints: the given ones, densified (yaw interpolated the short way round). The last
/// point is the exact end. Throws std::invalid_argument when step <= 0, finger_radius < 0 or the
/// geometry is degenerate (zero direction or radius, no waypoints): run checkAction first.
std::vector<GripperWaypoint> gripperWaypoints(const PushAction& action, double finger_radius, double step = 0.005);

/// "" when the action can run in `scene`, else the problem: unknown target id, contact or centre off
/// the table, non-positive distance, zero direction, zero angle, fewer than 2 waypoints, height
/// outside (0, 0.5] m, waypoints off the table. Also: distance > 1 m, |angle| > 180 deg, rotate
/// radius |contact - center| < 1 cm, non-finite numbers. The table is scene.table.size centred at
/// the origin.
std::string checkAction(const PushAction& action, const Scene& scene);

}  // namespace tactex
