// readCapture: reads and checks capture.yaml (tactex-capture/1). Every defect is an InputError
// "PATH[:LINE]: problem" on one line.

#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <regex>
#include <set>
#include <stdexcept>

namespace fs = std::filesystem;

namespace tactex {

namespace {

std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

bool isQuoted(const YAML::Node& n) { return n.Tag() == "!"; }

/// Reads capture.yaml with the file's path and line numbers in every message.
class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& problem) const {
    const YAML::Mark mark = at.Mark();
    const std::string where = mark.is_null() ? path_ : path_ + ":" + std::to_string(mark.line + 1);
    throw InputError(where, oneLine(problem));
  }

  void requireMap(const YAML::Node& n, const std::string& what) const {
    if (!n.IsMap()) fail(n, what + " must be a mapping");
  }
  void requireSeq(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence()) fail(n, what + " must be a list");
  }

  /// Fails on keys outside `allowed`; returns nothing, just checks.
  void checkKeys(const YAML::Node& map, const std::set<std::string>& allowed, const std::string& what) const {
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) fail(kv.first, what + ": keys must be plain names");
      const std::string key = kv.first.as<std::string>();
      if (allowed.count(key) == 0) {
        std::string list;
        for (const std::string& k : allowed) list += (list.empty() ? "" : ", ") + k;
        fail(kv.first, "unknown key '" + key + "' in " + what + " (allowed: " + list + ")");
      }
    }
  }

  YAML::Node required(const YAML::Node& map, const std::string& key, const std::string& what) const {
    const YAML::Node n = map[key];
    if (!n) fail(map, what + " has no '" + key + "'");
    return n;
  }

  static bool numberText(const YAML::Node& n, double* out) {
    static const std::regex kNumber(R"([-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?)");
    if (!n.IsScalar() || isQuoted(n)) return false;
    const std::string& s = n.Scalar();
    if (!std::regex_match(s, kNumber)) return false;
    const double x = std::strtod(s.c_str(), nullptr);
    if (!std::isfinite(x)) return false;
    if (out != nullptr) *out = x;
    return true;
  }

  double number(const YAML::Node& n, const std::string& what) const {
    double x = 0;
    if (!numberText(n, &x)) fail(n, what + " must be a finite number" + found(n));
    return x;
  }

  long long integer(const YAML::Node& n, const std::string& what, long long lo, long long hi) const {
    static const std::regex kInt(R"([-+]?[0-9]+)");
    if (!n.IsScalar() || isQuoted(n) || !std::regex_match(n.Scalar(), kInt))
      fail(n, what + " must be an integer" + found(n));
    errno = 0;
    const long long v = std::strtoll(n.Scalar().c_str(), nullptr, 10);
    if (errno != 0 || v < lo || v > hi)
      fail(n, what + " must be in " + std::to_string(lo) + ".." + std::to_string(hi) + found(n));
    return v;
  }

  int intValue(const YAML::Node& n, const std::string& what, long long lo) const {
    return static_cast<int>(integer(n, what, lo, std::numeric_limits<int>::max()));
  }

  std::string text(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a string");
    return n.Scalar();
  }

  bool boolean(const YAML::Node& n, const std::string& what) const {
    bool b = false;
    if (!n.IsScalar() || isQuoted(n) || !YAML::convert<bool>::decode(n, b)) fail(n, what + " must be true or false" + found(n));
    return b;
  }

  std::vector<double> numbers(const YAML::Node& n, const std::string& what, size_t count) const {
    if (!n.IsSequence() || n.size() != count)
      fail(n, what + " must be a list of " + std::to_string(count) + " numbers" + found(n));
    std::vector<double> out;
    for (const YAML::Node& x : n) out.push_back(number(x, what));
    return out;
  }

  static std::string found(const YAML::Node& n) {
    if (n.IsScalar()) return ", found '" + n.Scalar() + "'";
    if (n.IsSequence()) return ", found a list of " + std::to_string(n.size());
    if (n.IsMap()) return ", found a mapping";
    if (n.IsNull()) return ", found nothing (null)";
    return "";
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

void readFormat(const Reader& r, const YAML::Node& root) {
  const YAML::Node format = root["format"];
  if (!format) r.fail(root, std::string("no 'format' key: not a capture file (expected format: ") + kCaptureFormat + ")");
  const std::string value = r.text(format, "format");
  if (value == kCaptureFormat) return;
  if (value.rfind("tactex-capture/", 0) == 0)
    r.fail(format, "unsupported capture format version '" + value + "' (this build reads " + kCaptureFormat + ")");
  r.fail(format, "format is '" + value + "', not a capture (expected " + kCaptureFormat + ")");
}

void readCamera(const Reader& r, const YAML::Node& root, Capture& c) {
  const YAML::Node cam = r.required(root, "camera", "capture.yaml");
  r.requireMap(cam, "camera");
  r.checkKeys(cam, {"width", "height", "fx", "fy", "cx", "cy", "depth_scale"}, "camera");
  c.intrinsics.width = r.intValue(r.required(cam, "width", "camera"), "camera width", 1);
  c.intrinsics.height = r.intValue(r.required(cam, "height", "camera"), "camera height", 1);
  for (const char* key : {"fx", "fy"}) {
    const YAML::Node n = r.required(cam, key, "camera");
    const double v = r.number(n, std::string("camera ") + key);
    if (!(v > 0)) r.fail(n, std::string("camera ") + key + " must be positive");
    (key[1] == 'x' ? c.intrinsics.fx : c.intrinsics.fy) = v;
  }
  c.intrinsics.cx = r.number(r.required(cam, "cx", "camera"), "camera cx");
  c.intrinsics.cy = r.number(r.required(cam, "cy", "camera"), "camera cy");
  const YAML::Node scale = r.required(cam, "depth_scale", "camera");
  c.depth_scale = r.number(scale, "camera depth_scale");
  if (!(c.depth_scale > 0)) r.fail(scale, "camera depth_scale must be positive (metres per depth unit)");
}

void readTransform(const Reader& r, const YAML::Node& root, Capture& c) {
  const YAML::Node n = root["T_world_camera"];
  if (!n || n.IsNull()) return;
  const std::vector<double> v = r.numbers(n, "T_world_camera (4x4, row-major)", 16);
  std::array<double, 16> m{};
  std::copy(v.begin(), v.end(), m.begin());
  try {
    c.T_world_camera = fromRowMajor(m);
  } catch (const std::invalid_argument& e) {
    r.fail(n, std::string("T_world_camera is not a rigid transform: ") + e.what());
  }
}

std::string framePath(const Reader& r, const YAML::Node& n, const std::string& what, const std::string& root) {
  const std::string rel = r.text(n, what);
  if (rel.empty()) r.fail(n, what + " is empty");
  if (fs::path(rel).is_absolute()) r.fail(n, what + " must be a path relative to the capture folder, found " + rel);
  const std::string full = (fs::path(root) / rel).lexically_normal().string();
  std::error_code ec;
  if (!fs::is_regular_file(full, ec)) {
    const int line = n.Mark().is_null() ? 0 : n.Mark().line + 1;
    throw InputError(full, what + " not found (listed in " + r.path() + (line > 0 ? ":" + std::to_string(line) : "") + ")");
  }
  return rel;
}

void readFrames(const Reader& r, const YAML::Node& root, Capture& c) {
  const YAML::Node frames = r.required(root, "frames", "capture.yaml");
  r.requireSeq(frames, "frames");
  if (frames.size() == 0) r.fail(frames, "frames is empty: a capture needs at least one frame");
  int previous_state = 0;
  for (const YAML::Node& f : frames) {
    const std::string name = "frame " + std::to_string(c.frames.size());
    r.requireMap(f, name);
    r.checkKeys(f, {"index", "state", "depth", "color", "mask", "time"}, name);
    CaptureFrameInfo info;
    const YAML::Node index = r.required(f, "index", name);
    info.index = r.intValue(index, name + " index", 0);
    if (info.index != static_cast<int>(c.frames.size()))
      r.fail(index, name + " has index " + std::to_string(info.index) + ": frames must be numbered 0, 1, 2, ... in order");
    const YAML::Node state = r.required(f, "state", name);
    info.state = r.intValue(state, name + " state", 0);
    if (info.state < previous_state)
      r.fail(state, name + " has state " + std::to_string(info.state) + " after state " +
                        std::to_string(previous_state) + ": states must not decrease");
    previous_state = info.state;
    info.depth = framePath(r, r.required(f, "depth", name), name + " depth image", c.root);
    if (f["color"]) info.color = framePath(r, f["color"], name + " colour image", c.root);
    if (f["mask"]) info.mask = framePath(r, f["mask"], name + " mask image", c.root);
    if (f["time"]) info.time = r.number(f["time"], name + " time");
    c.frames.push_back(info);
  }
}

void readActions(const Reader& r, const YAML::Node& root, Capture& c) {
  const YAML::Node actions = root["actions"];
  if (!actions) return;
  r.requireSeq(actions, "actions");
  const int states = c.stateCount();
  for (const YAML::Node& a : actions) {
    const std::string name = "action " + std::to_string(c.actions.size());
    r.requireMap(a, name);
    CaptureAction action;
    const YAML::Node after = r.required(a, "after_state", name);
    action.after_state = r.intValue(after, name + " after_state", 0);
    if (action.after_state + 1 >= states)
      r.fail(after, name + " after_state " + std::to_string(action.after_state) + ": no later state follows (the last "
                        "state is " + std::to_string(states - 1) + ")");
    action.type = r.text(r.required(a, "type", name), name + " type");
    if (action.type.empty()) r.fail(a, name + " has an empty type");
    for (const auto& kv : a) {
      if (!kv.first.IsScalar()) r.fail(kv.first, name + ": keys must be plain names");
      const std::string key = kv.first.Scalar();
      if (key == "after_state" || key == "type") continue;
      const YAML::Node& v = kv.second;
      double x = 0;
      if (Reader::numberText(v, &x)) {
        action.numbers[key] = {x};
      } else if (v.IsSequence()) {
        std::vector<double>& list = action.numbers[key];
        for (const YAML::Node& e : v) list.push_back(r.number(e, name + " " + key + " element"));
      } else if (v.IsScalar()) {
        action.text[key] = v.Scalar();
      } else {
        r.fail(v, name + " " + key + " must be a number, a list of numbers or a string" + Reader::found(v));
      }
    }
    c.actions.push_back(action);
  }
}

void readObjects(const Reader& r, const YAML::Node& root, Capture& c) {
  const YAML::Node objects = root["objects"];
  if (!objects) return;
  r.requireSeq(objects, "objects");
  std::set<std::string> ids;
  std::set<int> values;
  for (const YAML::Node& o : objects) {
    const std::string name = "object " + std::to_string(c.objects.size());
    r.requireMap(o, name);
    r.checkKeys(o, {"id", "mask_value", "symmetric"}, name);
    CaptureObject object;
    const YAML::Node id = r.required(o, "id", name);
    object.id = r.text(id, name + " id");
    if (object.id.empty()) r.fail(id, name + " has an empty id");
    if (!ids.insert(object.id).second) r.fail(id, "object id '" + object.id + "' appears twice");
    const YAML::Node mask = r.required(o, "mask_value", name);
    object.mask_value = static_cast<std::uint16_t>(r.integer(mask, name + " mask_value", 1, 65535));
    if (!values.insert(object.mask_value).second)
      r.fail(mask, "mask_value " + std::to_string(object.mask_value) + " is used by two objects");
    if (o["symmetric"]) object.symmetric = r.boolean(o["symmetric"], name + " symmetric");
    c.objects.push_back(object);
  }
}

void readGroundTruth(const Reader& r, const YAML::Node& root, Capture& c) {
  const YAML::Node gt = root["ground_truth"];
  if (!gt) return;
  r.requireMap(gt, "ground_truth");
  r.checkKeys(gt, {"poses"}, "ground_truth");
  const YAML::Node poses = gt["poses"];
  if (!poses) return;
  r.requireMap(poses, "ground_truth poses");
  const int states = c.stateCount();
  for (const auto& kv : poses) {
    const std::string id = r.text(kv.first, "ground_truth poses key");
    bool known = false;
    for (const CaptureObject& o : c.objects) known = known || o.id == id;
    if (!known) r.fail(kv.first, "ground-truth poses for '" + id + "', which is not listed in objects");
    const YAML::Node& list = kv.second;
    const std::string what = "ground-truth poses of '" + id + "'";
    r.requireSeq(list, what);
    if (static_cast<int>(list.size()) != states)
      r.fail(list, what + ": " + std::to_string(list.size()) + " poses for " + std::to_string(states) +
                       " states (one [x, y, z, qx, qy, qz, qw] per state)");
    std::vector<PoseVector>& out = c.ground_truth_poses[id];
    for (const YAML::Node& p : list) {
      const std::vector<double> v = r.numbers(p, what + " entry [x, y, z, qx, qy, qz, qw]", 7);
      PoseVector pose{};
      std::copy(v.begin(), v.end(), pose.begin());
      const double norm = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
      if (std::abs(norm - 1.0) > 1e-6)
        r.fail(p, what + ": quaternion (qx, qy, qz, qw) is not unit length (norm " + std::to_string(norm) + ")");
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
  const Reader r(file.string());
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::ParserException& e) {
    const std::string where = e.mark.is_null() ? file.string() : file.string() + ":" + std::to_string(e.mark.line + 1);
    throw InputError(where, "malformed YAML: " + oneLine(e.msg));
  } catch (const YAML::Exception& e) {
    throw InputError(file.string(), "cannot read: " + oneLine(e.msg));
  }
  if (!root.IsMap()) r.fail(root, "capture.yaml must be a mapping of keys (format, camera, frames, ...)");

  Capture c;
  c.root = file.parent_path().string();
  try {
    readFormat(r, root);
    r.checkKeys(root, {"format", "camera", "T_world_camera", "frames", "actions", "objects", "ground_truth"},
                "capture.yaml");
    readCamera(r, root, c);
    readTransform(r, root, c);
    readFrames(r, root, c);
    readActions(r, root, c);
    readObjects(r, root, c);
    readGroundTruth(r, root, c);
  } catch (const YAML::Exception& e) {  // a conversion the checks above did not foresee
    throw InputError(file.string(), "unexpected content: " + oneLine(e.msg));
  }
  return c;
}

}  // namespace tactex
