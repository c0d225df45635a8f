// Scene files (YAML, format "tactex-scene/1"): notebooks_docs/scene-format.md. yaml-cpp stays in
// this file. Every problem becomes one InputError line "FILE:LINE: KEY.PATH: problem".

#include <tactex/models/error.hpp>
#include <tactex/models/mesh_io.hpp>
#include <tactex/models/scene_io.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

namespace fs = std::filesystem;

namespace tactex {
namespace {

constexpr const char* kFormat = "tactex-scene/1";
constexpr double kPi = 3.14159265358979323846;
const Vec3 kDefaultCameraPosition(0.0, -0.9, 0.9);  // m, world frame
const Vec3 kDefaultLookAt(0.0, 0.0, 0.0);           // m, world frame

// ---- Values: YAML nodes that know where they came from ----------------------------------------

/// The text being read: its name for messages and the folder that mesh paths are relative to.
struct Source {
  std::string name;
  fs::path base_dir;
};

/// A YAML node with its key path (e.g. "objects[2].shape.size") and its 1-based line.
struct Value {
  YAML::Node node;
  std::string path;
  int line = 1;
  const Source* source = nullptr;

  /// A map entry's value; it is reported at its key's line (a block value starts below its key).
  Value child(const std::string& key, const YAML::Node& n, int key_line) const {
    return {n, path.empty() ? key : path + "." + key, key_line, source};
  }
  Value item(size_t i) const {
    const YAML::Node n = node[i];
    return {n, path + "[" + std::to_string(i) + "]", lineOf(n, line), source};
  }
  static int lineOf(const YAML::Node& n, int fallback) {
    const YAML::Mark mark = n.Mark();
    return mark.is_null() ? fallback : mark.line + 1;
  }
};

[[noreturn]] void fail(const Value& v, const std::string& problem) {
  std::string message = v.source->name + ":" + std::to_string(v.line) + ": ";
  if (!v.path.empty()) message += v.path + ": ";
  throw InputError(message + problem);
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

// ---- Scalars ------------------------------------------------------------------------------------

/// Plain (unquoted) scalars may be numbers or booleans; quoted ones are always strings.
bool isPlain(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }
bool isBoolean(const YAML::Node& n) { return isPlain(n) && (n.Scalar() == "true" || n.Scalar() == "false"); }

std::optional<double> parseNumber(const YAML::Node& n) {
  double d = 0.0;
  if (isPlain(n) && YAML::convert<double>::decode(n, d)) return d;
  return std::nullopt;
}

/// "a string", "a list of 2", ... for "expected X, got Y".
std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list of " + std::to_string(n.size());
  if (n.IsMap()) return "a map";
  if (isBoolean(n)) return "a boolean";
  if (parseNumber(n)) return "a number (" + n.Scalar() + ")";
  return "a string";
}

enum class Bound { kAny, kPositive, kNonNegative };

void checkBound(const Value& v, double x, Bound bound) {
  if (bound == Bound::kPositive && !(x > 0)) fail(v, "must be positive (got " + v.node.Scalar() + ")");
  if (bound == Bound::kNonNegative && !(x >= 0)) fail(v, "must not be negative (got " + v.node.Scalar() + ")");
}

double number(const Value& v, Bound bound = Bound::kAny) {
  const std::optional<double> x = parseNumber(v.node);
  if (!x) fail(v, "expected a number, got " + describe(v.node));
  if (!std::isfinite(*x)) fail(v, "must be finite (got " + v.node.Scalar() + ")");
  checkBound(v, *x, bound);
  return *x;
}

int integer(const Value& v, Bound bound = Bound::kAny) {
  const std::string& s = v.node.IsScalar() ? v.node.Scalar() : std::string();
  const size_t start = !s.empty() && (s[0] == '+' || s[0] == '-') ? 1 : 0;  // one optional sign
  const bool well_formed = isPlain(v.node) && s.size() > start && s.size() < 10 &&
                           s.find_first_not_of("0123456789", start) == std::string::npos;
  if (!well_formed) fail(v, "expected an integer, got " + describe(v.node));
  const int x = std::stoi(s);
  checkBound(v, x, bound);
  return x;
}

bool boolean(const Value& v) {
  if (!isBoolean(v.node)) fail(v, "expected true or false, got " + describe(v.node));
  return v.node.Scalar() == "true";
}

std::string text(const Value& v) {
  const bool is_string = v.node.IsScalar() && !(isPlain(v.node) && (isBoolean(v.node) || parseNumber(v.node)));
  if (!is_string) fail(v, "expected a string, got " + describe(v.node));
  if (v.node.Scalar().empty()) fail(v, "must not be empty");
  return v.node.Scalar();
}

/// One of a fixed set of names, e.g. a sensor model.
template <typename E>
E choice(const Value& v, const std::string& what, const std::vector<std::pair<std::string, E>>& options) {
  const std::string name = text(v);
  std::vector<std::string> names;
  for (const auto& [option, value] : options) {
    if (option == name) return value;
    names.push_back(option);
  }
  fail(v, "unknown " + what + " '" + name + "' (allowed: " + join(names) + ")");
}

// ---- Lists --------------------------------------------------------------------------------------

std::vector<Value> items(const Value& v, size_t n, const std::string& of_what) {
  if (!v.node.IsSequence() || v.node.size() != n)
    fail(v, "expected a list of " + std::to_string(n) + " " + of_what + ", got " + describe(v.node));
  std::vector<Value> out;
  for (size_t i = 0; i < n; ++i) out.push_back(v.item(i));
  return out;
}

template <int N>
Eigen::Matrix<double, N, 1> vector(const Value& v, Bound bound = Bound::kAny) {
  Eigen::Matrix<double, N, 1> x;
  const std::vector<Value> elements = items(v, N, "numbers");
  for (int i = 0; i < N; ++i) x[i] = number(elements[static_cast<size_t>(i)], bound);
  return x;
}

Rgb8 color(const Value& v) {
  int rgb[3] = {0, 0, 0};
  const std::vector<Value> elements = items(v, 3, "integers 0..255 (r, g, b)");
  for (size_t i = 0; i < 3; ++i) {
    rgb[i] = integer(elements[i]);
    if (rgb[i] < 0 || rgb[i] > 255) fail(elements[i], "must be in 0..255 (got " + elements[i].node.Scalar() + ")");
  }
  return {static_cast<std::uint8_t>(rgb[0]), static_cast<std::uint8_t>(rgb[1]), static_cast<std::uint8_t>(rgb[2])};
}

// ---- Maps: the key reader -----------------------------------------------------------------------

/// A YAML map read key by key. Rejects repeated keys, and keys outside the allowed set (given at
/// construction, or later with allow() when they depend on a value such as the shape type).
class Map {
 public:
  explicit Map(const Value& v) : self_(v) {
    if (!v.node.IsMap()) fail(v, "expected a map, got " + describe(v.node));
    for (const auto& entry : v.node) {
      const int key_line = Value::lineOf(entry.first, v.line);
      if (!isPlain(entry.first) || entry.first.Scalar().empty())
        fail({entry.first, v.path, key_line, v.source}, "keys must be plain names, got " + describe(entry.first));
      const std::string name = entry.first.Scalar();
      const Value value = v.child(name, entry.second, key_line);
      if (get(name)) fail(value, "duplicate key");
      entries_.push_back({name, key_line, value});
    }
  }
  Map(const Value& v, std::initializer_list<const char*> allowed) : Map(v) { allow(allowed); }

  void allow(std::initializer_list<const char*> allowed) const {
    const std::vector<std::string> names(allowed.begin(), allowed.end());
    for (const Entry& e : entries_)
      if (std::find(names.begin(), names.end(), e.key) == names.end())
        fail({e.value.node, e.value.path, e.key_line, e.value.source}, "unknown key (allowed: " + join(names) + ")");
  }

  std::optional<Value> get(const std::string& key) const {
    for (const Entry& e : entries_)
      if (e.key == key) return e.value;
    return std::nullopt;
  }
  Value require(const std::string& key) const {
    if (std::optional<Value> v = get(key)) return *v;
    fail(self_, "missing required key '" + key + "'");
  }
  /// The key's value, or the map itself when the key is absent: where to point a message at.
  Value where(const std::string& key) const { return get(key).value_or(self_); }

  // Optional keys with their defaults.
  double number(const std::string& key, double fallback, Bound bound = Bound::kAny) const {
    const std::optional<Value> v = get(key);
    return v ? tactex::number(*v, bound) : fallback;
  }
  int integer(const std::string& key, int fallback, Bound bound = Bound::kAny) const {
    const std::optional<Value> v = get(key);
    return v ? tactex::integer(*v, bound) : fallback;
  }
  bool boolean(const std::string& key, bool fallback) const {
    const std::optional<Value> v = get(key);
    return v ? tactex::boolean(*v) : fallback;
  }
  Rgb8 color(const std::string& key, Rgb8 fallback) const {
    const std::optional<Value> v = get(key);
    return v ? tactex::color(*v) : fallback;
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vector(const std::string& key, const Eigen::Matrix<double, N, 1>& fallback,
                                     Bound bound = Bound::kAny) const {
    const std::optional<Value> v = get(key);
    return v ? tactex::vector<N>(*v, bound) : fallback;
  }

 private:
  struct Entry {
    std::string key;
    int key_line;
    Value value;
  };
  Value self_;
  std::vector<Entry> entries_;
};

/// Fails unless `lower` < `upper` (e.g. min_range < max_range), at whichever key the file gives.
void checkOrder(const Map& m, const char* lower_key, double lower, const char* upper_key, double upper) {
  if (lower < upper) return;
  std::ostringstream got;
  got << " (got " << lower_key << " " << lower << ", " << upper_key << " " << upper << ")";
  if (m.get(upper_key)) fail(m.where(upper_key), std::string("must be greater than ") + lower_key + got.str());
  fail(m.where(lower_key), std::string("must be less than ") + upper_key + got.str());
}

// ---- Sections -----------------------------------------------------------------------------------

TableSpec readTable(const Value& v) {
  const Map m(v, {"size", "thickness", "friction", "color"});
  TableSpec table;
  table.size = m.vector<2>("size", table.size, Bound::kPositive);             // m
  table.thickness = m.number("thickness", table.thickness, Bound::kPositive);  // m
  table.friction = m.number("friction", table.friction, Bound::kNonNegative);
  table.color = m.color("color", table.color);
  return table;
}

/// The camera section; without it the default camera (intrinsics' defaults, the default view).
PinholeCamera readCamera(const std::optional<Value>& v) {
  PinholeCamera camera;
  if (!v) {
    camera.T_world_camera = lookAt(kDefaultCameraPosition, kDefaultLookAt);
    return camera;
  }
  const Map m(*v, {"width", "height", "fx", "fy", "cx", "cy", "position", "look_at"});
  Intrinsics& K = camera.K;
  K.width = m.integer("width", K.width, Bound::kPositive);     // pixels
  K.height = m.integer("height", K.height, Bound::kPositive);  // pixels
  K.fx = m.number("fx", K.fx, Bound::kPositive);               // pixels
  K.fy = m.number("fy", K.fy, Bound::kPositive);               // pixels
  K.cx = m.number("cx", K.cx);                                 // pixels
  K.cy = m.number("cy", K.cy);                                 // pixels
  if (const std::string problem = K.validate(); !problem.empty()) fail(*v, problem);
  const Vec3 position = m.vector<3>("position", kDefaultCameraPosition);  // m, world frame
  const Vec3 look_at = m.vector<3>("look_at", kDefaultLookAt);           // m, world frame
  try {
    camera.T_world_camera = lookAt(position, look_at);
  } catch (const std::invalid_argument& e) {
    fail(m.where("look_at"), e.what());
  }
  return camera;
}

SensorSpec readSensor(const Value& v) {
  using Model = SensorSpec::Model;
  using Noise = SensorSpec::Noise;
  const Map m(v, {"model", "baseline", "noise", "min_range", "max_range"});
  SensorSpec sensor;
  if (const auto model = m.get("model"))
    sensor.model = choice<Model>(*model, "sensor model", {{"structured_light", Model::kStructuredLight},
                                                          {"ideal", Model::kIdeal}});
  if (const auto noise = m.get("noise"))
    sensor.noise = choice<Noise>(*noise, "noise model", {{"kinect", Noise::kKinect}, {"none", Noise::kNone}});
  sensor.baseline = m.number("baseline", sensor.baseline, Bound::kPositive);     // m
  sensor.min_range = m.number("min_range", sensor.min_range, Bound::kPositive);  // m, z-depth
  sensor.max_range = m.number("max_range", sensor.max_range, Bound::kPositive);  // m, z-depth
  checkOrder(m, "min_range", sensor.min_range, "max_range", sensor.max_range);
  return sensor;
}

GripperSpec readGripper(const Value& v) {
  const Map m(v, {"finger_radius", "finger_gap", "finger_length"});
  GripperSpec gripper;
  gripper.finger_radius = m.number("finger_radius", gripper.finger_radius, Bound::kPositive);  // m
  gripper.finger_gap = m.number("finger_gap", gripper.finger_gap, Bound::kPositive);           // m
  gripper.finger_length = m.number("finger_length", gripper.finger_length, Bound::kPositive);  // m
  return gripper;
}

RobotSpec readRobot(const Value& v) {
  const Map m(v, {"base", "reach_min", "reach_max", "max_push_force", "gripper"});
  RobotSpec robot;
  robot.base = m.vector<2>("base", robot.base);                                       // m, world xy
  robot.reach_min = m.number("reach_min", robot.reach_min, Bound::kNonNegative);      // m
  robot.reach_max = m.number("reach_max", robot.reach_max, Bound::kPositive);         // m
  checkOrder(m, "reach_min", robot.reach_min, "reach_max", robot.reach_max);
  robot.max_push_force = m.number("max_push_force", robot.max_push_force, Bound::kPositive);  // N
  if (const auto gripper = m.get("gripper")) robot.gripper = readGripper(*gripper);
  return robot;
}

// ---- Objects ------------------------------------------------------------------------------------

/// A mesh path from the file, absolute (relative ones are relative to the scene file's folder).
std::string meshPath(const Value& v) {
  fs::path path(text(v));
  if (path.is_relative()) path = v.source->base_dir / path;
  path = path.lexically_normal();
  if (!fs::exists(path)) fail(v, "mesh file not found: " + path.string());
  return path.string();
}

/// Runs a mesh loader, turning its errors into errors at `v`.
template <typename Load>
auto loadAt(const Value& v, Load load) -> decltype(load()) {
  try {
    return load();
  } catch (const std::exception& e) {
    fail(v, e.what());
  }
}

void readSuperquadricExponents(const Value& v, ShapeSpec& shape) {
  const std::vector<Value> elements = items(v, 2, "numbers");
  for (int i = 0; i < 2; ++i) {
    const Value& element = elements[static_cast<size_t>(i)];
    shape.e[i] = number(element);
    if (!(shape.e[i] > 0 && shape.e[i] <= 4)) fail(element, "must be in (0, 4] (got " + element.node.Scalar() + ")");
  }
}

/// The shape and the meshes built from it: object.shape, object.mesh and, for the procedural
/// concave mug, object.convex_pieces.
void readShape(const Value& v, SceneObject& object) {
  using Type = ShapeSpec::Type;
  const Map m(v);
  ShapeSpec& shape = object.shape;
  shape.type = choice<Type>(m.require("type"), "shape type",
                            {{"box", Type::kBox}, {"cylinder", Type::kCylinder}, {"mug", Type::kMug},
                             {"superquadric", Type::kSuperquadric}, {"mesh", Type::kMesh}});
  switch (shape.type) {
    case Type::kBox:
      m.allow({"type", "size"});
      shape.size = vector<3>(m.require("size"), Bound::kPositive);  // m
      object.mesh = makeBox(shape.size);
      break;
    case Type::kCylinder:
      m.allow({"type", "radius", "height"});
      shape.radius = number(m.require("radius"), Bound::kPositive);  // m
      shape.height = number(m.require("height"), Bound::kPositive);  // m
      object.mesh = makeCylinder(shape.radius, shape.height);
      break;
    case Type::kMug: {
      m.allow({"type", "radius", "height", "wall", "handle"});
      shape.radius = number(m.require("radius"), Bound::kPositive);  // m, outer
      shape.height = number(m.require("height"), Bound::kPositive);  // m
      shape.wall = m.number("wall", shape.wall, Bound::kPositive);   // m, also the bottom's thickness
      shape.handle = m.boolean("handle", shape.handle);
      checkOrder(m, "wall", shape.wall, "radius", shape.radius);
      checkOrder(m, "wall", shape.wall, "height", shape.height);
      MugGeometry mug = makeMug(shape.radius, shape.height, shape.wall, shape.handle);
      object.mesh = std::move(mug.mesh);
      object.convex_pieces = std::move(mug.convex_pieces);
      break;
    }
    case Type::kSuperquadric:
      m.allow({"type", "a", "e"});
      shape.a = vector<3>(m.require("a"), Bound::kPositive);  // m, semi-axes
      if (const auto e = m.get("e")) readSuperquadricExponents(*e, shape);
      object.mesh = makeSuperquadric(shape.a, shape.e);
      break;
    case Type::kMesh: {
      m.allow({"type", "file", "scale"});
      const Value file = m.require("file");
      shape.file = meshPath(file);
      shape.scale = m.number("scale", shape.scale, Bound::kPositive);  // file units -> m
      object.mesh = loadAt(file, [&] { return loadMesh(shape.file, shape.scale); });
      break;
    }
  }
}

/// collision: hull (default) or {file: pieces.obj}, convex pieces scaled like a mesh shape.
void readCollision(const std::optional<Value>& v, SceneObject& object) {
  if (!v) return;
  if (v->node.IsMap()) {
    const Map m(*v, {"file"});
    const Value file = m.require("file");
    object.collision_file = meshPath(file);
    const double scale = object.shape.type == ShapeSpec::Type::kMesh ? object.shape.scale : 1.0;
    object.convex_pieces = loadAt(file, [&] { return loadMeshPieces(object.collision_file, scale); });
    return;
  }
  if (!v->node.IsScalar()) fail(*v, "expected hull or a map {file: ...}, got " + describe(v->node));
  const std::string name = text(*v);
  if (name != "hull") fail(*v, "unknown collision '" + name + "' (allowed: hull, or a map {file: ...})");
}

Pose2 readPose(const Value& v) {
  const Map m(v, {"x", "y", "yaw_deg"});
  Pose2 pose;
  pose.x = number(m.require("x"));                             // m
  pose.y = number(m.require("y"));                             // m
  pose.yaw = m.number("yaw_deg", 0.0) * kPi / 180.0;          // degrees in the file, rad here
  return pose;
}

SceneObject readObject(const Value& v, const std::vector<SceneObject>& earlier) {
  const Map m(v, {"id", "shape", "collision", "pose", "mass", "friction", "color", "symmetric", "static"});
  SceneObject object;
  const Value id = m.require("id");
  object.id = text(id);
  for (size_t j = 0; j < earlier.size(); ++j)
    if (earlier[j].id == object.id)
      fail(id, "duplicate id '" + object.id + "' (also objects[" + std::to_string(j) + "])");
  readShape(m.require("shape"), object);
  readCollision(m.get("collision"), object);
  object.rest = readPose(m.require("pose"));
  object.mass = m.number("mass", object.mass, Bound::kPositive);  // kg
  object.friction = m.number("friction", object.friction, Bound::kNonNegative);
  object.color = m.color("color", object.color);
  object.symmetric = m.boolean("symmetric", object.symmetric);
  object.is_static = m.boolean("static", object.is_static);
  object.T_world_object = fromPose2(object.rest, restingHeight(object.mesh, object.rest.yaw));
  return object;
}

std::vector<SceneObject> readObjects(const Value& v) {
  if (!v.node.IsSequence()) fail(v, "expected a list of objects, got " + describe(v.node));
  if (v.node.size() > std::numeric_limits<std::uint16_t>::max()) fail(v, "too many objects");
  std::vector<SceneObject> objects;
  for (size_t i = 0; i < v.node.size(); ++i) {
    objects.push_back(readObject(v.item(i), objects));
    objects.back().mask_value = static_cast<std::uint16_t>(i + 1);
  }
  return objects;
}

YAML::Node parseYaml(const std::string& yaml_text, const std::string& name) {
  try {
    return YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    const std::string line = e.mark.is_null() ? "" : ":" + std::to_string(e.mark.line + 1);
    throw InputError(name + line + ": malformed YAML: " + e.msg);
  }
}

}  // namespace

Scene parseScene(const std::string& yaml_text, const std::string& name, const std::string& base_dir) {
  const Source source{name, fs::absolute(base_dir.empty() ? fs::current_path() : fs::path(base_dir))};
  const YAML::Node document = parseYaml(yaml_text, name);
  const Value root{document, "", Value::lineOf(document, 1), &source};
  const Map m(root, {"format", "table", "camera", "sensor", "robot", "objects"});

  if (const auto format = m.get("format"); format && text(*format) != kFormat)
    fail(*format, "unsupported format '" + format->node.Scalar() + "' (this reader knows " + kFormat + ")");
  Scene scene;
  scene.source = name;
  if (const auto table = m.get("table")) scene.table = readTable(*table);
  scene.camera = readCamera(m.get("camera"));
  if (const auto sensor = m.get("sensor")) scene.sensor = readSensor(*sensor);
  if (const auto robot = m.get("robot")) scene.robot = readRobot(*robot);
  if (const auto objects = m.get("objects")) scene.objects = readObjects(*objects);

  if (const std::string problem = checkScene(scene); !problem.empty()) throw InputError(name, problem);
  return scene;
}

Scene loadScene(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path, "file not found");
  if (!fs::is_regular_file(path)) throw InputError(path, "not a regular file");
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad() || !in.is_open()) throw InputError(path, "cannot read file");
  return parseScene(text, path, fs::absolute(path).parent_path().string());
}

}  // namespace tactex
