#include "mjcf_builder.hpp"
#include "mjcf_text.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace tactex::sim::mjcf {

namespace {

/// True when the object collides as a MuJoCo primitive: a procedural box or cylinder without
/// pieces of its own (their meshes are centred on the primitive's frame; primitives collide
/// faster, and exactly).
bool isPrimitive(const SceneObject& object) {
  return object.convex_pieces.empty() &&
         (object.shape.type == ShapeSpec::Type::kBox || object.shape.type == ShapeSpec::Type::kCylinder);
}

/// The mesh collision pieces of an object: its convex pieces, or its whole mesh (MuJoCo takes the
/// hull); none for a primitive.
std::vector<const TriangleMesh*> pieces(const SceneObject& object) {
  std::vector<const TriangleMesh*> out;
  if (isPrimitive(object)) return out;
  for (const TriangleMesh& p : object.convex_pieces) out.push_back(&p);
  if (out.empty()) out.push_back(&object.mesh);
  return out;
}

/// The shape attributes of each collision geom of object i.
std::vector<std::string> collisionShapes(const SceneObject& object, size_t i) {
  std::ostringstream s;
  s << std::setprecision(9);
  if (isPrimitive(object) && object.shape.type == ShapeSpec::Type::kBox) {
    s << "type=\"box\" size=\"" << vec(object.shape.size / 2) << "\"";
    return {s.str()};
  }
  if (isPrimitive(object)) {
    s << "type=\"cylinder\" size=\"" << object.shape.radius << ' ' << object.shape.height / 2 << "\"";
    return {s.str()};
  }
  std::vector<std::string> out;
  for (size_t k = 0; k < pieces(object).size(); ++k)
    out.push_back("type=\"mesh\" mesh=\"" + objectGeomPrefix(i) + std::to_string(k) + "\"");
  return out;
}

double tallest(const Scene& scene) {
  double top = 0.0;
  for (const SceneObject& o : scene.objects) top = std::max(top, bounds(transformed(o.mesh, o.T_world_object)).max.z());
  return top;
}

}  // namespace

Eigen::Vector3d parkPosition(const Scene& scene, const PhysicsSettings& settings) {
  const double z = tallest(scene) + settings.clearance + scene.robot.gripper.finger_length;
  const PinholeCamera& camera = scene.camera;
  const Isometry3 T_camera_world = camera.T_world_camera.inverse();
  auto inView = [&](const Eigen::Vector3d& p_world) {
    const Vec3 p = T_camera_world * p_world;
    if (p.z() <= 0.0) return false;
    const Vec2 uv = camera.project(p);
    const double margin = 0.1 * camera.K.width;  // px: the fingers have size
    return uv.x() > -margin && uv.x() < camera.K.width + margin && uv.y() > -margin && uv.y() < camera.K.height + margin;
  };
  // Sideways from the base, nearest first, then straight up above it.
  const Vec2 base = scene.robot.base;
  for (double d = 0.0; d <= scene.robot.reach_max; d += 0.05)
    for (double side : {1.0, -1.0}) {
      const Eigen::Vector3d p(base.x() + side * d, base.y(), z);
      if (!inView(p)) return p;
    }
  for (double h = z; h < 3.0; h += 0.05)
    if (!inView({base.x(), base.y(), h})) return {base.x(), base.y(), h};
  return {base.x(), base.y(), 3.0};
}

std::string buildMjcf(const Scene& scene, const PhysicsSettings& settings) {
  const GripperSpec& g = scene.robot.gripper;
  std::ostringstream x;
  x << std::setprecision(9);
  x << "<mujoco model=\"tactex\">\n"
    // Elliptic friction cones with impratio > 1 keep resting and slowly pushed objects from creeping
    // (MuJoCo documentation, "Computation: friction cones"); multi-point convex collision gives a
    // mesh resting on the table slab several contacts instead of one it could pivot and sink on.
    << "  <option timestep=\"" << settings.timestep << "\" cone=\"elliptic\" impratio=\"10\" iterations=\"20\" tolerance=\"1e-6\" gravity=\"0 0 -9.81\">"
    << "<flag multiccd=\"enable\"/></option>\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    // Buffers for tabletop scenes (the tests use at most 21 contacts, 63 constraint rows and 3.2k
    // stack numbers): smaller than MuJoCo's defaults, so building a model per push stays cheap.
    // PhysicsWorld turns full contact or constraint buffers into errors; a stack overflow is fatal
    // in MuJoCo 2.2.2, hence the 60x margin on the stack.
    << "  <size njmax=\"1200\" nconmax=\"300\" nstack=\"200000\"/>\n"
    << "  <default><geom condim=\"3\" solref=\"0.01 1\" solimp=\"0.95 0.99 0.001\"/></default>\n"
    << "  <asset>\n";
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const auto ps = pieces(scene.objects[i]);
    for (size_t k = 0; k < ps.size(); ++k)
      x << "    <mesh name=\"" << objectGeomPrefix(i) << k << "\" vertex=\"" << vertexList(ps[k]->vertices) << "\"/>\n";
  }
  x << "  </asset>\n  <worldbody>\n";
  const TableSpec& t = scene.table;
  x << "    <geom name=\"table\" type=\"box\" size=\"" << t.size.x() / 2 << ' ' << t.size.y() / 2 << ' ' << t.thickness / 2
    << "\" pos=\"0 0 " << -t.thickness / 2 << "\" friction=\"" << t.friction << " 0.005 0.0001\"/>\n"
    // A floor well below the table catches whatever falls off it.
    << "    <geom name=\"floor\" type=\"plane\" size=\"5 5 0.1\" pos=\"0 0 -0.75\"/>\n";

  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    const auto shapes = collisionShapes(o, i);
    const std::string friction = std::to_string(o.friction) + " 0.005 0.0001";
    if (o.is_static) {  // fixed to the table: geoms of the world body
      for (size_t k = 0; k < shapes.size(); ++k)
        x << "    <geom name=\"" << objectGeomPrefix(i) << k << "\" " << shapes[k] << " pos=\"" << vec(o.T_world_object.translation()) << "\" quat=\"" << quat(o.T_world_object.linear())
          << "\" friction=\"" << friction << "\"/>\n";
      continue;
    }
    const MassProperties mp = massProperties(o.mesh, o.mass);
    const Mat3& I = mp.inertia;
    x << "    <body name=\"" << objectBody(i) << "\" pos=\"" << vec(o.T_world_object.translation()) << "\" quat=\""
      << quat(o.T_world_object.linear()) << "\">\n"
      << "      <freejoint/>\n"
      << "      <inertial pos=\"" << vec(mp.center) << "\" mass=\"" << o.mass << "\" fullinertia=\"" << I(0, 0) << ' '
      << I(1, 1) << ' ' << I(2, 2) << ' ' << I(0, 1) << ' ' << I(0, 2) << ' ' << I(1, 2) << "\"/>\n";
    for (size_t k = 0; k < shapes.size(); ++k)
      x << "      <geom name=\"" << objectGeomPrefix(i) << k << "\" " << shapes[k] << " friction=\"" << friction << "\"/>\n";
    x << "    </body>\n";
  }

  // The gripper: two vertical cylinder fingers side by side across the push direction (local y), on a
  // body that slides in x, y, z and turns about z, driven by force-limited position actuators. The
  // fingers have priority 1 so their own friction (0.3) holds in their contacts, not MuJoCo's
  // default of the larger of the two geoms'.
  const double offset = g.finger_gap / 2 + g.finger_radius;
  const double m = settings.gripper_mass;
  x << "    <body name=\"" << kGripperBody << "\" pos=\"0 0 0\">\n"
    << "      <joint name=\"" << kGripperJoints[0] << "\" type=\"slide\" axis=\"1 0 0\" damping=\"" << 2 * std::sqrt(settings.position_gain * m) << "\"/>\n"
    << "      <joint name=\"" << kGripperJoints[1] << "\" type=\"slide\" axis=\"0 1 0\" damping=\"" << 2 * std::sqrt(settings.position_gain * m) << "\"/>\n"
    << "      <joint name=\"" << kGripperJoints[2] << "\" type=\"slide\" axis=\"0 0 1\" damping=\"" << 2 * std::sqrt(settings.position_gain * m) << "\"/>\n"
    << "      <joint name=\"" << kGripperJoints[3] << "\" type=\"hinge\" axis=\"0 0 1\" damping=\"" << 2 * std::sqrt(settings.yaw_gain * 0.01) << "\"/>\n"
    << "      <inertial pos=\"0 0 0\" mass=\"" << m << "\" diaginertia=\"0.01 0.01 0.01\"/>\n";
  for (int side = 0; side < 2; ++side)
    x << "      <geom name=\"" << kFingers[side] << "\" type=\"cylinder\" size=\"" << g.finger_radius << ' ' << g.finger_length / 2
      << "\" pos=\"0 " << (side == 0 ? offset : -offset) << " 0\" friction=\"0.3 0.005 0.0001\" priority=\"1\"/>\n";
  x << "    </body>\n  </worldbody>\n  <actuator>\n";
  // x and y are motors: PhysicsWorld computes their force and limits its length to
  // max_push_force, so the limit holds in every push direction.
  for (int j = 0; j < 2; ++j) x << "    <motor name=\"act_" << kGripperJoints[j] << "\" joint=\"" << kGripperJoints[j] << "\"/>\n";
  for (int j = 2; j < 4; ++j) {
    const double kp = j == 3 ? settings.yaw_gain : settings.position_gain;
    // Lifting is not pushing: z may use 5x the push force limit (and carries the gripper's weight).
    const double limit = j == 3 ? settings.max_yaw_torque : 5 * scene.robot.max_push_force + m * 9.81;
    x << "    <position name=\"act_" << kGripperJoints[j] << "\" joint=\"" << kGripperJoints[j] << "\" kp=\"" << kp
      << "\" forcelimited=\"true\" forcerange=\"" << -limit << ' ' << limit << "\"/>\n";
  }
  x << "  </actuator>\n</mujoco>\n";
  return x.str();
}

}  // namespace tactex::sim::mjcf
