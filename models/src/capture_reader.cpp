// readCapture: reads and checks capture.yaml (tactex-capture/1) with yaml_check. Every defect is an
// InputError on one line, "PATH:LINE: KEY.PATH: problem".

#include "yaml_check.hpp"

#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace fs = std::filesystem;

namespace tactex {
namespace {

using namespace yaml_check;

void readFormat(const Map& root) {
  const std::optional<Value> format = root.get("format");
  if (!format)
    fail(root.self(), std::string("no 'format' key: not a capture file (expected format: ") + kCaptureFormat + ")");
  const std::string value = text(*format);
  if (value == kCaptureFormat) return;
  if (value.rfind("tactex-capture/", 0) == 0)
    fail(*format, "unsupported capture format version '" + value + "' (this build reads " + kCaptureFormat + ")");
  fail(*format, "'" + value + "' is not a capture format (expected " + kCaptureFormat + ")");
}

void readCamera(const Value& v, Capture& c) {
  const Map m(v, {"width", "height", "fx", "fy", "cx", "cy", "depth_scale"});
  Intrinsics& K = c.intrinsics;
  K.width = integer(m.require("width"), Bound::kPositive);    // pixels
  K.height = integer(m.require("height"), Bound::kPositive);  // pixels
  K.fx = number(m.require("fx"), Bound::kPositive);           // pixels
  K.fy = number(m.require("fy"), Bound::kPositive);           // pixels
  K.cx = number(m.require("cx"));                             // pixels
  K.cy = number(m.require("cy"));                             // pixels
  c.depth_scale = number(m.require("depth_scale"), Bound::kPositive);  // m per depth unit
}

/// Omitted or null: unknown.
void readTransform(const std::optional<Value>& v, Capture& c) {
  if (!v || v->node.IsNull()) return;
  const std::vector<double> x = numbers(*v, 16);  // 4x4, row-major
  std::array<double, 16> m{};
  std::copy(x.begin(), x.end(), m.begin());
  try {
    c.T_world_camera = fromRowMajor(m);
  } catch (const std::invalid_argument& e) {
    fail(*v, std::string("not a rigid transform: ") + e.what());
  }
}

/// An image path relative to the capture folder, naming a file that exists.
std::string framePath(const Value& v) {
  const std::string rel = text(v);
  if (fs::path(rel).is_absolute()) fail(v, "must be a path relative to the capture folder (got " + rel + ")");
  const fs::path full = (v.source->dir / rel).lexically_normal();
  std::error_code ec;
  if (!fs::is_regular_file(full, ec)) fail(v, "file not found: " + full.string());
  return rel;
}

void readFrames(const Value& v, Capture& c) {
  const std::vector<Value> frames = items(v, "frames");
  if (frames.empty()) fail(v, "a capture needs at least one frame (frames is empty)");
  int previous_state = 0;
  for (const Value& f : frames) {
    const Map m(f, {"index", "state", "depth", "color", "mask", "time"});
    CaptureFrameInfo info;
    const Value index = m.require("index");
    info.index = integer(index, Bound::kNonNegative);
    if (info.index != static_cast<int>(c.frames.size()))
      fail(index, "frames must be numbered 0, 1, 2, ... in order (got " + std::to_string(info.index) + ")");
    const Value state = m.require("state");
    info.state = integer(state, Bound::kNonNegative);
    if (info.state < previous_state)
      fail(state, "states must not decrease (got " + std::to_string(info.state) + " after " +
                      std::to_string(previous_state) + ")");
    previous_state = info.state;
    info.depth = framePath(m.require("depth"));
    if (const auto color = m.get("color")) info.color = framePath(*color);
    if (const auto mask = m.get("mask")) info.mask = framePath(*mask);
    info.time = m.number("time", info.time);  // s
    c.frames.push_back(info);
  }
}

/// Actions: after_state, type, and any other keys as parameters (numbers, lists of numbers, strings).
void readActions(const Value& v, Capture& c) {
  const int last_state = c.stateCount() - 1;
  for (const Value& a : items(v, "actions")) {
    const Map m(a, Map::Keys::kAnyText);
    CaptureAction action;
    const Value after = m.require("after_state");
    action.after_state = integer(after, Bound::kNonNegative);
    if (action.after_state >= last_state)
      fail(after, "no later state follows state " + std::to_string(action.after_state) + " (the last state is " +
                      std::to_string(last_state) + ")");
    action.type = text(m.require("type"));
    for (const Map::Entry& e : m.entries()) {
      if (e.key == "after_state" || e.key == "type") continue;
      if (isNumber(e.value.node)) {
        action.numbers[e.key] = {number(e.value)};
      } else if (e.value.node.IsSequence()) {
        std::vector<double>& list = action.numbers[e.key];
        for (const Value& x : items(e.value, "numbers")) list.push_back(number(x));
      } else if (isText(e.value.node)) {
        action.text[e.key] = e.value.node.Scalar();  // may be empty
      } else {
        fail(e.value, "expected a number, a list of numbers or a string, got " + describe(e.value.node));
      }
    }
    c.actions.push_back(action);
  }
}

void readObjects(const Value& v, Capture& c) {
  for (const Value& o : items(v, "objects")) {
    const Map m(o, {"id", "mask_value", "symmetric"});
    CaptureObject object;
    const Value id = m.require("id");
    object.id = text(id);
    for (size_t j = 0; j < c.objects.size(); ++j)
      if (c.objects[j].id == object.id)
        fail(id, "duplicate id '" + object.id + "' (also objects[" + std::to_string(j) + "])");
    const Value mask = m.require("mask_value");
    object.mask_value = static_cast<std::uint16_t>(integer(mask, 1, 65535));
    for (size_t j = 0; j < c.objects.size(); ++j)
      if (c.objects[j].mask_value == object.mask_value)
        fail(mask, "duplicate mask_value " + std::to_string(object.mask_value) + " (also objects[" +
                       std::to_string(j) + "])");
    object.symmetric = m.boolean("symmetric", object.symmetric);
    c.objects.push_back(object);
  }
}

/// ground_truth.poses: object id -> one [x, y, z, qx, qy, qz, qw] per state.
void readGroundTruth(const Value& v, Capture& c) {
  const std::optional<Value> poses = Map(v, {"poses"}).get("poses");
  if (!poses) return;
  const Map by_id(*poses, Map::Keys::kAnyText);
  const int states = c.stateCount();
  for (const Map::Entry& e : by_id.entries()) {
    const auto listed = [&](const CaptureObject& o) { return o.id == e.key; };
    if (std::none_of(c.objects.begin(), c.objects.end(), listed))
      fail(e.value, "'" + e.key + "' is not listed in objects");
    const std::vector<Value> list = items(e.value, "poses");
    if (static_cast<int>(list.size()) != states)
      fail(e.value, std::to_string(list.size()) + " poses for " + std::to_string(states) +
                        " states (one [x, y, z, qx, qy, qz, qw] per state)");
    std::vector<PoseVector>& out = c.ground_truth_poses[e.key];
    for (const Value& p : list) {
      const std::vector<double> x = numbers(p, 7);
      PoseVector pose{};
      std::copy(x.begin(), x.end(), pose.begin());
      const double norm = std::sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6]);
      if (std::abs(norm - 1.0) > 1e-6)
        fail(p, "quaternion (qx, qy, qz, qw) is not unit length (norm " + std::to_string(norm) + ")");
      out.push_back(pose);
    }
  }
}

}  // namespace

Capture readCapture(const std::string& folder) {
  std::error_code ec;
  const fs::path given = fs::absolute(fs::path(folder), ec).lexically_normal();
  const fs::path file = fs::is_directory(given, ec) ? given / "capture.yaml" : given;
  if (!fs::is_regular_file(file, ec))
    throw InputError(file.string(), fs::exists(given, ec) && fs::is_directory(given, ec)
                                        ? "not a capture folder (no capture.yaml)"
                                        : "capture not found");
  const Map m(parse(readFile(file.string()), {file.string(), file.parent_path()}));
  readFormat(m);
  m.allow({"format", "camera", "T_world_camera", "frames", "actions", "objects", "ground_truth"});

  Capture c;
  c.root = file.parent_path().string();
  readCamera(m.require("camera"), c);
  readTransform(m.get("T_world_camera"), c);
  readFrames(m.require("frames"), c);
  if (const auto actions = m.get("actions")) readActions(*actions, c);
  if (const auto objects = m.get("objects")) readObjects(*objects, c);
  if (const auto ground_truth = m.get("ground_truth")) readGroundTruth(*ground_truth, c);
  return c;
}

}  // namespace tactex
