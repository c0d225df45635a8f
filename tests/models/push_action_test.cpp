// Push actions (thesis Sec. 4.3): gripper waypoints against closed forms, checkAction against the
// default scene, actions files (good, bad, fixtures) and the round trip through a capture.

#include <tactex/models/action_io.hpp>
#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/push_action.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace tactex {
namespace {

using test::inputError;
using test::writeText;
using test::yamlFiles;

constexpr double kPi = 3.14159265358979323846;
constexpr double kFinger = 0.008;  // m, the default scene's finger radius
constexpr double kStep = 0.005;    // m

double deg(double degrees) { return degrees * kPi / 180.0; }
double wrap(double a) { return std::remainder(a, 2 * kPi); }
double gap(const GripperWaypoint& a, const GripperWaypoint& b) { return std::hypot(b.x - a.x, b.y - a.y); }

PushAction translate(Vec2 contact, Vec2 direction, double distance) {
  PushAction a;
  a.type = PushAction::Type::kTranslate;
  a.contact = contact;
  a.direction = direction;
  a.distance = distance;
  return a;
}

PushAction rotate(Vec2 center, Vec2 contact, double angle) {
  PushAction a;
  a.type = PushAction::Type::kRotate;
  a.center = center;
  a.contact = contact;
  a.angle = angle;
  return a;
}

PushAction waypoints(std::vector<GripperWaypoint> poses) {
  PushAction a;
  a.type = PushAction::Type::kWaypoints;
  a.waypoints = std::move(poses);
  return a;
}

void expectSamePoses(const std::vector<GripperWaypoint>& a, const std::vector<GripperWaypoint>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_DOUBLE_EQ(a[i].x, b[i].x) << i;
    EXPECT_DOUBLE_EQ(a[i].y, b[i].y) << i;
    EXPECT_DOUBLE_EQ(a[i].yaw, b[i].yaw) << i;
  }
}

void expectSameAction(const PushAction& a, const PushAction& b) {
  EXPECT_EQ(a.type, b.type);
  EXPECT_EQ(a.contact, b.contact);
  EXPECT_NEAR((a.direction - b.direction).norm(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(a.distance, b.distance);
  EXPECT_EQ(a.center, b.center);
  EXPECT_NEAR(a.angle, b.angle, 1e-14);  // through degrees
  expectSamePoses(a.waypoints, b.waypoints);
  EXPECT_DOUBLE_EQ(a.height, b.height);
  EXPECT_EQ(a.target, b.target);
  EXPECT_EQ(a.executed, b.executed);
  EXPECT_EQ(a.status, b.status);
  expectSamePoses(a.gripper_path, b.gripper_path);
}

// ---- Names --------------------------------------------------------------------------------------

TEST(PushActionNames, StatusAndTypeNamesRoundTrip) {
  for (PushStatus s : {PushStatus::kOk, PushStatus::kBlocked, PushStatus::kTipped, PushStatus::kOffTable,
                       PushStatus::kTouchedStatic})
    EXPECT_EQ(parsePushStatus(toString(s)), s);
  EXPECT_STREQ(toString(PushStatus::kOffTable), "off_table");
  EXPECT_STREQ(toString(PushStatus::kTouchedStatic), "touched_static");
  EXPECT_FALSE(parsePushStatus("crashed"));
  EXPECT_FALSE(parsePushStatus("OK"));
  for (PushAction::Type t : {PushAction::Type::kTranslate, PushAction::Type::kRotate, PushAction::Type::kWaypoints})
    EXPECT_EQ(parsePushType(toString(t)), t);
  EXPECT_FALSE(parsePushType("push"));
}

// ---- Geometry -----------------------------------------------------------------------------------

TEST(PushActionGeometry, TranslateStartsSetBackAndEndsAtDistanceAlongTheDirection) {
  const Vec2 contact(0.1, -0.05);
  const Vec2 d(0.6, 0.8);
  const std::vector<GripperWaypoint> path = gripperWaypoints(translate(contact, Vec2(3, 4), 0.1), kFinger, kStep);
  ASSERT_EQ(path.size(), 21u);  // 0, 5, ..., 100 mm
  const Vec2 start = contact - kFinger * d;
  const Vec2 end = start + 0.1 * d;
  EXPECT_NEAR(path.front().x, start.x(), 1e-15);
  EXPECT_NEAR(path.front().y, start.y(), 1e-15);
  EXPECT_NEAR(path.back().x, end.x(), 1e-15);
  EXPECT_NEAR(path.back().y, end.y(), 1e-15);
  for (size_t i = 0; i < path.size(); ++i) {
    EXPECT_DOUBLE_EQ(path[i].yaw, std::atan2(0.8, 0.6)) << i;
    const Vec2 p(path[i].x - start.x(), path[i].y - start.y());
    EXPECT_NEAR(p.x() * d.y() - p.y() * d.x(), 0.0, 1e-15) << "off the line at " << i;
    if (i > 0) {
      EXPECT_NEAR(gap(path[i - 1], path[i]), kStep, 1e-12) << i;
    }
  }
}

TEST(PushActionGeometry, TranslateEndsExactlyWhenTheDistanceIsNotAMultipleOfTheStep) {
  const std::vector<GripperWaypoint> path = gripperWaypoints(translate({0, 0}, {0, -1}, 0.103), kFinger, kStep);
  ASSERT_EQ(path.size(), 22u);
  EXPECT_NEAR(path.back().y, kFinger - 0.103, 1e-15);
  EXPECT_NEAR(gap(path[20], path[21]), 0.003, 1e-12);
  EXPECT_DOUBLE_EQ(path.back().yaw, -kPi / 2);
}

/// Checks a rotate path about `center` with radius r from angle phi_start to phi_end (unwrapped).
void expectArc(const std::vector<GripperWaypoint>& path, const Vec2& center, double r, double phi_start,
               double phi_end) {
  ASSERT_GE(path.size(), 2u);
  const double sign = phi_end > phi_start ? 1.0 : -1.0;
  const double chord = 2 * r * std::sin(kStep / (2 * r));  // of one step of arc length
  double swept = 0;
  for (size_t i = 0; i < path.size(); ++i) {
    const Vec2 v(path[i].x - center.x(), path[i].y - center.y());
    EXPECT_NEAR(v.norm(), r, 1e-12) << i;
    const double phi = std::atan2(v.y(), v.x());
    EXPECT_NEAR(wrap(path[i].yaw - (phi + sign * kPi / 2)), 0.0, 1e-12) << "yaw not along the tangent at " << i;
    if (i == 0) {
      EXPECT_NEAR(wrap(phi - phi_start), 0.0, 1e-12);
      continue;
    }
    const double turn = wrap(phi - std::atan2(path[i - 1].y - center.y(), path[i - 1].x - center.x()));
    EXPECT_GT(sign * turn, 0.0) << "not monotonic at " << i;
    swept += turn;
    if (i + 1 < path.size()) {
      EXPECT_NEAR(gap(path[i - 1], path[i]), chord, 1e-12) << i;
    } else {
      EXPECT_LE(gap(path[i - 1], path[i]), chord + 1e-12);
    }
  }
  EXPECT_NEAR(swept, phi_end - phi_start, 1e-12);
}

TEST(PushActionGeometry, RotateCounterClockwiseSweepsTheAngleOnTheCircleWithTangentYaw) {
  const Vec2 center(0.05, 0.0);
  const PushAction a = rotate(center, {0.15, 0.0}, deg(30));
  const double r = 0.1;
  expectArc(gripperWaypoints(a, kFinger, kStep), center, r, -kFinger / r, deg(30));
}

TEST(PushActionGeometry, RotateClockwiseSweepsTheOtherWay) {
  const Vec2 center(-0.1, 0.05);
  const PushAction a = rotate(center, {-0.1, 0.13}, deg(-45));  // r = 0.08, phi0 = 90 deg
  const double r = 0.08;
  const std::vector<GripperWaypoint> path = gripperWaypoints(a, kFinger, kStep);
  expectArc(path, center, r, kPi / 2 + kFinger / r, kPi / 2 - deg(45));
  EXPECT_NEAR(path.back().yaw, deg(45) - kPi / 2, 1e-12);  // tangent at 45 deg, clockwise
}

TEST(PushActionGeometry, RotateHalfTurnWithoutSetBackEndsOpposite) {
  const std::vector<GripperWaypoint> path = gripperWaypoints(rotate({0, 0}, {0.1, 0}, kPi), 0.0, kStep);
  EXPECT_NEAR(path.front().x, 0.1, 1e-15);
  EXPECT_NEAR(path.front().yaw, kPi / 2, 1e-15);
  EXPECT_NEAR(path.back().x, -0.1, 1e-12);
  EXPECT_NEAR(path.back().y, 0.0, 1e-12);
  EXPECT_EQ(path.size(), static_cast<size_t>(std::ceil(kPi * 0.1 / kStep)) + 1);
}

TEST(PushActionGeometry, WaypointsKeepTheGivenPosesAndAreDensifiedToTheStep) {
  const std::vector<GripperWaypoint> given = {{0.0, 0.0, 0.0}, {0.02, 0.0, kPi / 2}, {0.02, 0.011, kPi / 2},
                                              {0.02, 0.011, 1.0}};
  const std::vector<GripperWaypoint> path = gripperWaypoints(waypoints(given), kFinger, kStep);
  ASSERT_EQ(path.size(), 1u + 4 + 3 + 1);  // 20 mm in 4, 11 mm in 3, a turn on the spot in 1
  size_t next = 0;
  for (size_t i = 0; i < path.size(); ++i) {
    if (i > 0) {
      EXPECT_LE(gap(path[i - 1], path[i]), kStep + 1e-15) << i;
    }
    if (next < given.size() && path[i].x == given[next].x && path[i].y == given[next].y &&
        path[i].yaw == given[next].yaw)
      ++next;
  }
  EXPECT_EQ(next, given.size()) << "the given waypoints are not all in the path, in order";
  EXPECT_NEAR(path[2].x, 0.01, 1e-15);
  EXPECT_NEAR(path[2].yaw, kPi / 4, 1e-15);  // yaw interpolated
}

TEST(PushActionGeometry, WaypointYawIsInterpolatedTheShortWayRound) {
  const std::vector<GripperWaypoint> path = gripperWaypoints(waypoints({{0, 0, 3.0}, {0.01, 0, -3.0}}), kFinger, kStep);
  ASSERT_EQ(path.size(), 3u);
  EXPECT_NEAR(std::abs(path[1].yaw), kPi, 1e-12);  // through pi, not through 0
}

TEST(PushActionGeometry, DegenerateInputThrows) {
  EXPECT_THROW(gripperWaypoints(translate({0, 0}, {1, 0}, 0.1), kFinger, 0.0), std::invalid_argument);
  EXPECT_THROW(gripperWaypoints(translate({0, 0}, {1, 0}, 0.1), -0.001, kStep), std::invalid_argument);
  EXPECT_THROW(gripperWaypoints(translate({0, 0}, {0, 0}, 0.1), kFinger, kStep), std::invalid_argument);
  EXPECT_THROW(gripperWaypoints(rotate({0, 0}, {0, 0}, 1.0), kFinger, kStep), std::invalid_argument);
  EXPECT_THROW(gripperWaypoints(waypoints({}), kFinger, kStep), std::invalid_argument);
}

// ---- checkAction --------------------------------------------------------------------------------

TEST(PushActionCheck, ValidActionsPass) {
  const Scene scene = test::defaultScene();
  PushAction a = translate({0.0, -0.08}, {1, 0}, 0.1);
  a.target = "can";
  EXPECT_EQ(checkAction(a, scene), "");
  EXPECT_EQ(checkAction(rotate({0.25, 0.04}, {0.25, -0.01}, kPi), scene), "");  // 180 deg is allowed
  EXPECT_EQ(checkAction(rotate({0.25, 0.04}, {0.25, -0.01}, -kPi), scene), "");
  EXPECT_EQ(checkAction(waypoints({{-0.59, -0.39, 0}, {0.59, 0.39, 1}}), scene), "");  // table corners
  PushAction high = translate({0, 0}, {0, 1}, 1.0);
  high.height = 0.5;
  EXPECT_EQ(checkAction(high, scene), "");
}

TEST(PushActionCheck, EachProblemIsReported) {
  const Scene scene = test::defaultScene();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* what;
    PushAction action;
    const char* expected;
  };
  PushAction ghost = translate({0, 0}, {1, 0}, 0.1);
  ghost.target = "ghost";
  PushAction low = translate({0, 0}, {1, 0}, 0.1);
  low.height = 0.0;
  PushAction high = translate({0, 0}, {1, 0}, 0.1);
  high.height = 0.51;
  const Case cases[] = {
      {"unknown target", ghost, "target 'ghost' is not an object of the scene"},
      {"contact off the table", translate({0.61, 0}, {1, 0}, 0.1), "contact [0.61, 0] is off the table"},
      {"contact off the table (y)", translate({0, -0.45}, {1, 0}, 0.1), "contact [0, -0.45] is off the table"},
      {"center off the table", rotate({0, 0.5}, {0, 0.3}, 1.0), "center [0, 0.5] is off the table"},
      {"rotate contact off the table", rotate({0.55, 0}, {0.65, 0}, 1.0), "contact [0.65, 0] is off the table"},
      {"waypoint off the table", waypoints({{0, 0, 0}, {0.7, 0, 0}}), "waypoints[1] [0.7, 0] is off the table"},
      {"zero direction", translate({0, 0}, {0, 0}, 0.1), "direction must not be zero length"},
      {"zero distance", translate({0, 0}, {1, 0}, 0.0), "distance must be in (0, 1] m (got 0)"},
      {"negative distance", translate({0, 0}, {1, 0}, -0.1), "distance must be in (0, 1] m (got -0.1)"},
      {"distance over 1 m", translate({0, 0}, {1, 0}, 1.5), "distance must be in (0, 1] m (got 1.5)"},
      {"zero angle", rotate({0, 0}, {0.1, 0}, 0.0), "angle must be non-zero and within +-180 deg (got 0 deg)"},
      {"angle over 180 deg", rotate({0, 0}, {0.1, 0}, deg(200)), "within +-180 deg (got 200 deg)"},
      {"angle under -180 deg", rotate({0, 0}, {0.1, 0}, deg(-181)), "within +-180 deg (got -181 deg)"},
      {"small radius", rotate({0, 0}, {0.005, 0}, 1.0), "contact must be at least 0.01 m from center (radius 0.005 m)"},
      {"one waypoint", waypoints({{0, 0, 0}}), "needs at least 2 waypoints (got 1)"},
      {"zero height", low, "height must be in (0, 0.5] m (got 0)"},
      {"height over 0.5 m", high, "height must be in (0, 0.5] m (got 0.51)"},
      {"NaN contact", translate({nan, 0}, {1, 0}, 0.1), "numbers must be finite"},
      {"infinite distance", translate({0, 0}, {1, 0}, inf), "numbers must be finite"},
      {"infinite waypoint yaw", waypoints({{0, 0, 0}, {0.1, 0, inf}}), "numbers must be finite"},
  };
  for (const Case& c : cases) {
    const std::string problem = checkAction(c.action, scene);
    EXPECT_NE(problem.find(c.expected), std::string::npos) << c.what << ": " << problem;
  }
}

// ---- Actions files ------------------------------------------------------------------------------

std::string parseError(const std::string& yaml, const std::string& name = "inline.yaml") {
  return inputError([&] { parseActions(yaml, name); });
}

TEST(ActionsFile, ParsesAllThreeTypesWithTargetAndExecuted) {
  const std::vector<PushAction> actions = parseActions(R"(
- {type: translate, contact: [0.1, -0.05], direction: [0, 2], distance: 0.12, height: 0.03, target: can}
- {type: rotate, center: [0.25, 0.04], contact: [0.25, -0.01], angle_deg: -30, target: mug,
   executed: {status: touched_static, gripper_path: [[0.1, 0.2, 0.5], [0.11, 0.2, 0.5]]}}
- type: waypoints
  waypoints: [[0.0, 0.0, 0.0], [0.05, 0.0, 1.5707963267948966]]
  executed: {status: ok}
)",
                                                       "inline.yaml");
  ASSERT_EQ(actions.size(), 3u);
  const PushAction& t = actions[0];
  EXPECT_EQ(t.type, PushAction::Type::kTranslate);
  EXPECT_EQ(t.contact, Vec2(0.1, -0.05));
  EXPECT_EQ(t.direction, Vec2(0, 1));  // normalised
  EXPECT_DOUBLE_EQ(t.distance, 0.12);
  EXPECT_DOUBLE_EQ(t.height, 0.03);
  EXPECT_EQ(t.target, "can");
  EXPECT_FALSE(t.executed);

  const PushAction& r = actions[1];
  EXPECT_EQ(r.type, PushAction::Type::kRotate);
  EXPECT_EQ(r.center, Vec2(0.25, 0.04));
  EXPECT_EQ(r.contact, Vec2(0.25, -0.01));
  EXPECT_NEAR(r.angle, deg(-30), 1e-15);
  EXPECT_DOUBLE_EQ(r.height, 0.02);  // default
  EXPECT_EQ(r.target, "mug");
  EXPECT_TRUE(r.executed);
  EXPECT_EQ(r.status, PushStatus::kTouchedStatic);
  expectSamePoses(r.gripper_path, {{0.1, 0.2, 0.5}, {0.11, 0.2, 0.5}});

  const PushAction& w = actions[2];
  EXPECT_EQ(w.type, PushAction::Type::kWaypoints);
  expectSamePoses(w.waypoints, {{0, 0, 0}, {0.05, 0, kPi / 2}});
  EXPECT_TRUE(w.target.empty());
  EXPECT_TRUE(w.executed);
  EXPECT_EQ(w.status, PushStatus::kOk);
  EXPECT_TRUE(w.gripper_path.empty());
}

TEST(ActionsFile, MapFormEqualsBareList) {
  const std::string list = "- {type: translate, contact: [0.1, 0], direction: [1, 0], distance: 0.1}\n";
  const std::vector<PushAction> bare = parseActions(list, "a.yaml");
  const std::vector<PushAction> mapped = parseActions("format: tactex-actions/1\nactions:\n" + list, "b.yaml");
  ASSERT_EQ(bare.size(), 1u);
  ASSERT_EQ(mapped.size(), 1u);
  expectSameAction(bare[0], mapped[0]);
  EXPECT_TRUE(parseActions("[]", "empty.yaml").empty());
  EXPECT_TRUE(parseActions("{format: tactex-actions/1, actions: []}", "empty.yaml").empty());
}

TEST(ActionsFile, BadDocumentsGiveOneLineErrorsNamingFileLineAndKey) {
  const std::string t = "{type: translate, contact: [0, 0], direction: [1, 0], distance: 0.1";
  struct Case {
    std::string yaml;
    std::string expected;
  };
  const Case cases[] = {
      {"- " + t + ", speed: 2}", "inline.yaml:1: actions[0].speed: unknown key (allowed: type, contact, direction, "
                                 "distance, height, target, executed)"},
      {"- " + t + ", angle_deg: 3}", "inline.yaml:1: actions[0].angle_deg: unknown key"},
      {"- {type: translate, contact: [0, 0], direction: [1, 0], distance: far}",
       "inline.yaml:1: actions[0].distance: expected a number, got a string"},
      {"- {type: translate, contact: [0, 0], direction: [1, 0], distance: \"0.1\"}",
       "inline.yaml:1: actions[0].distance: expected a number, got a string"},
      {"- {type: translate, contact: [0, 0], distance: 0.1}",
       "inline.yaml:1: actions[0]: missing required key 'direction'"},
      {"- {type: rotate, center: [0, 0], contact: [0.1, 0]}",
       "inline.yaml:1: actions[0]: missing required key 'angle_deg'"},
      {"- {type: waypoints}", "inline.yaml:1: actions[0]: missing required key 'waypoints'"},
      {"- {contact: [0, 0]}", "inline.yaml:1: actions[0]: missing required key 'type'"},
      {"- {type: slide}",
       "inline.yaml:1: actions[0].type: unknown action type 'slide' (allowed: translate, rotate, waypoints)"},
      {"- {type: translate, contact: [0, 0], direction: [1, 0, 0], distance: 0.1}",
       "inline.yaml:1: actions[0].direction: expected a list of 2 numbers, got a list of 3"},
      {"- {type: translate, contact: [0, 0], direction: [0, 0.0], distance: 0.1}",
       "inline.yaml:1: actions[0].direction: must not be zero length"},
      {"- {type: translate, contact: [0, 0], direction: [1, 0], distance: -0.1}",
       "inline.yaml:1: actions[0].distance: must be positive (got -0.1)"},
      {"- " + t + ", height: .inf}", "inline.yaml:1: actions[0].height: must be finite (got .inf)"},
      {"- {type: waypoints, waypoints: [[0, 0, 0], [1, 0]]}",
       "inline.yaml:1: actions[0].waypoints[1]: expected a list of 3 numbers, got a list of 2"},
      {"- " + t + ", target: 42}", "inline.yaml:1: actions[0].target: expected a string, got a number (42)"},
      {"- " + t + ", executed: {status: crashed}}",
       "inline.yaml:1: actions[0].executed.status: unknown status 'crashed' (allowed: ok, blocked, tipped, "
       "off_table, touched_static)"},
      {"- " + t + ", executed: {gripper_path: []}}", "inline.yaml:1: actions[0].executed: missing required key 'status'"},
      {"- " + t + ", executed: {status: ok, force: 3}}", "inline.yaml:1: actions[0].executed.force: unknown key"},
      {"- " + t + "}\n- " + t + "}\n- {type: translate, contact: [0, 0], direction: 1, distance: 0.1}",
       "inline.yaml:3: actions[2].direction: expected a list of 2 numbers, got a number (1)"},
      {"- 5", "inline.yaml:1: actions[0]: expected a map, got a number (5)"},
      {"format: tactex-actions/2\nactions: []",
       "inline.yaml:1: format: unsupported format 'tactex-actions/2' (this reader knows tactex-actions/1)"},
      {"actions: []", "inline.yaml:1: missing required key 'format'"},
      {"format: tactex-actions/1\nactions: []\nscene: x", "inline.yaml:3: scene: unknown key (allowed: format, actions)"},
      {"format: tactex-actions/1\nactions: {a: 1}", "inline.yaml:2: actions: expected a list of actions, got a map"},
      {"translate", "inline.yaml:1: expected a list of actions or a map {format: tactex-actions/1, actions: [...]}"},
      {"", "inline.yaml:1: expected a list of actions or a map"},
      {"- [a, b\n- c", "inline.yaml:2: malformed YAML"},
  };
  for (const Case& c : cases) {
    const std::string error = parseError(c.yaml);
    EXPECT_EQ(error.rfind(c.expected, 0), 0u) << "YAML: " << c.yaml << "\n got: " << error;
  }
}

TEST(ActionsFile, LoadingNamesTheFile) {
  const std::string folder = test::scratchFolder("actions_load");
  const std::string path = folder + "/actions.yaml";
  writeText(path, "- {type: translate, contact: [0, 0], direction: [1, 0], distance: 0.1, extra: 1}\n");
  EXPECT_EQ(inputError([&] { loadActions(path); }).rfind(path + ":1: actions[0].extra: unknown key", 0), 0u);
  EXPECT_EQ(inputError([&] { loadActions(folder + "/none.yaml"); }), folder + "/none.yaml: file not found");
  EXPECT_EQ(inputError([&] { loadActions(folder); }), folder + ": not a regular file");
}

TEST(ActionsFile, SceneChecksRunBeforeAnythingAndNameTheAction) {
  const Scene scene = test::defaultScene();
  const std::string folder = test::scratchFolder("actions_scene");
  const std::string path = folder + "/actions.yaml";
  const std::string ok = "- {type: translate, contact: [0, -0.12], direction: [0, 1], distance: 0.1, target: can}\n";
  writeText(path, ok);
  EXPECT_EQ(loadActions(path, scene).size(), 1u);

  writeText(path, ok + "- {type: translate, contact: [0, 0], direction: [0, 1], distance: 0.1, target: ghost}\n");
  EXPECT_EQ(loadActions(path).size(), 2u);  // fine without a scene
  EXPECT_EQ(inputError([&] { loadActions(path, scene); }),
            path + ": actions[1]: target 'ghost' is not an object of the scene");

  writeText(path, ok + ok + "- {type: rotate, center: [0.7, 0], contact: [0.5, 0], angle_deg: 20}\n");
  EXPECT_EQ(inputError([&] { loadActions(path, scene); }),
            path + ": actions[2]: center [0.7, 0] is off the table (1.2 x 0.8 m centred at the origin)");

  const std::vector<PushAction> actions = parseActions("- {type: waypoints, waypoints: [[0, 0, 0]]}", "x.yaml");
  EXPECT_EQ(inputError([&] { checkActions(actions, scene, "x.yaml"); }),
            "x.yaml: actions[0]: needs at least 2 waypoints (got 1)");
}

TEST(ActionsFile, FixturesGoodLoadAgainstTheDefaultSceneAndSchemaBadAreRejected) {
  const Scene scene = test::defaultScene();
  const std::vector<std::string> good = yamlFiles("tests/fixtures/actions/good");
  ASSERT_FALSE(good.empty());
  for (const fs::path path : good) {
    EXPECT_NO_THROW({
      const std::vector<PushAction> actions = loadActions(path.string(), scene);
      EXPECT_FALSE(actions.empty()) << path;
      for (const PushAction& a : actions) EXPECT_GE(gripperWaypoints(a, kFinger).size(), 2u) << path;
    }) << path;
  }
  const std::vector<std::string> bad = yamlFiles("tests/fixtures/actions/schema_bad");
  ASSERT_FALSE(bad.empty());
  for (const fs::path path : bad) {
    const std::string error = inputError([&] { loadActions(path.string(), scene); });
    EXPECT_EQ(error.rfind(path.string() + ":", 0), 0u) << path << ": " << error;
  }
}

// ---- Captures -----------------------------------------------------------------------------------

std::vector<PushAction> sampleActions() {
  PushAction t = translate({0.1, -0.05}, Vec2(1, 2).normalized(), 0.12);
  t.target = "can";
  t.height = 0.031;
  t.executed = true;
  t.status = PushStatus::kBlocked;
  t.gripper_path = {{0.1, -0.06, 1.1}, {0.101, -0.058, 1.1}, {0.1 / 3, 2.0 / 3, -kPi}};
  PushAction r = rotate({0.25, 0.04}, {0.25, -0.01}, deg(-33.3));
  r.target = "true";  // a text that must be quoted
  PushAction w = waypoints({{0.0, 0.0, 0.1}, {0.05, 1e-7, kPi / 2}, {0.05, 0.02, -0.3}});
  w.executed = true;
  w.status = PushStatus::kOk;
  return {t, r, w};
}

TEST(ActionsFile, CaptureActionMappingRoundTrips) {
  for (const PushAction& a : sampleActions()) expectSameAction(fromCaptureAction(toCaptureAction(a, 0)), a);
  const CaptureAction c = toCaptureAction(sampleActions()[2], 4);
  EXPECT_EQ(c.after_state, 4);
  EXPECT_EQ(c.type, "waypoints");
  EXPECT_EQ(c.numbers.at("waypoints").size(), 9u);  // x, y, yaw per waypoint
  EXPECT_EQ(c.text.at("status"), "ok");
  EXPECT_EQ(c.numbers.count("gripper_path"), 0u);
  const CaptureAction r = toCaptureAction(sampleActions()[1], 0);
  EXPECT_NEAR(r.numbers.at("angle_deg").at(0), -33.3, 1e-12);
  EXPECT_EQ(r.numbers.count("direction"), 0u);
  // A push whose fingers landed on something coming down keeps that in the capture.
  PushAction landed = sampleActions()[0];
  landed.executed = true;
  landed.status = PushStatus::kBlocked;
  landed.landed = true;
  const CaptureAction l = toCaptureAction(landed, 1);
  EXPECT_EQ(l.text.at("landed"), "true");
  EXPECT_TRUE(fromCaptureAction(l).landed);
  EXPECT_EQ(toCaptureAction(sampleActions()[0], 0).text.count("landed"), 0u);
  CaptureAction bad = l;
  bad.text["landed"] = "maybe";
  EXPECT_NE(test::inputError([&] { fromCaptureAction(bad); }).find("'landed' must be true or false"), std::string::npos);
}

TEST(ActionsFile, CaptureWriteReadRoundTripGivesTheSameActions) {
  const std::string folder = test::scratchFolder("actions_capture") + "/cap";
  const Intrinsics K = test::tinyIntrinsics();
  const std::vector<PushAction> actions = sampleActions();
  {
    CaptureWriter writer(folder, K, std::nullopt);
    for (int state = 0; state <= static_cast<int>(actions.size()); ++state) {
      RgbdFrame frame;
      frame.depth = Image<float>(K.width, K.height, 0.8f);
      frame.status = Image<DepthStatus>(K.width, K.height, DepthStatus::kValid);
      frame.time = 0.5 * state;
      writer.addFrame(frame, state);
    }
    for (size_t i = 0; i < actions.size(); ++i) writer.addAction(toCaptureAction(actions[i], static_cast<int>(i)));
    writer.commit();
  }
  const Capture capture = readCapture(folder);
  ASSERT_EQ(capture.actions.size(), actions.size());
  for (size_t i = 0; i < actions.size(); ++i) {
    EXPECT_EQ(capture.actions[i].after_state, static_cast<int>(i));
    expectSameAction(fromCaptureAction(capture.actions[i]), actions[i]);
  }
}

TEST(ActionsFile, MalformedCaptureActionsAreInputErrors) {
  const CaptureAction good = toCaptureAction(sampleActions()[0], 2);
  struct Case {
    const char* what;
    std::function<void(CaptureAction&)> edit;
    const char* expected;
  };
  const Case cases[] = {
      {"unknown type", [](CaptureAction& c) { c.type = "push"; },
       "action after state 2: unknown type 'push' (allowed: translate, rotate, waypoints)"},
      {"missing contact", [](CaptureAction& c) { c.numbers.erase("contact"); }, "action after state 2: missing 'contact'"},
      {"contact of 3", [](CaptureAction& c) { c.numbers["contact"].push_back(0); },
       "action after state 2: 'contact' must be 2 numbers (got 3)"},
      {"distance list", [](CaptureAction& c) { c.numbers["distance"] = {0.1, 0.2}; },
       "action after state 2: 'distance' must be one number (got 2)"},
      {"unknown key", [](CaptureAction& c) { c.numbers["force"] = {5}; }, "action after state 2: unknown key 'force'"},
      {"rotate key on a translate", [](CaptureAction& c) { c.numbers["angle_deg"] = {5}; },
       "action after state 2: unknown key 'angle_deg'"},
      {"text at a number key", [](CaptureAction& c) {
         c.numbers.erase("contact");
         c.text["contact"] = "left";
       }, "action after state 2: 'contact' must be numbers"},
      {"number at a text key", [](CaptureAction& c) {
         c.text.erase("target");
         c.numbers["target"] = {1};
       }, "action after state 2: 'target' must be text"},
      {"zero direction", [](CaptureAction& c) { c.numbers["direction"] = {0, 0}; },
       "action after state 2: 'direction' must not be zero length"},
      {"bad status", [](CaptureAction& c) { c.text["status"] = "crashed"; }, "action after state 2: unknown status"},
      {"path without status", [](CaptureAction& c) { c.text.erase("status"); },
       "action after state 2: 'gripper_path' without 'status'"},
      {"path of 4 numbers", [](CaptureAction& c) { c.numbers["gripper_path"] = {1, 2, 3, 4}; },
       "action after state 2: 'gripper_path' must be x, y, yaw per pose (got 4 numbers)"},
  };
  for (const Case& c : cases) {
    CaptureAction action = good;
    c.edit(action);
    const std::string error = inputError([&] { fromCaptureAction(action); });
    EXPECT_EQ(error.rfind(c.expected, 0), 0u) << c.what << ": " << error;
  }
  CaptureAction w = toCaptureAction(sampleActions()[2], 0);
  w.numbers.erase("waypoints");
  EXPECT_EQ(inputError([&] { fromCaptureAction(w); }), "action after state 0: missing 'waypoints'");
}

}  // namespace
}  // namespace tactex
