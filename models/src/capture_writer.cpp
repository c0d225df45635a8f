// CaptureWriter: writes a tactex-capture/1 folder into a staging folder and renames it into place.

#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <system_error>

namespace fs = std::filesystem;

namespace tactex {

namespace {

/// Shortest decimal text that reads back as exactly `x`, in a form both yaml-cpp and YAML 1.1
/// readers (PyYAML) take as a float: exponent forms always have a '.' in the mantissa.
std::string formatNumber(double x) {
  if (!std::isfinite(x)) throw std::invalid_argument("capture: non-finite number");
  char buffer[64];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, x);
    if (std::strtod(buffer, nullptr) == x) break;
  }
  std::string text(buffer);
  const size_t e = text.find('e');
  if (e != std::string::npos && text.find('.') == std::string::npos) text.insert(e, ".0");
  return text;
}

/// True when a plain scalar with this text would not read back as a string.
bool needsQuotes(const std::string& s) {
  if (s.empty()) return true;
  std::string lower;
  for (char c : s) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  static const std::set<std::string> kWords = {"true", "false", "yes", "no", "on",  "off",
                                               "y",    "n",     "null", "~",  ".inf", "-.inf",
                                               "+.inf", ".nan"};
  if (kWords.count(lower) != 0) return true;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  if (end != s.c_str() && *end == '\0') return true;  // looks like a number
  return std::isspace(static_cast<unsigned char>(s.front())) || std::isspace(static_cast<unsigned char>(s.back()));
}

YAML::Emitter& emitText(YAML::Emitter& out, const std::string& s) {
  if (needsQuotes(s)) out << YAML::DoubleQuoted;
  return out << s;
}

YAML::Emitter& emitNumbers(YAML::Emitter& out, const std::vector<double>& values) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double x : values) out << formatNumber(x);
  return out << YAML::EndSeq;
}

std::string frameName(const char* folder, int index) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%s/%06d.png", folder, index);
  return buffer;
}

std::string normalizedFolder(const std::string& folder) {
  if (folder.empty()) throw std::invalid_argument("CaptureWriter: empty folder name");
  fs::path p = fs::path(folder).lexically_normal();
  if (!p.has_filename()) p = p.parent_path();  // "out/cap/" -> "out/cap"
  if (p.empty() || p == "." || p == ".." || p.filename() == "..")
    throw std::invalid_argument("CaptureWriter: folder must name a new or capture folder: " + folder);
  return p.string();
}

std::string captureYaml(const Capture& c) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kCaptureFormat;

  out << YAML::Key << "camera" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "width" << YAML::Value << c.intrinsics.width;
  out << YAML::Key << "height" << YAML::Value << c.intrinsics.height;
  out << YAML::Key << "fx" << YAML::Value << formatNumber(c.intrinsics.fx);
  out << YAML::Key << "fy" << YAML::Value << formatNumber(c.intrinsics.fy);
  out << YAML::Key << "cx" << YAML::Value << formatNumber(c.intrinsics.cx);
  out << YAML::Key << "cy" << YAML::Value << formatNumber(c.intrinsics.cy);
  out << YAML::Key << "depth_scale" << YAML::Value << formatNumber(c.depth_scale);
  out << YAML::EndMap;

  if (c.T_world_camera) {
    const std::array<double, 16> m = toRowMajor(*c.T_world_camera);
    out << YAML::Key << "T_world_camera" << YAML::Value;
    emitNumbers(out, std::vector<double>(m.begin(), m.end()));
  }

  out << YAML::Key << "frames" << YAML::Value << YAML::BeginSeq;
  for (const CaptureFrameInfo& f : c.frames) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "index" << YAML::Value << f.index;
    out << YAML::Key << "state" << YAML::Value << f.state;
    out << YAML::Key << "depth" << YAML::Value << f.depth;
    if (!f.color.empty()) out << YAML::Key << "color" << YAML::Value << f.color;
    if (!f.mask.empty()) out << YAML::Key << "mask" << YAML::Value << f.mask;
    out << YAML::Key << "time" << YAML::Value << formatNumber(f.time);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;

  out << YAML::Key << "actions" << YAML::Value;
  if (c.actions.empty()) out << YAML::Flow;  // "actions: []"
  out << YAML::BeginSeq;
  for (const CaptureAction& a : c.actions) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "after_state" << YAML::Value << a.after_state;
    out << YAML::Key << "type" << YAML::Value;
    emitText(out, a.type);
    for (const auto& [key, values] : a.numbers) {
      out << YAML::Key << key << YAML::Value;
      if (values.size() == 1) out << formatNumber(values.front());
      else emitNumbers(out, values);
    }
    for (const auto& [key, value] : a.text) {
      out << YAML::Key << key << YAML::Value;
      emitText(out, value);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;

  if (!c.objects.empty()) {
    out << YAML::Key << "objects" << YAML::Value << YAML::BeginSeq;
    for (const CaptureObject& o : c.objects) {
      out << YAML::Flow << YAML::BeginMap;
      out << YAML::Key << "id" << YAML::Value;
      emitText(out, o.id);
      out << YAML::Key << "mask_value" << YAML::Value << static_cast<int>(o.mask_value);
      out << YAML::Key << "symmetric" << YAML::Value << YAML::TrueFalseBool << o.symmetric;
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }

  if (!c.ground_truth_poses.empty()) {
    out << YAML::Key << "ground_truth" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "poses" << YAML::Value << YAML::BeginMap;
    for (const auto& [id, poses] : c.ground_truth_poses) {
      out << YAML::Key;
      emitText(out, id);
      out << YAML::Value << YAML::BeginSeq;
      for (const PoseVector& p : poses) emitNumbers(out, std::vector<double>(p.begin(), p.end()));
      out << YAML::EndSeq;
    }
    out << YAML::EndMap << YAML::EndMap;
  }
  out << YAML::EndMap;
  if (!out.good()) throw std::logic_error("CaptureWriter: YAML emitter error: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

void writeTextFile(const std::string& text, const std::string& path) {
  writeFileAtomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace

CaptureWriter::CaptureWriter(const std::string& folder, const Intrinsics& intrinsics,
                             std::optional<Isometry3> T_world_camera, double depth_scale)
    : folder_(normalizedFolder(folder)) {
  const std::string problem = intrinsics.validate();
  if (!problem.empty()) throw std::invalid_argument("CaptureWriter: " + problem);
  if (!(std::isfinite(depth_scale) && depth_scale > 0))
    throw std::invalid_argument("CaptureWriter: depth_scale must be positive");
  if (T_world_camera) T_world_camera = fromRowMajor(toRowMajor(*T_world_camera));  // checks it is rigid

  capture_.intrinsics = intrinsics;
  capture_.depth_scale = depth_scale;
  capture_.T_world_camera = T_world_camera;

  const fs::path parent = fs::path(folder_).parent_path();
  std::error_code ec;
  if (!parent.empty()) fs::create_directories(parent, ec);
  if (ec) throw InputError(parent.string(), "cannot create folder: " + ec.message());
  staging_ = temporarySibling(folder_);
  fs::create_directory(staging_, ec);
  if (!ec) fs::create_directory(fs::path(staging_) / "depth", ec);
  if (ec) {
    std::error_code ignored;
    fs::remove_all(staging_, ignored);
    throw InputError(staging_, "cannot create staging folder: " + ec.message());
  }
  capture_.root = staging_;
}

CaptureWriter::~CaptureWriter() {
  if (committed_ || staging_.empty()) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);  // never throws
}

void CaptureWriter::addFrame(const RgbdFrame& frame, int state) {
  if (committed_) throw std::logic_error("CaptureWriter: addFrame after commit");
  const Intrinsics& K = capture_.intrinsics;
  const auto size = [](int w, int h) { return std::to_string(w) + "x" + std::to_string(h); };
  if (!frame.depth.sameSize(K.width, K.height))
    throw std::invalid_argument("CaptureWriter: frame is " + size(frame.depth.width, frame.depth.height) +
                                " pixels, intrinsics say " + size(K.width, K.height));
  if (!frame.status.sameSize(K.width, K.height))
    throw std::invalid_argument("CaptureWriter: frame status image size differs from its depth image");
  if (!frame.color.empty() && !frame.color.sameSize(K.width, K.height))
    throw std::invalid_argument("CaptureWriter: frame colour image size differs from the intrinsics");
  if (!frame.instance.empty() && !frame.instance.sameSize(K.width, K.height))
    throw std::invalid_argument("CaptureWriter: frame mask image size differs from the intrinsics");
  if (state < 0) throw std::invalid_argument("CaptureWriter: negative state");
  if (!capture_.frames.empty() && state < capture_.frames.back().state)
    throw std::invalid_argument("CaptureWriter: states must not decrease (state " + std::to_string(state) +
                                " after state " + std::to_string(capture_.frames.back().state) + ")");
  if (!std::isfinite(frame.time)) throw std::invalid_argument("CaptureWriter: non-finite frame time");

  CaptureFrameInfo info;
  info.index = static_cast<int>(capture_.frames.size());
  info.state = state;
  info.time = frame.time;
  const fs::path root(staging_);

  Image<std::uint16_t> depth(K.width, K.height, 0);
  for (size_t p = 0; p < depth.size(); ++p) {
    const double d = frame.depth.data[p];
    if (frame.status.data[p] != DepthStatus::kValid || !(d > 0) || !std::isfinite(d)) continue;
    const double units = std::round(d / capture_.depth_scale);
    depth.data[p] = units > 65535.0 ? 0 : static_cast<std::uint16_t>(units);  // overflow: no measurement
  }
  info.depth = frameName("depth", info.index);
  writePng16(depth, (root / info.depth).string());

  std::error_code ec;
  if (!frame.color.empty()) {
    fs::create_directories(root / "color", ec);
    info.color = frameName("color", info.index);
    writePngRgb(frame.color, (root / info.color).string());
  }
  if (!frame.instance.empty()) {
    fs::create_directories(root / "masks", ec);
    info.mask = frameName("masks", info.index);
    writePng16(frame.instance, (root / info.mask).string());
  }
  capture_.frames.push_back(info);
}

void CaptureWriter::addAction(const CaptureAction& action) {
  if (committed_) throw std::logic_error("CaptureWriter: addAction after commit");
  if (action.after_state < 0) throw std::invalid_argument("CaptureWriter: action with negative after_state");
  if (action.type.empty()) throw std::invalid_argument("CaptureWriter: action without a type");
  for (const auto& [key, values] : action.numbers) {
    if (key.empty() || key == "after_state" || key == "type" || action.text.count(key) != 0)
      throw std::invalid_argument("CaptureWriter: action key '" + key + "' is reserved or used twice");
    for (double x : values)
      if (!std::isfinite(x)) throw std::invalid_argument("CaptureWriter: action '" + key + "' is not finite");
  }
  for (const auto& [key, value] : action.text)
    if (key.empty() || key == "after_state" || key == "type")
      throw std::invalid_argument("CaptureWriter: action key '" + key + "' is reserved");
  capture_.actions.push_back(action);
}

void CaptureWriter::setObjects(const std::vector<CaptureObject>& objects) {
  std::set<std::string> ids;
  std::set<int> values;
  for (const CaptureObject& o : objects) {
    if (o.id.empty()) throw std::invalid_argument("CaptureWriter: object without an id");
    if (o.mask_value == 0) throw std::invalid_argument("CaptureWriter: object '" + o.id + "' has mask value 0");
    if (!ids.insert(o.id).second) throw std::invalid_argument("CaptureWriter: object id '" + o.id + "' twice");
    if (!values.insert(o.mask_value).second)
      throw std::invalid_argument("CaptureWriter: mask value " + std::to_string(o.mask_value) + " used twice");
  }
  capture_.objects = objects;
}

void CaptureWriter::setGroundTruthPoses(const std::map<std::string, std::vector<PoseVector>>& poses) {
  for (const auto& [id, list] : poses) {
    if (id.empty()) throw std::invalid_argument("CaptureWriter: ground-truth poses without an object id");
    for (const PoseVector& p : list) fromPoseVector(p);  // throws std::invalid_argument
  }
  capture_.ground_truth_poses = poses;
}

void CaptureWriter::commit() {
  if (committed_) throw std::logic_error("CaptureWriter: commit twice");
  const int states = capture_.stateCount();
  for (const auto& [id, list] : capture_.ground_truth_poses) {
    if (static_cast<int>(list.size()) != states)
      throw std::invalid_argument("CaptureWriter: object '" + id + "' has " + std::to_string(list.size()) +
                                  " ground-truth poses for " + std::to_string(states) + " states");
    bool known = false;
    for (const CaptureObject& o : capture_.objects) known = known || o.id == id;
    if (!known)
      throw std::invalid_argument("CaptureWriter: ground-truth poses for '" + id + "', which is not an object");
  }
  for (const CaptureAction& a : capture_.actions)
    if (a.after_state + 1 >= states)
      throw std::invalid_argument("CaptureWriter: action after state " + std::to_string(a.after_state) +
                                  ", but the last state is " + std::to_string(states - 1));

  writeTextFile(captureYaml(capture_), (fs::path(staging_) / "capture.yaml").string());

  publishFolder(staging_, folder_, "capture.yaml", "capture");
  committed_ = true;
  capture_.root = folder_;
}

}  // namespace tactex
