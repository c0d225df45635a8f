#include <tactex/models/footprint.hpp>
#include <tactex/models/scene.hpp>
#include <tactex/models/scene_io.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

namespace tactex {
namespace {

constexpr double kContactTolerance = 1e-4;  // m: touching footprints / a footprint flush with the table edge is fine
constexpr double kMinExtent = 1e-6;         // m: a mesh thinner than this along an axis is degenerate

std::string label(const Scene& scene, size_t i) {
  return "objects[" + std::to_string(i) + "] '" + scene.objects[i].id + "'";
}

std::string range(const char* axis, double lo, double hi) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << axis << " " << lo << ".." << hi;
  return out.str();
}

/// Problems of one object on its own (mesh, physical properties); "" when fine.
std::string objectProblem(const SceneObject& object) {
  if (object.id.empty()) return "id must not be empty";
  if (const std::string problem = object.mesh.validate(); !problem.empty()) return "mesh: " + problem;
  const Eigen::Vector3d extent = bounds(object.mesh).extent();
  for (int axis = 0; axis < 3; ++axis)
    if (!(extent[axis] > kMinExtent))
      return std::string("degenerate shape: zero extent along ") + "xyz"[axis];
  for (size_t p = 0; p < object.convex_pieces.size(); ++p)
    if (const std::string problem = object.convex_pieces[p].validate(); !problem.empty())
      return "convex piece " + std::to_string(p) + ": " + problem;
  if (!(object.mass > 0) || !std::isfinite(object.mass)) return "mass must be positive";
  if (!(object.friction >= 0) || !std::isfinite(object.friction)) return "friction must not be negative";
  if (!object.T_world_object.matrix().allFinite()) return "pose is not finite";
  return "";
}

std::string offTableProblem(const Polygon2& fp, const TableSpec& table) {
  const Vec2 half = table.size / 2.0;
  if (polygonInRectangle(fp, -half, half, kContactTolerance)) return "";
  Eigen::AlignedBox2d box;
  for (const Vec2& p : fp) box.extend(p);
  return "off the table (footprint " + range("x", box.min().x(), box.max().x()) + ", " +
         range("y", box.min().y(), box.max().y()) + " m; table " +
         range("x", -half.x(), half.x()) + ", " + range("y", -half.y(), half.y()) + " m)";
}

}  // namespace

const char* toString(ShapeSpec::Type type) {
  switch (type) {
    case ShapeSpec::Type::kBox: return "box";
    case ShapeSpec::Type::kCylinder: return "cylinder";
    case ShapeSpec::Type::kMug: return "mug";
    case ShapeSpec::Type::kSuperquadric: return "superquadric";
    case ShapeSpec::Type::kMesh: return "mesh";
  }
  return "unknown";
}

const SceneObject* Scene::find(const std::string& id) const {
  const auto it = std::find_if(objects.begin(), objects.end(), [&](const SceneObject& o) { return o.id == id; });
  return it == objects.end() ? nullptr : &*it;
}

double restingHeight(const TriangleMesh& mesh, double /*yaw*/) {
  // A rotation about z leaves every z unchanged: the lowest vertex is the same for any yaw.
  if (mesh.vertices.empty()) return 0.0;
  float min_z = std::numeric_limits<float>::infinity();
  for (const Eigen::Vector3f& v : mesh.vertices) min_z = std::min(min_z, v.z());
  return -static_cast<double>(min_z);
}

double restingHeight(const SceneObject& object, double yaw) {
  if (object.convex_pieces.empty()) return restingHeight(object.mesh, yaw);
  double height = -std::numeric_limits<double>::infinity();
  for (const TriangleMesh& piece : object.convex_pieces) height = std::max(height, restingHeight(piece, yaw));
  return height;
}

void restAtSpot(SceneObject& object, const Pose2& spot) {
  object.rest = spot;
  const Aabb box = bounds(object.mesh);
  const Eigen::Vector2d offset = Eigen::Rotation2Dd(spot.yaw) * (0.5 * (box.min + box.max)).head<2>();
  Pose2 pose = spot;
  pose.x -= offset.x();
  pose.y -= offset.y();
  object.T_world_object = fromPose2(pose, restingHeight(object, pose.yaw));
}

Eigen::Vector3d objectCentroid(const SceneObject& object) { return centroid(object.mesh); }

std::string checkScene(const Scene& scene) {
  std::set<std::string> ids;
  std::vector<Polygon2> footprints;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& object = scene.objects[i];
    if (const std::string problem = objectProblem(object); !problem.empty()) return label(scene, i) + ": " + problem;
    if (!ids.insert(object.id).second) return label(scene, i) + ": duplicate id";
    footprints.push_back(footprint(object.mesh, object.T_world_object));
    if (const std::string problem = offTableProblem(footprints[i], scene.table); !problem.empty())
      return label(scene, i) + ": " + problem;
    for (size_t j = 0; j < i; ++j)
      if (convexPolygonsIntersect(footprints[i], footprints[j], kContactTolerance))
        return label(scene, i) + ": overlaps " + label(scene, j) + " (footprints intersect)";
  }
  return "";
}

}  // namespace tactex
