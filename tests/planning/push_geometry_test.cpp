// Push geometry (thesis Sec. 4.3) on rectangles and an L, against their known faces and corners.

#include "problems.hpp"

#include <tactex/planning/push_geometry.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace tactex::planning {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(TranslationalPush, ARectangleIsPushedAtTheMiddleOfTheOppositeEdgeWithBothFingers) {
  const double theta = 25.0 * kDeg;
  const Vec2 centre(0.1, -0.05);
  const Footprint f = computeFootprint(test::rectanglePoints(centre, 0.10, 0.06, theta));
  ASSERT_EQ(f.status, FootprintStatus::kOk);
  const Vec2 along(std::cos(theta), std::sin(theta)), across(-std::sin(theta), std::cos(theta));
  for (const Vec2& d : {along, Vec2(-along), across, Vec2(-across)}) {
    const TranslationalPush p = translationalPush(f, 0.04 * d);
    ASSERT_TRUE(p.ok) << p.why;
    // The opposite edge's middle: half the extent along -d from the centre (the footprint lies up to
    // 2 mm inside the true outline).
    const double half = std::abs(d.dot(along)) > 0.5 ? 0.05 : 0.03;
    EXPECT_NEAR((p.action.contact - (centre - half * d)).norm(), 0.0, 0.003) << d.transpose();
    // The fingers (discs of 8 mm radius, centres 2 (2.5 + 0.8) = 6.6 cm apart) both touch the 10 cm
    // faces, and the 6 cm ends at their corners.
    EXPECT_TRUE(p.both_fingers);
    EXPECT_NEAR(p.slide, 0.0, 1e-12);
    EXPECT_NEAR((p.action.direction - d).norm(), 0.0, 1e-12);  // fingers orthogonal to the push
    EXPECT_NEAR(p.action.distance, 0.04, 1e-12);
    if (p.both_fingers) {
      EXPECT_NEAR((p.finger_contacts[0] - p.finger_contacts[1]).dot(d), 0.0, 0.003);
    }
  }
  EXPECT_FALSE(translationalPush(f, {0.001, 0.0}).ok);  // below min_translation
}

TEST(TranslationalPush, TheContactSlidesToWhereBothFingersTouch) {
  // An L (16 x 16 cm, a 10 x 10 cm corner cut away) pushed along +y: the ray from the centre meets
  // the bottom edge, whose left part (x < 6 cm) is where the L's leg stands; within the slide
  // bound both fingers (5 cm apart plus 8 mm radii) find the flat bottom.
  const std::vector<Vec2> points = test::fillPolygon({{0, 0}, {0.16, 0}, {0.16, 0.06}, {0.06, 0.06}, {0.06, 0.16}, {0, 0.16}});
  const Footprint f = computeFootprint(points);
  ASSERT_EQ(f.status, FootprintStatus::kOk);
  const TranslationalPush p = translationalPush(f, {0.0, 0.05});
  ASSERT_TRUE(p.ok) << p.why;
  EXPECT_TRUE(p.both_fingers);
  EXPECT_NEAR(p.action.contact.y(), 0.0, 0.003);  // on the bottom edge
  EXPECT_LE(std::abs(p.slide), PushGeometrySettings{}.max_slide + 1e-12);
}

TEST(TranslationalPush, AFootprintNarrowerThanTheOpeningIsPushedByOneFingerOnTheRay) {
  // A 9 x 3 cm box (the YCB gelatin box stood on end is 7.3 x 2.8) pushed along its length: the
  // fingers' inner edges are 5 cm apart, so straddling the push point neither would meet it.
  const double theta = -35.0 * kDeg;
  const Vec2 centre(0.05, 0.02);
  const Footprint f = computeFootprint(test::rectanglePoints(centre, 0.09, 0.03, theta));
  ASSERT_EQ(f.status, FootprintStatus::kOk);
  const Vec2 d(std::cos(theta), std::sin(theta)), across(-d.y(), d.x());
  const PushGeometrySettings settings;
  const double w = 0.5 * settings.finger_gap + settings.finger_radius;
  for (const double side : {1.0, -1.0}) {
    const TranslationalPush p = translationalPush(f, 0.03 * d, settings, side);
    ASSERT_TRUE(p.ok) << p.why;
    EXPECT_TRUE(p.one_finger);
    EXPECT_FALSE(p.both_fingers);
    EXPECT_NEAR(p.slide, side * w, 1e-12);  // +1: the right finger (at -across) runs on the ray
    // The pushing finger's front meets the near end's middle (4.5 cm behind the centre, the
    // footprint up to 2 mm inside the outline); the other finger is 2 w = 6.6 cm beside it.
    const Vec2& pushing = p.finger_contacts[side > 0.0 ? 1 : 0];
    EXPECT_NEAR((pushing - (centre - 0.045 * d)).norm(), 0.0, 0.003) << side;
    // The gripper's midpoint (the action's contact) is w beside the ray from the footprint's centre.
    EXPECT_NEAR((p.action.contact - f.centre).dot(across), side * w, 1e-9);
    // Its path from the first touch carries the pushing finger through the centre.
    const std::vector<GripperWaypoint> path = gripperWaypoints(p.action, settings.finger_radius);
    const Vec2 start(path.front().x, path.front().y), end(path.back().x, path.back().y);
    const Vec2 finger_start = start - side * w * across, finger_end = end - side * w * across;
    EXPECT_NEAR((finger_start - f.centre).dot(across), 0.0, 1e-9);
    EXPECT_NEAR((finger_end - finger_start).norm(), 0.03, 1e-9);
  }
  // Turned off, the gripper straddles the push point as the thesis' gripper does, and both fingers
  // pass the box by.
  PushGeometrySettings straddle = settings;
  straddle.one_finger_when_narrow = false;
  const TranslationalPush p = translationalPush(f, 0.03 * d, straddle);
  ASSERT_TRUE(p.ok);
  EXPECT_FALSE(p.one_finger);
  EXPECT_NEAR((p.action.contact - f.centre).dot(across), 0.0, 1e-9);
  // A hair wider than the opening (5.2 cm for 5): the fingers' sides would graze its corners by
  // less than touch_overlap, so one finger pushes on the ray. Counting any graze, the gripper
  // straddles the push point and relies on a corner (here it grazes one of them).
  const Footprint flush = computeFootprint(test::rectanglePoints(centre, 0.09, 0.052, theta));
  EXPECT_TRUE(translationalPush(flush, 0.03 * d, settings).one_finger);
  PushGeometrySettings graze = settings;
  graze.touch_overlap = 0.0;
  const TranslationalPush p_graze = translationalPush(flush, 0.03 * d, graze);
  EXPECT_FALSE(p_graze.one_finger);
  EXPECT_NEAR((p_graze.action.contact - flush.centre).dot(across), 0.0, 1e-9);
  // A wide face keeps both fingers (the 10 x 6 cm rectangle above, across its 10 cm face).
  const Footprint wide = computeFootprint(test::rectanglePoints(centre, 0.10, 0.06, theta));
  EXPECT_FALSE(translationalPush(wide, 0.03 * across, settings).one_finger);
}

TEST(RotationalPush, ContactsAvoidCornersAndFaceAgainstTheTurn) {
  const Footprint f = computeFootprint(test::rectanglePoints({0.0, 0.0}, 0.12, 0.06));
  ASSERT_EQ(f.status, FootprintStatus::kOk);
  const PushGeometrySettings s;
  for (const double angle : {30.0 * kDeg, -30.0 * kDeg}) {
    const RotationalPush p = rotationalPush(f, angle, s);
    ASSERT_TRUE(p.ok) << p.why;
    EXPECT_GE(p.end_distance, s.end_margin - 1e-9);
    EXPECT_LT(p.normal_dot, -0.5);  // pushing mostly into the face
    // On a long edge (|y| = 3 cm), near one end but not at the corner (|x| <= 6 cm - margin).
    EXPECT_NEAR(std::abs(p.action.contact.y()), 0.03, 0.003);
    EXPECT_LE(std::abs(p.action.contact.x()), 0.06 - (0.5 * s.finger_gap + 2 * s.finger_radius) + 0.003);
    // The tangent of a counter-clockwise turn at the contact points into the object (n . t < 0).
    const Vec2 r = p.action.contact - f.centre;
    const Vec2 tangent = (angle > 0 ? 1.0 : -1.0) * Vec2(-r.y(), r.x()).normalized();
    EXPECT_LT(tangent.dot(p.action.contact.y() > 0 ? Vec2(0, 1) : Vec2(0, -1)), 0.0);
    EXPECT_NEAR((p.action.center - f.centre).norm(), 0.0, 1e-12);
    EXPECT_EQ(p.action.angle, angle);
    // Both fingers on the face: the contact keeps half the finger span plus a radius from the corners.
    EXPECT_GE(p.end_distance, 0.5 * s.finger_gap + 2 * s.finger_radius - 1e-9);
    // The gripper faces the face (yaw along -n) and turns with the object along the arc.
    ASSERT_EQ(p.action.type, PushAction::Type::kWaypoints);
    ASSERT_GE(p.action.waypoints.size(), 3u);
    const GripperWaypoint& first = p.action.waypoints.front();
    const GripperWaypoint& last = p.action.waypoints.back();
    const Vec2 n = p.action.contact.y() > 0 ? Vec2(0, 1) : Vec2(0, -1);
    EXPECT_NEAR(std::cos(first.yaw) * -n.x() + std::sin(first.yaw) * -n.y(), 1.0, 1e-9);
    EXPECT_NEAR(std::remainder(last.yaw - first.yaw - angle, 2 * M_PI), 0.0, 1e-9);
    const Vec2 q = p.rotation_centre;
    const double r0 = std::hypot(first.x - q.x(), first.y - q.y());
    EXPECT_NEAR(std::hypot(last.x - q.x(), last.y - q.y()), r0, 1e-9);
    // The quasi-static centre of rotation lies across the line of force from the contact, at
    // rho^2 / d from the centre; the friction radius of a 12 x 6 cm rectangle's rim is 5.0 cm
    // (mean of |r| over its outline), of its area 3.5 cm.
    EXPECT_NEAR(p.friction_radius, 0.0504, 0.003);
    PushGeometrySettings area = s;
    area.support = PushGeometrySettings::Support::kArea;
    EXPECT_NEAR(rotationalPush(f, angle, area).friction_radius, 0.035, 0.003);
    EXPECT_NEAR((q - f.centre).norm(), p.friction_radius * p.friction_radius / p.lever, 1e-9);
    const Vec2 force(std::cos(first.yaw), std::sin(first.yaw));
    const double contact_side = (p.action.contact - f.centre).x() * force.y() - (p.action.contact - f.centre).y() * force.x();
    const double centre_side = (q - f.centre).x() * force.y() - (q - f.centre).y() * force.x();
    EXPECT_LT(contact_side * centre_side, 0.0);  // on the other side of the centre
  }
  // Near-circular footprints and tiny turns are no rotational push.
  std::vector<Vec2> round;
  for (double x = -0.04; x <= 0.04; x += 0.0025)
    for (double y = -0.04; y <= 0.04; y += 0.0025)
      if (std::hypot(x, y) <= 0.04) round.emplace_back(x, y);
  const Footprint can = computeFootprint(round);
  ASSERT_TRUE(can.near_circular);
  EXPECT_FALSE(rotationalPush(can, 30.0 * kDeg).ok);
  EXPECT_FALSE(rotationalPush(f, 1.0 * kDeg).ok);
}

TEST(RotationalPush, OneFingerComesDownClearOfTheFaceAndClosesTheGapFirst) {
  // A 6 x 4 cm box: no face holds both fingers (half their span plus a radius from each end needs
  // 2 (2.5 + 1.6) = 8.2 cm), so one finger turns it, the gripper turned a quarter along the face.
  const Footprint f = computeFootprint(test::rectanglePoints({0.0, 0.0}, 0.06, 0.04));
  ASSERT_EQ(f.status, FootprintStatus::kOk);
  const PushGeometrySettings s;
  const double w = 0.5 * s.finger_gap + s.finger_radius;
  for (const double angle : {25.0 * kDeg, -25.0 * kDeg}) {
    const RotationalPush p = rotationalPush(f, angle, s);
    ASSERT_TRUE(p.ok) << p.why;
    ASSERT_FALSE(p.both_fingers);
    ASSERT_GE(p.action.waypoints.size(), 4u);
    // The face's outward normal at the contact (an axis of the box).
    const Vec2 c = p.action.contact;
    const Vec2 n = std::abs(std::abs(c.x()) - 0.03) < std::abs(std::abs(c.y()) - 0.02) ? Vec2(c.x() > 0 ? 1 : -1, 0)
                                                                                         : Vec2(0, c.y() > 0 ? 1 : -1);
    // The pushing finger is the one nearer the face (the other is held 2 w further out along n).
    const auto pushingFinger = [&](const GripperWaypoint& g) {
      const Vec2 across(-std::sin(g.yaw), std::cos(g.yaw));
      const Vec2 a = Vec2(g.x, g.y) + w * across, b = Vec2(g.x, g.y) - w * across;
      return (a - c).dot(n) < (b - c).dot(n) ? a : b;
    };
    const GripperWaypoint& descent = p.action.waypoints[0];
    const GripperWaypoint& touch = p.action.waypoints[1];
    // It comes down descent_clearance beyond touching the face, then moves straight in, keeping
    // its yaw, to a radius off the face, where the arc begins.
    EXPECT_NEAR((pushingFinger(descent) - c).dot(n), s.finger_radius + s.descent_clearance, 1e-9);
    EXPECT_NEAR((pushingFinger(touch) - c).dot(n), s.finger_radius, 1e-9);
    EXPECT_NEAR((pushingFinger(touch) - c - s.finger_radius * n).norm(), 0.0, 1e-9);
    EXPECT_NEAR(std::remainder(descent.yaw - touch.yaw, 2 * M_PI), 0.0, 1e-12);
    // The arc from there turns the gripper by the angle about the rotation centre.
    const GripperWaypoint& last = p.action.waypoints.back();
    EXPECT_NEAR(std::remainder(last.yaw - touch.yaw - angle, 2 * M_PI), 0.0, 1e-9);
    const Vec2 q = p.rotation_centre;
    EXPECT_NEAR(std::hypot(last.x - q.x(), last.y - q.y()), std::hypot(touch.x - q.x(), touch.y - q.y()), 1e-9);
  }
  // Without the clearance the path starts at the touch.
  PushGeometrySettings bare = s;
  bare.descent_clearance = 0.0;
  const RotationalPush p = rotationalPush(f, 25.0 * kDeg, bare);
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.action.waypoints.size() + 1, rotationalPush(f, 25.0 * kDeg, s).action.waypoints.size());
}

TEST(PushGeometry, TheGripperPathIsCheckedAgainstObstacles) {
  PlanningProblem p = test::emptyTable({0.0, 0.05});
  const TranslationalPush push = translationalPush(p.object, {0.05, 0.0});
  ASSERT_TRUE(push.ok);
  EXPECT_GT(gripperClearance(push.action, {}, SceneCollision(p)), 0.1);
  // A post just behind the push point: the fingers come down on it.
  p.obstacle_points = {push.action.contact - Vec2(0.015, 0.0) + Vec2(0.0, 0.033)};
  EXPECT_LT(gripperClearance(push.action, {}, SceneCollision(p)), 0.0);
}

TEST(PushGeometry, ABoundedTurnStaysNearAndInTheRobotsReach) {
  // The default table's reach: 0.25-0.85 m around (0, -0.55). A 30 deg turn of the 10 x 6 cm box
  // drags its centre 5 cm (the max_shift it is cut to, about 13 deg); checked 1.5 times over.
  const Vec2 base(0.0, -0.55);
  const auto endRadius = [&](const Footprint& f, const BoundedTurn& t) { return (f.centre + 1.5 * t.shift - base).norm(); };
  {  // near the middle: the turn asked for, made smaller
    const PlanningProblem p = test::emptyTable({0.0, 0.20});
    const BoundedTurn t = boundedRotationalPush(p.object, 30.0 * kDeg, {}, 0.05, 1.5, SceneCollision(p));
    ASSERT_TRUE(t.push.ok) << t.push.why;
    EXPECT_GT(t.angle, 10.0 * kDeg);
    EXPECT_LT(t.angle, 30.0 * kDeg);
    EXPECT_NEAR(t.shift.norm(), 0.05, 1e-6);
    EXPECT_LE(endRadius(p.object, t), 0.85);
  }
  {  // near the far edge of the reach: +30 deg would carry it out, so it turns the other way
    const PlanningProblem p = test::emptyTable({0.0, 0.24});
    PlanningProblem unbounded = p;
    unbounded.reach.max = 10.0;
    const BoundedTurn asked = boundedRotationalPush(p.object, 30.0 * kDeg, {}, 0.05, 1.5, SceneCollision(unbounded));
    ASSERT_TRUE(asked.push.ok) << asked.push.why;
    EXPECT_GT(asked.angle, 0.0);
    EXPECT_GT(endRadius(p.object, asked), 0.85) << "the turn asked for would leave the reach";
    const BoundedTurn t = boundedRotationalPush(p.object, 30.0 * kDeg, {}, 0.05, 1.5, SceneCollision(p));
    ASSERT_TRUE(t.push.ok) << t.push.why;
    EXPECT_LT(t.angle, 0.0);
    EXPECT_LE(endRadius(p.object, t), 0.85);
    EXPECT_FALSE(boundedRotationalPush(p.object, 30.0 * kDeg, {}, 0.05, 100.0, SceneCollision(p)).push.ok)
        << "taken 100 times over, neither turn stays in";
  }
  {  // where the shift is along the reach's edge both ways: no turn
    const PlanningProblem p = test::emptyTable({0.58, 0.05});
    const BoundedTurn t = boundedRotationalPush(p.object, 30.0 * kDeg, {}, 0.05, 1.5, SceneCollision(p));
    EXPECT_FALSE(t.push.ok);
    EXPECT_NE(t.push.why.find("reach"), std::string::npos) << t.push.why;
  }
  const PlanningProblem p = test::emptyTable();
  EXPECT_THROW(boundedRotationalPush(p.object, 0.5, {}, 0.0, 1.5, SceneCollision(p)), std::invalid_argument);
  EXPECT_THROW(boundedRotationalPush(p.object, 0.5, {}, 0.05, 0.5, SceneCollision(p)), std::invalid_argument);
}

}  // namespace
}  // namespace tactex::planning
