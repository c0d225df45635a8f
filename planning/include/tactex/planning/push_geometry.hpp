#pragma once
// Where and how to push (thesis Sec. 4.3): a planned motion split into a translational push
// (Sec. 4.3.2, Fig. 4.3-4.4) and a rotational one (Sec. 4.3.3, Fig. 4.5), as the physics issue's
// push actions (models/push_action.hpp), in the plane frame. The two fingers sit side by side
// across the push direction; the thesis plans with point fingers, here the translational push
// meets the outline with discs of the finger's radius (a can between point fingers 6.6 cm apart
// seemed touched at its equator, and was pushed 1.5 of 3.3 cm).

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
  bool one_finger_when_narrow = true;  // translational pushes of footprints narrower across the push
                                       // than the opening between the fingers (neither would meet
                                       // it) push with one finger on the push point; false: the
                                       // gripper straddles the point and passes the object by
  double touch_tolerance = 0.003; // m: both fingers touch when their first contacts differ by at most
                                  // this along the push
  double touch_overlap = 0.003;   // m: a translational push's finger meets the footprint only where it
                                  // overlaps it by this much across the push: a model's outline is
                                  // uncertain by a few mm, and a graze is no contact to rely on
  double end_margin = 0.015;      // m: rotational contacts keep this far from a hull segment's ends
                                  // (Sec. 4.3.3 step 4: the gripper slips off at corners)
  double descent_clearance = 0.004;  // m: a one-finger rotational push comes down this much further
                                     // off the face than touching it, and closes the gap first
  double hull_simplify = 0.002;   // m: the hull is simplified this much first (its raw segments are
                                  // the thinning grid's steps, too short to keep away from their ends)
  double min_translation = 0.005; // m: shorter planned translations give no translational push
  double min_rotation_deg = 2.0;  // deg: smaller planned turns give no rotational push
  double height = 0.02;           // m: push height above the support
  bool quasi_static_rotation = true;  // rotational pushes turn the gripper about the centre of rotation
                                      // that quasi-static pushing predicts for the contact (see
                                      // rotationalPush); false: about the geometric centre (the thesis)
  enum class Support { kRim, kArea };
  Support support = Support::kRim;    // where the support presses, for the friction radius: along the
                                      // footprint's outline (a rigid flat-bottomed object on a rigid
                                      // table bears on its rim; MuJoCo's boxes rest on their corners) or
                                      // evenly over its area (measured in push-test: the book turned
                                      // 29.7 of 30 deg with the rim, 22.9 with the area)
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
  bool one_finger = false;           // the footprint passes between the fingers: the gripper is set
                                     // aside (slide = +-(finger_gap / 2 + finger_radius)) so that one
                                     // finger runs along the ray through the centre
  std::array<Vec2, 2> finger_contacts{Vec2::Zero(), Vec2::Zero()};  // each finger's front (its centre
                                     // plus a radius along the push) when it first touches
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
  bool both_fingers = true;          // both fingers on the face; false: one (faces shorter than the
                                     // fingers' span, as on small boxes)
  Vec2 rotation_centre = Vec2::Zero();  // what the gripper's arc turns about
  double friction_radius = 0.0;      // m: mean distance of the supporting rim (or area) from the centre
  double lever = 0.0;                // m: distance of the push's line of force from the centre
};

/// Sec. 4.3.2: the push that moves the footprint by `displacement` (plane frame, m). When the
/// footprint would pass between the fingers (one_finger_when_narrow), `one_finger_side` picks the
/// finger that pushes: +1 the right one (on -across of the push, across = d turned +90 deg), -1
/// the left one; the caller tries the other when the gripper's path is blocked.
TranslationalPush translationalPush(const Footprint& footprint, const Vec2& displacement,
                                    const PushGeometrySettings& settings = {}, double one_finger_side = 1.0);

/// Sec. 4.3.3: the push that turns the footprint by `angle` (rad, counter-clockwise positive) about
/// its geometric centre. The thesis' fingers are points moved along the arc; a real gripper's two
/// fingers sit side by side across its push direction, so pushed along the tangent one of them
/// would land inside the object wherever the face is not perpendicular to the tangent. Here the
/// gripper faces the contact's face instead (both fingers on it: the contact keeps
/// max(end_margin, finger_gap / 2 + 2 finger_radius) from the segment's ends) and follows the arc,
/// turning with the face. Where no face is that long, one finger pushes (max(end_margin,
/// 2 finger_radius) from the ends) with the gripper turned a quarter, the other finger outside.
/// The thesis turns the gripper about the geometric centre and notes that the object then also
/// translates (Sec. 4.3.1). Pushed at one contact, an object on a uniformly rubbing support turns
/// about the centre of rotation of quasi-static pushing: with the ellipsoidal limit surface
/// (Lynch, Maekawa and Tanie 1992), at c^2 / d from the centre, across the line of force on the far
/// side, where d is the lever of the force and c the friction radius (the mean distance of the
/// supporting rim, or area, from the centre: PushGeometrySettings::support). With
/// quasi_static_rotation the arc turns about that point, so the object turns by the planned angle;
/// its centre then moves by |q - centre| 2 sin(angle / 2).
RotationalPush rotationalPush(const Footprint& footprint, double angle, const PushGeometrySettings& settings = {});

/// A rotational push (rotationalPush) kept near where the object stands and in the robot's reach.
/// Where its centre of rotation q would carry the footprint's centre farther than `max_shift` (m),
/// the turn is made smaller. Its centre then moves by shift = q + R(angle) (c - q) - c. A turn whose
/// c + shift_slack * shift leaves collision's reach (turns drag an object farther than the
/// quasi-static arc says) is replaced by the opposite turn when that one stays in; else `ok` is
/// false, saying why.
struct BoundedTurn {
  RotationalPush push;
  double angle = 0.0;        // rad: the turn made (smaller than asked, or of the other sign)
  Vec2 shift = Vec2::Zero();  // m: the footprint centre's predicted motion
};
BoundedTurn boundedRotationalPush(const Footprint& footprint, double angle, const PushGeometrySettings& settings,
                                  double max_shift, double shift_slack, const SceneCollision& collision);

/// Smallest FCL signed distance (m) of the two fingers (squares of side 2 finger_radius) to the
/// obstacles along the action's gripper path (gripperWaypoints, every 5 mm).
double gripperClearance(const PushAction& action, const PushGeometrySettings& settings, const SceneCollision& collision);

}  // namespace tactex::planning
