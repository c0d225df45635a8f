#pragma once
// The scene: table, camera, sensor, robot and objects, as a scene file (YAML) describes it.
// File format: notebooks_docs/scene-format.md, schema: schemas/tactex-scene-1.schema.json.

#include <tactex/models/camera.hpp>
#include <tactex/models/image.hpp>
#include <tactex/models/mesh.hpp>
#include <tactex/models/pose.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tactex {

struct TableSpec {
  Eigen::Vector2d size{1.2, 0.8};  // m, top surface at z = 0 centred at the origin
  double thickness = 0.04;         // m, the slab below the top
  double friction = 0.5;           // Coulomb coefficient
  Rgb8 color{150, 120, 90};
};

struct SensorSpec {
  enum class Model { kStructuredLight, kIdeal } model = Model::kStructuredLight;
  enum class Noise { kKinect, kNone } noise = Noise::kKinect;
  double baseline = 0.075;  // m, projector offset along the camera's +x axis
  double min_range = 0.5;   // m, z-depth
  double max_range = 3.5;   // m, z-depth
};

struct GripperSpec {
  double finger_radius = 0.008;  // m
  double finger_gap = 0.05;      // m, opening between the fingers
  double finger_length = 0.05;   // m
};

struct RobotSpec {
  Eigen::Vector2d base{0.0, -0.55};  // m, world xy of the arm's base
  double reach_min = 0.25;           // m, from the base
  double reach_max = 0.85;           // m
  double max_push_force = 20.0;      // N
  GripperSpec gripper;
};

struct ShapeSpec {
  enum class Type { kBox, kCylinder, kMug, kSuperquadric, kMesh } type = Type::kBox;
  Eigen::Vector3d size{0.1, 0.1, 0.1};  // box: m
  double radius = 0.04;                 // cylinder, mug: m
  double height = 0.1;                  // cylinder, mug: m
  double wall = 0.005;                  // mug: m
  bool handle = true;                   // mug
  Eigen::Vector3d a{0.05, 0.05, 0.05};  // superquadric semi-axes, m
  Eigen::Vector2d e{1.0, 1.0};          // superquadric exponents
  std::string file;                     // mesh: absolute path (resolved against the scene file)
  double scale = 1.0;                   // mesh
};

const char* toString(ShapeSpec::Type type);

struct SceneObject {
  std::string id;
  ShapeSpec shape;
  TriangleMesh mesh;                        // visual mesh, object (mesh) frame
  std::vector<TriangleMesh> convex_pieces;  // collision; empty means "convex hull of mesh"
  std::string collision_file;               // where convex_pieces came from, if a file
  Pose2 rest;                               // pose as given in the file (resting on the table)
  Isometry3 T_world_object = Isometry3::Identity();
  double mass = 0.2;      // kg
  double friction = 0.5;  // Coulomb coefficient
  Rgb8 color{200, 200, 200};
  bool symmetric = false;  // rotation about the vertical axis is unobservable
  bool is_static = false;  // fixed to the table
  std::uint16_t mask_value = 0;  // instance mask value, 1..N in file order
};

struct Scene {
  std::string source;  // file it was read from ("" for built in code)
  TableSpec table;
  PinholeCamera camera;
  SensorSpec sensor;
  RobotSpec robot;
  std::vector<SceneObject> objects;

  const SceneObject* find(const std::string& id) const;
};

/// Height z at which a mesh posed with `yaw` rests on the table (its lowest vertex at z = 0).
double restingHeight(const TriangleMesh& mesh, double yaw);
/// The same for an object: what touches the table is its collision geometry, so the lowest vertex
/// of its convex pieces, or of its mesh when it has none (a scanned visual mesh may hang below its
/// collision pieces by millimetres).
double restingHeight(const SceneObject& object, double yaw);

/// Rests `object` on the table with its mesh's bounding box centred on `spot` (yaw as given),
/// whatever the mesh's own origin: sets rest and T_world_object.
void restAtSpot(SceneObject& object, const Pose2& spot);

/// Object-frame centroid of the object's mesh (the point pose errors are measured at).
Eigen::Vector3d objectCentroid(const SceneObject& object);

}  // namespace tactex
