// Actions files (tactex-actions/1, notebooks_docs/actions-format.md), read with yaml_check: every
// problem is one InputError line "FILE:LINE: actions[2].direction: problem". Also the mapping of push
// actions to and from a capture's generic CaptureAction.

#include "yaml_check.hpp"

#include <tactex/models/action_io.hpp>
#include <tactex/models/error.hpp>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <utility>

namespace fs = std::filesystem;

namespace tactex {
namespace {

using namespace yaml_check;
using Type = PushAction::Type;

constexpr double kPi = 3.14159265358979323846;

// ---- Actions files ------------------------------------------------------------------------------

Vec2 vec2(const Value& v) {
  const std::vector<double> x = numbers(v, 2);
  return {x[0], x[1]};
}

/// A push direction, normalised.
Vec2 direction(const Value& v) {
  const Vec2 d = vec2(v);
  if (d.stableNorm() == 0) fail(v, "must not be zero length");
  return d.stableNormalized();
}

/// [[x, y, yaw], ...]: metres, radians.
std::vector<GripperWaypoint> poses(const Value& v) {
  std::vector<GripperWaypoint> out;
  for (const Value& p : items(v, "[x, y, yaw] poses")) {
    const std::vector<double> x = numbers(p, 3);
    out.push_back({x[0], x[1], x[2]});
  }
  return out;
}

void readExecuted(const Value& v, PushAction& a) {
  const Map m(v, {"status", "gripper_path"});
  std::vector<std::pair<std::string, PushStatus>> statuses;
  for (PushStatus s : {PushStatus::kOk, PushStatus::kBlocked, PushStatus::kTipped, PushStatus::kOffTable,
                       PushStatus::kTouchedStatic})
    statuses.emplace_back(toString(s), s);
  a.executed = true;
  a.status = choice<PushStatus>(m.require("status"), "status", statuses);
  if (const auto path = m.get("gripper_path")) a.gripper_path = poses(*path);
}

PushAction readAction(const Value& v) {
  const Map m(v);
  PushAction a;
  std::vector<std::pair<std::string, Type>> types;  // the names toString(Type) gives
  for (Type t : {Type::kTranslate, Type::kRotate, Type::kWaypoints}) types.emplace_back(toString(t), t);
  a.type = choice<Type>(m.require("type"), "action type", types);
  switch (a.type) {
    case Type::kTranslate:
      m.allow({"type", "contact", "direction", "distance", "height", "target", "executed"});
      a.contact = vec2(m.require("contact"));                         // m, world xy
      a.direction = direction(m.require("direction"));
      a.distance = number(m.require("distance"), Bound::kPositive);  // m
      break;
    case Type::kRotate:
      m.allow({"type", "center", "contact", "angle_deg", "height", "target", "executed"});
      a.center = vec2(m.require("center"));                      // m, world xy
      a.contact = vec2(m.require("contact"));                    // m, world xy
      a.angle = number(m.require("angle_deg")) * kPi / 180.0;   // degrees in the file, rad here
      break;
    case Type::kWaypoints:
      m.allow({"type", "waypoints", "height", "target", "executed"});
      a.waypoints = poses(m.require("waypoints"));
      break;
  }
  a.height = m.number("height", a.height, Bound::kPositive);  // m
  if (const auto target = m.get("target")) a.target = text(*target);
  if (const auto executed = m.get("executed")) readExecuted(*executed, a);
  return a;
}

// ---- Capture actions ----------------------------------------------------------------------------

std::vector<double> flatten(const std::vector<GripperWaypoint>& poses) {
  std::vector<double> out;
  for (const GripperWaypoint& w : poses) out.insert(out.end(), {w.x, w.y, w.yaw});
  return out;
}

[[noreturn]] void bad(const CaptureAction& c, const std::string& problem) {
  throw InputError("action after state " + std::to_string(c.after_state) + ": " + problem);
}

/// Fails on keys outside `number_keys` + `text_keys`, and on a key of the wrong kind.
void checkKeys(const CaptureAction& c, const std::vector<std::string>& number_keys,
               const std::vector<std::string>& text_keys) {
  const auto has = [](const std::vector<std::string>& keys, const std::string& key) {
    return std::find(keys.begin(), keys.end(), key) != keys.end();
  };
  std::vector<std::string> all = number_keys;
  all.insert(all.end(), text_keys.begin(), text_keys.end());
  for (const auto& entry : c.numbers) {
    if (has(text_keys, entry.first)) bad(c, "'" + entry.first + "' must be text");
    if (!has(number_keys, entry.first)) bad(c, "unknown key '" + entry.first + "' (allowed: " + join(all) + ")");
  }
  for (const auto& entry : c.text) {
    if (has(number_keys, entry.first)) bad(c, "'" + entry.first + "' must be numbers");
    if (!has(text_keys, entry.first)) bad(c, "unknown key '" + entry.first + "' (allowed: " + join(all) + ")");
  }
}

const std::vector<double>& field(const CaptureAction& c, const std::string& key, size_t count) {
  const auto it = c.numbers.find(key);
  if (it == c.numbers.end()) bad(c, "missing '" + key + "'");
  if (it->second.size() != count)
    bad(c, "'" + key + "' must be " + (count == 1 ? "one number" : std::to_string(count) + " numbers") + " (got " +
               std::to_string(it->second.size()) + ")");
  return it->second;
}

Vec2 vec2Field(const CaptureAction& c, const std::string& key) {
  const std::vector<double>& x = field(c, key, 2);
  return {x[0], x[1]};
}

/// x, y, yaw per pose, flattened; absent: no poses.
std::vector<GripperWaypoint> posesField(const CaptureAction& c, const std::string& key) {
  const auto it = c.numbers.find(key);
  if (it == c.numbers.end()) return {};
  const std::vector<double>& x = it->second;
  if (x.size() % 3 != 0)
    bad(c, "'" + key + "' must be x, y, yaw per pose (got " + std::to_string(x.size()) + " numbers)");
  std::vector<GripperWaypoint> out;
  for (size_t i = 0; i < x.size(); i += 3) out.push_back({x[i], x[i + 1], x[i + 2]});
  return out;
}

}  // namespace

std::vector<PushAction> parseActions(const std::string& yaml_text, const std::string& name) {
  const Value root = parse(yaml_text, {name, fs::path()});
  Value list = root;
  if (root.node.IsMap()) {
    const Map m(root, {"format", "actions"});
    const Value format = m.require("format");
    if (text(format) != kActionsFormat)
      fail(format, "unsupported format '" + format.node.Scalar() + "' (this reader knows " + kActionsFormat + ")");
    list = m.require("actions");
  } else if (root.node.IsSequence()) {
    list.path = "actions";
  } else {
    fail(root, std::string("expected a list of actions or a map {format: ") + kActionsFormat +
                   ", actions: [...]}, got " + describe(root.node));
  }
  std::vector<PushAction> actions;
  for (const Value& item : items(list, "actions")) actions.push_back(readAction(item));
  return actions;
}

std::vector<PushAction> loadActions(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path, "file not found");
  if (!fs::is_regular_file(path)) throw InputError(path, "not a regular file");
  return parseActions(readFile(path), path);
}

std::vector<PushAction> loadActions(const std::string& path, const Scene& scene) {
  std::vector<PushAction> actions = loadActions(path);
  checkActions(actions, scene, path);
  return actions;
}

void checkActions(const std::vector<PushAction>& actions, const Scene& scene, const std::string& name) {
  for (size_t i = 0; i < actions.size(); ++i)
    if (const std::string problem = checkAction(actions[i], scene); !problem.empty())
      throw InputError(name, "actions[" + std::to_string(i) + "]: " + problem);
}

CaptureAction toCaptureAction(const PushAction& a, int after_state) {
  CaptureAction c;
  c.after_state = after_state;
  c.type = toString(a.type);
  auto& n = c.numbers;
  switch (a.type) {
    case Type::kTranslate:
      n["contact"] = {a.contact.x(), a.contact.y()};
      n["direction"] = {a.direction.x(), a.direction.y()};
      n["distance"] = {a.distance};
      break;
    case Type::kRotate:
      n["center"] = {a.center.x(), a.center.y()};
      n["contact"] = {a.contact.x(), a.contact.y()};
      n["angle_deg"] = {a.angle * 180.0 / kPi};
      break;
    case Type::kWaypoints:
      n["waypoints"] = flatten(a.waypoints);
      break;
  }
  n["height"] = {a.height};
  if (!a.target.empty()) c.text["target"] = a.target;
  if (a.executed) {
    c.text["status"] = toString(a.status);
    if (a.landed) c.text["landed"] = "true";
    if (!a.gripper_path.empty()) n["gripper_path"] = flatten(a.gripper_path);
  }
  return c;
}

PushAction fromCaptureAction(const CaptureAction& c) {
  const std::optional<Type> type = parsePushType(c.type);
  if (!type) bad(c, "unknown type '" + c.type + "' (allowed: translate, rotate, waypoints)");
  PushAction a;
  a.type = *type;
  const std::vector<std::string> texts = {"target", "status", "landed"};
  switch (a.type) {
    case Type::kTranslate: {
      checkKeys(c, {"contact", "direction", "distance", "height", "gripper_path"}, texts);
      a.contact = vec2Field(c, "contact");
      const Vec2 d = vec2Field(c, "direction");
      if (d.stableNorm() == 0) bad(c, "'direction' must not be zero length");
      a.direction = d.stableNormalized();
      a.distance = field(c, "distance", 1)[0];
      break;
    }
    case Type::kRotate:
      checkKeys(c, {"center", "contact", "angle_deg", "height", "gripper_path"}, texts);
      a.center = vec2Field(c, "center");
      a.contact = vec2Field(c, "contact");
      a.angle = field(c, "angle_deg", 1)[0] * kPi / 180.0;
      break;
    case Type::kWaypoints:
      checkKeys(c, {"waypoints", "height", "gripper_path"}, texts);
      if (c.numbers.count("waypoints") == 0) bad(c, "missing 'waypoints'");
      a.waypoints = posesField(c, "waypoints");
      break;
  }
  if (c.numbers.count("height") != 0) a.height = field(c, "height", 1)[0];
  if (const auto target = c.text.find("target"); target != c.text.end()) a.target = target->second;
  if (const auto status = c.text.find("status"); status != c.text.end()) {
    const std::optional<PushStatus> s = parsePushStatus(status->second);
    if (!s)
      bad(c, "unknown status '" + status->second + "' (allowed: ok, blocked, tipped, off_table, touched_static)");
    a.executed = true;
    a.status = *s;
  }
  if (const auto landed = c.text.find("landed"); landed != c.text.end()) {
    if (landed->second != "true" && landed->second != "false") bad(c, "'landed' must be true or false");
    if (!a.executed) bad(c, "'landed' without 'status'");
    a.landed = landed->second == "true";
  }
  a.gripper_path = posesField(c, "gripper_path");
  if (!a.executed && !a.gripper_path.empty()) bad(c, "'gripper_path' without 'status'");
  return a;
}

std::vector<std::optional<Vec3>> pushPointsCamera(const Capture& capture) {
  const int states = capture.stateCount();
  std::vector<std::optional<Vec3>> pushed(static_cast<size_t>(std::max(states, 0)));
  if (!capture.T_world_camera) return pushed;
  for (const CaptureAction& a : capture.actions) {
    if (a.after_state < 0 || a.after_state + 1 >= states) continue;
    const PushAction action = fromCaptureAction(a);
    if (action.type == PushAction::Type::kWaypoints) continue;
    pushed[static_cast<size_t>(a.after_state)] = capture.T_world_camera->inverse() * Vec3(action.contact.x(), action.contact.y(), action.height);
  }
  return pushed;
}

}  // namespace tactex
