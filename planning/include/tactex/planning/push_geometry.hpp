#pragma once
// Where and how to push (thesis Sec. 4.3): a planned motion split into a translational push
// (Sec. 4.3.2, Fig. 4.3-4.4) and a rotational one (Sec. 4.3.3, Fig. 4.5), as the physics issue's
// push actions (models/push_action.hpp), in the plane frame. The two fingers are points in the
// planning (as in the thesis), side by side across the push direction.

#include <tactex/models/push_action.hpp>
#include <tactex/planning/collision.hpp>

#include <array>
#include <string>

namespace tactex::planning {

struct PushGeometrySettings {
  double finger_radius = 0.008;   // m (robot.gripper.finger_radius)
  double finger_gap = 0.05;       // m between the fingers (robot.gripper.finger_gap): finger centres
                                  // sit finger_gap / 2 + finger_radius either side of the gripper's
  double max_slide = 0.02;        // m: the push point moves along the border at most this far to where
                                  // both fingers touch (Sec. 4.3.2 step 4); else it stays
  double touch_tolerance = 0.003; // m: both fingers touch when their first contacts differ by at most
                                  // this along the push
  double end_margin = 0.015;      // m: rotational contacts keep this far from a hull segment's ends
                                  // (Sec. 4.3.3 step 4: the gripper slips off at corners)
  double hull_simplify = 0.002;   // m: the hull is simplified this much first (its raw segments are
                                  // the thinning grid's steps, too short to keep away from their ends)
  double min_translation = 0.005; // m: shorter planned translations give no translational push
  double min_rotation_deg = 2.0;  // deg: smaller planned turns give no rotational push
  double height = 0.02;           // m: push height above the support
  std::string validate() const;   // "" when usable
};

struct TranslationalPush {
  bool ok = false;
  std::string why;                   // when not ok
  PushAction action;                 // translate: contact (midpoint of the fingers at first touch),
                                     // direction, distance
  Vec2 ray_point = Vec2::Zero();     // the farthest border point on the ray from the centre against the push
  double slide = 0.0;                // m, how far across the push the point was moved
  bool both_fingers = false;         // both fingers touch within touch_tolerance
  std::array<Vec2, 2> finger_contacts{Vec2::Zero(), Vec2::Zero()};  // where each finger first touches
};

struct RotationalPush {
  bool ok = false;
  std::string why;
  PushAction action;                 // waypoints: the gripper squarely against the contact's face (both
                                     // fingers on it, pushing along -n), carried on the arc about the
                                     // centre and turning with the object; contact, center and angle
                                     // are filled in too, for the record
  double normal_dot = 0.0;           // n . arc tangent at the contact (-1: the arc runs straight into the face)
  double end_distance = 0.0;         // m from the contact to its segment's nearer end
};

/// Sec. 4.3.2: the push that moves the footprint by `displacement` (plane frame, m).
TranslationalPush translationalPush(const Footprint& footprint, const Vec2& displacement,
                                    const PushGeometrySettings& settings = {});

/// Sec. 4.3.3: the push that turns the footprint by `angle` (rad, counter-clockwise positive) about
/// its geometric centre. The thesis' fingers are points moved along the arc; a real gripper's two
/// fingers sit side by side across its push direction, so pushed along the tangent one of them
/// would land inside the object wherever the face is not perpendicular to the tangent. Here the
/// gripper faces the contact's face instead (both fingers on it: the contact keeps
/// max(end_margin, finger_gap / 2 + 2 finger_radius) from the segment's ends) and follows the arc,
/// turning with the face.
RotationalPush rotationalPush(const Footprint& footprint, double angle, const PushGeometrySettings& settings = {});

/// Smallest FCL signed distance (m) of the two fingers (squares of side 2 finger_radius) to the
/// obstacles along the action's gripper path (gripperWaypoints, every 5 mm).
double gripperClearance(const PushAction& action, const PushGeometrySettings& settings, const SceneCollision& collision);

}  // namespace tactex::planning
