// Scene files (YAML, format "tactex-scene/1"): notebooks_docs/scene-format.md. Checked with
// yaml_check: every problem becomes one InputError line "FILE:LINE: KEY.PATH: problem".

#include "yaml_check.hpp"

#include <tactex/models/error.hpp>
#include <tactex/models/mesh_io.hpp>
#include <tactex/models/scene_io.hpp>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

namespace fs = std::filesystem;

namespace tactex {
namespace {

using namespace yaml_check;

constexpr const char* kFormat = "tactex-scene/1";
constexpr double kPi = 3.14159265358979323846;
const Vec3 kDefaultCameraPosition(0.0, -0.9, 0.9);  // m, world frame
const Vec3 kDefaultLookAt(0.0, 0.0, 0.0);           // m, world frame

// ---- Scene-specific values ----------------------------------------------------------------------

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
  table.size = vector<2>(m.get("size"), table.size, Bound::kPositive);             // m
  table.thickness = m.number("thickness", table.thickness, Bound::kPositive);  // m
  table.friction = m.number("friction", table.friction, Bound::kNonNegative);
  table.color = color(m.get("color"), table.color);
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
  const Vec3 position = vector<3>(m.get("position"), kDefaultCameraPosition);  // m, world frame
  const Vec3 look_at = vector<3>(m.get("look_at"), kDefaultLookAt);           // m, world frame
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
  robot.base = vector<2>(m.get("base"), robot.base);                                       // m, world xy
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
  if (path.is_relative()) path = v.source->dir / path;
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
  object.color = color(m.get("color"), object.color);
  object.symmetric = m.boolean("symmetric", object.symmetric);
  object.is_static = m.boolean("static", object.is_static);
  object.T_world_object = fromPose2(object.rest, restingHeight(object, object.rest.yaw));
  return object;
}

std::vector<SceneObject> readObjects(const Value& v) {
  const std::vector<Value> list = items(v, "objects");
  if (list.size() > std::numeric_limits<std::uint16_t>::max()) fail(v, "too many objects");
  std::vector<SceneObject> objects;
  for (const Value& item : list) {
    objects.push_back(readObject(item, objects));
    objects.back().mask_value = static_cast<std::uint16_t>(objects.size());
  }
  return objects;
}

}  // namespace

Scene parseScene(const std::string& yaml_text, const std::string& name, const std::string& base_dir) {
  const fs::path dir = fs::absolute(base_dir.empty() ? fs::current_path() : fs::path(base_dir));
  const Value root = parse(yaml_text, {name, dir});
  if (root.node.IsMap() && root.node["format"] && root.node["format"].IsScalar() &&
      root.node["format"].Scalar() == "tactex-scene/2")
    fail(root, "a terrain scene (tactex-scene/2, rock sampling): use `tactex rocks`, not a table-top command");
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
  return parseScene(readFile(path), path, fs::absolute(path).parent_path().string());
}

}  // namespace tactex
