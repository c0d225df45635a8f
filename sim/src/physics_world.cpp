#include "mjcf_builder.hpp"
#include "mjcf_text.hpp"

#include <tactex/models/error.hpp>
#include <tactex/models/footprint.hpp>
#include <tactex/sim/physics.hpp>

#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <memory>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

namespace tactex::sim {

std::string PhysicsSettings::validate() const {
  if (!(timestep > 0.0 && timestep <= 0.01)) return "timestep must be in (0, 0.01] s";
  if (!(push_speed > 0.0 && transit_speed > 0.0)) return "speeds must be positive";
  if (!(position_gain > 0.0 && yaw_gain > 0.0 && max_yaw_torque > 0.0)) return "gains must be positive";
  if (!(gripper_mass > 0.0)) return "gripper_mass must be positive";
  if (!(blocked_time > 0.0 && settle_speed > 0.0 && max_settle_time > 0.0)) return "times must be positive";
  if (!(clearance >= 0.0 && path_sample > 0.0 && approach_setback >= 0.0))
    return "clearance and approach_setback must be >= 0, path_sample > 0";
  return "";
}

namespace {

/// A gripper target: finger-centre position (m) and yaw (rad).
using GripperTarget = std::array<double, 4>;  // x, y, z, yaw

double targetDistance(const GripperTarget& a, const GripperTarget& b) {
  // Yaw counts as the arc length of a point 5 cm from the axis.
  return std::hypot(std::hypot(a[0] - b[0], a[1] - b[1]), std::hypot(a[2] - b[2], 0.05 * (a[3] - b[3])));
}

GripperTarget lerp(const GripperTarget& a, const GripperTarget& b, double s) {
  GripperTarget out;
  for (int k = 0; k < 4; ++k) out[k] = a[k] + s * (b[k] - a[k]);
  return out;
}

/// The gripper's pose as a waypoint, yaw wrapped to (-pi, pi].
GripperWaypoint waypointOf(const GripperTarget& q) { return {q[0], q[1], std::remainder(q[3], 2 * M_PI)}; }

Isometry3 bodyPose(const mjData* d, int body) {
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
  const mjtNum* q = d->xquat + 4 * body;  // (w, x, y, z)
  T.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  return T;
}

}  // namespace

struct PhysicsWorld::Impl {
  Scene scene;
  PhysicsSettings settings;
  GripperTarget park{};
  std::vector<Isometry3> current;  // object poses between pushes
  double simulated = 0.0;          // s, over all pushes

  // The model of one push. Only the objects a push may move are free bodies; the others are frozen
  // into the world body for speed, and a push that touches a frozen object is run again with it
  // free (active-set simulation: the result is that of simulating everything).
  std::string xml;
  mjModel* model = nullptr;
  mjData* data = nullptr;
  std::vector<int> object_body;       // -1 for static and frozen objects
  std::map<int, size_t> frozen_geom;  // geom id -> object index, for frozen movable objects
  std::set<size_t> touched_frozen;
  std::array<int, 4> qpos{}, actuator{};
  bool xy_saturated = false;  // the last step's push force was at max_push_force
  std::array<int, 2> finger_geom{};
  std::set<int> static_geoms;
  GripperTarget target{};

  ~Impl() { release(); }

  void release() {
    if (data) mj_deleteData(data);
    if (model) mj_deleteModel(model);
    data = nullptr;
    model = nullptr;
  }

  /// Builds the model with the objects at `current`, free where `movable`, and the gripper parked.
  void build(const std::vector<bool>& movable) {
    release();
    Scene posed = scene;
    for (size_t i = 0; i < posed.objects.size(); ++i) {
      posed.objects[i].T_world_object = current[i];
      posed.objects[i].is_static = scene.objects[i].is_static || !movable[i];
    }
    xml = mjcf::buildMjcf(posed, settings);
    load(movable);
  }

  void load(const std::vector<bool>& movable) {
    std::string error;
    model = mjcf::loadMjcfText(xml, "tactex_scene.xml", error);
    if (!model) throw InputError(scene.source, "MuJoCo rejected the scene's model: " + error);
    data = mj_makeData(model);

    object_body.clear();
    frozen_geom.clear();
    static_geoms.clear();
    touched_frozen.clear();
    for (size_t i = 0; i < scene.objects.size(); ++i) {
      const bool is_static = scene.objects[i].is_static;
      if (is_static || !movable[i]) {
        object_body.push_back(-1);
        for (int g = 0; g < model->ngeom; ++g) {
          const char* n = mj_id2name(model, mjOBJ_GEOM, g);
          if (!n || std::string(n).rfind(mjcf::objectGeomPrefix(i), 0) != 0) continue;
          if (is_static) static_geoms.insert(g);
          else frozen_geom[g] = i;
        }
      } else {
        object_body.push_back(mj_name2id(model, mjOBJ_BODY, mjcf::objectBody(i).c_str()));
      }
    }
    for (int j = 0; j < 4; ++j) {
      const int joint = mj_name2id(model, mjOBJ_JOINT, mjcf::kGripperJoints[j]);
      qpos[j] = model->jnt_qposadr[joint];
      actuator[j] = mj_name2id(model, mjOBJ_ACTUATOR, (std::string("act_") + mjcf::kGripperJoints[j]).c_str());
    }
    for (int side = 0; side < 2; ++side) finger_geom[side] = mj_name2id(model, mjOBJ_GEOM, mjcf::kFingers[side]);

    for (int j = 0; j < 4; ++j) data->qpos[qpos[j]] = park[j];
    target = park;
    mj_forward(model, data);
  }

  GripperTarget gripper() const {
    return {data->qpos[qpos[0]], data->qpos[qpos[1]], data->qpos[qpos[2]], data->qpos[qpos[3]]};
  }

  void step() {
    // x, y: a proportional force towards the target, its length limited to max_push_force (the
    // joints' damping adds the derivative part).
    const double limit = scene.robot.max_push_force;
    Eigen::Vector2d force = settings.position_gain * Eigen::Vector2d(target[0] - data->qpos[qpos[0]], target[1] - data->qpos[qpos[1]]);
    xy_saturated = force.norm() > limit;
    if (xy_saturated) force *= limit / force.norm();
    data->ctrl[actuator[0]] = force.x();
    data->ctrl[actuator[1]] = force.y();
    // z, yaw: position actuators; feed-forward the gripper's weight so z holds the commanded height.
    data->ctrl[actuator[2]] = target[2] + settings.gripper_mass * 9.81 / settings.position_gain;
    data->ctrl[actuator[3]] = target[3];
    mj_step(model, data);
    // Anything moving that touches a frozen object: that object must be free in this push.
    for (int c = 0; c < data->ncon && !frozen_geom.empty(); ++c) {
      for (int g : {data->contact[c].geom1, data->contact[c].geom2}) {
        const auto it = frozen_geom.find(g);
        if (it != frozen_geom.end()) touched_frozen.insert(it->second);
      }
    }
  }

  bool fingerTouchesStatic() const {
    for (int c = 0; c < data->ncon; ++c) {
      const mjContact& con = data->contact[c];
      for (int side = 0; side < 2; ++side) {
        if ((con.geom1 == finger_geom[side] && static_geoms.count(con.geom2)) ||
            (con.geom2 == finger_geom[side] && static_geoms.count(con.geom1)))
          return true;
      }
    }
    return false;
  }

  double maxObjectSpeed() const {
    double fastest = 0.0;
    for (int body : object_body) {
      if (body < 0) continue;
      const int joint = model->body_jntadr[body];
      const mjtNum* v = data->qvel + model->jnt_dofadr[joint];
      // Linear speed of the body origin plus the rim speed of a 10 cm object turning.
      fastest = std::max(fastest, std::hypot(v[0], v[1], v[2]) + 0.1 * std::hypot(v[3], v[4], v[5]));
    }
    return fastest;
  }

  struct FollowResult {
    bool blocked = false;
    bool touched_static = false;
  };

  /// Moves the target along `path` at `speed`; with `pushing`, detects saturation (blocked) and
  /// records the gripper's path.
  FollowResult follow(const std::vector<GripperTarget>& path, double speed, bool pushing, PushOutcome& outcome) {
    FollowResult result;
    const double dt = model->opt.timestep;
    double saturated_for = 0.0;
    GripperTarget last_sample = gripper();
    if (pushing) outcome.gripper_path.push_back(waypointOf(last_sample));
    auto track = [&]() {
      step();
      ++outcome.steps;
      const GripperTarget q = gripper();
      if (pushing) {
        result.touched_static |= fingerTouchesStatic();
        saturated_for = xy_saturated ? saturated_for + dt : 0.0;
        if (saturated_for > settings.blocked_time) result.blocked = true;
        if (targetDistance(q, last_sample) >= settings.path_sample) {
          outcome.gripper_path.push_back(waypointOf(q));
          last_sample = q;
        }
      } else if (std::abs(target[2] - q[2]) > 0.01) {
        saturated_for += dt;  // the fingers landed on something on the way down
        if (saturated_for > settings.blocked_time) result.blocked = true;
      } else {
        saturated_for = 0.0;
      }
    };
    for (size_t k = 0; k + 1 < path.size() && !result.blocked; ++k) {
      const double length = targetDistance(path[k], path[k + 1]);
      const long steps = std::max(1L, static_cast<long>(std::ceil(length / (speed * dt))));
      for (long s = 1; s <= steps && !result.blocked; ++s) {
        target = lerp(path[k], path[k + 1], static_cast<double>(s) / static_cast<double>(steps));
        track();
      }
    }
    // Let the gripper catch up with the final target (at most 1 s).
    for (int s = 0; s < static_cast<int>(1.0 / dt) && !result.blocked; ++s) {
      if (targetDistance(gripper(), target) < 0.002) break;
      track();
    }
    if (pushing) outcome.gripper_path.push_back(waypointOf(gripper()));
    return result;
  }

  std::vector<Isometry3> poses() const {
    std::vector<Isometry3> out;
    for (size_t i = 0; i < scene.objects.size(); ++i)
      out.push_back(object_body[i] < 0 ? current[i] : bodyPose(data, object_body[i]));
    return out;
  }

  /// Objects the push may touch: footprints near the region the fingers sweep.
  std::vector<bool> activeSet(const std::vector<GripperTarget>& push) const {
    const GripperSpec& g = scene.robot.gripper;
    const double offset = g.finger_gap / 2 + g.finger_radius;
    std::vector<Vec2> fingers;
    for (const GripperTarget& p : push)
      for (double side : {-offset, offset})
        fingers.emplace_back(p[0] - side * std::sin(p[3]), p[1] + side * std::cos(p[3]));
    const Polygon2 sweep = convexHull(fingers);
    std::vector<bool> active(scene.objects.size(), false);
    for (size_t i = 0; i < scene.objects.size(); ++i)
      active[i] = !scene.objects[i].is_static &&
                  (!settings.freeze_distant_objects ||
                   polygonDistance(footprint(scene.objects[i].mesh, current[i]), sweep) < g.finger_radius + 0.02);
    return active;
  }

  void settle(PushOutcome& outcome) {
    const double dt = model->opt.timestep;
    double calm = 0.0;
    for (double t = 0.0; t < settings.max_settle_time; t += dt) {
      step();
      ++outcome.steps;
      calm = maxObjectSpeed() < settings.settle_speed ? calm + dt : 0.0;
      if (calm >= 0.1) break;
    }
  }
};

PhysicsWorld::PhysicsWorld(const Scene& scene, const PhysicsSettings& settings) : impl_(std::make_unique<Impl>()) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("PhysicsSettings: " + problem);
  impl_->scene = scene;
  impl_->settings = settings;
  const Eigen::Vector3d park = mjcf::parkPosition(scene, settings);
  impl_->park = {park.x(), park.y(), park.z(), M_PI / 2};
  for (const SceneObject& object : scene.objects) impl_->current.push_back(object.T_world_object);
  // Everything free once, to let the objects settle on the table.
  impl_->build(std::vector<bool>(scene.objects.size(), true));
  PushOutcome ignored;
  impl_->settle(ignored);
  impl_->current = impl_->poses();
  impl_->simulated = impl_->data->time;
}

PhysicsWorld::~PhysicsWorld() = default;

std::vector<Isometry3> PhysicsWorld::objectPoses() const { return impl_->poses(); }

GripperWaypoint PhysicsWorld::gripperPose() const { return waypointOf(impl_->gripper()); }
double PhysicsWorld::gripperHeight() const { return impl_->gripper()[2]; }
double PhysicsWorld::time() const { return impl_->simulated; }
const std::string& PhysicsWorld::mjcf() const { return impl_->xml; }

PushOutcome PhysicsWorld::execute(const PushAction& action) {
  if (const std::string problem = checkAction(action, impl_->scene); !problem.empty())
    throw InputError("push action: " + problem);
  const auto wall0 = std::chrono::steady_clock::now();
  Impl& w = *impl_;

  const GripperSpec& g = w.scene.robot.gripper;
  const std::vector<GripperWaypoint> way = gripperWaypoints(action, g.finger_radius);
  // Finger centres at the push height, but the finger tips at least 3 mm above the table.
  const double z_push = std::max(action.height, g.finger_length / 2 + 0.003);
  const double z_safe = w.park[2];
  // Come down a little behind the first contact, then push from there.
  const double back = w.settings.approach_setback;
  std::vector<GripperTarget> push{
      {way.front().x - back * std::cos(way.front().yaw), way.front().y - back * std::sin(way.front().yaw), z_push,
       way.front().yaw}};
  for (const GripperWaypoint& p : way) push.push_back({p.x, p.y, z_push, p.yaw});
  // Waypoint yaws are wrapped to (-pi, pi]; unwrap them from the parked yaw so the hinge turns the
  // short way at every step instead of a full turn where a path crosses +-pi.
  double yaw = w.park[3];
  for (GripperTarget& t : push) yaw = t[3] = yaw + std::remainder(t[3] - yaw, 2 * M_PI);
  const GripperTarget above_start{push.front()[0], push.front()[1], z_safe, push.front()[3]};

  PushOutcome outcome;
  Impl::FollowResult r;
  bool landed_on_something = false;
  for (std::vector<bool> movable = w.activeSet(push);;) {
    w.build(movable);
    outcome = PushOutcome{};
    outcome.poses_before = w.current;
    w.follow({w.gripper(), above_start}, w.settings.transit_speed, false, outcome);  // approach in the air
    r = w.follow({above_start, push.front()}, w.settings.transit_speed / 2, false, outcome);  // descend
    landed_on_something = r.blocked;
    if (!landed_on_something) r = w.follow(push, w.settings.push_speed, true, outcome);
    w.follow({w.gripper(), {w.gripper()[0], w.gripper()[1], z_safe, w.gripper()[3]}}, w.settings.transit_speed / 2,
             false, outcome);  // lift
    w.follow({w.gripper(), w.park}, w.settings.transit_speed, false, outcome);  // retract out of view
    w.settle(outcome);
    for (int warning : {mjWARN_CONTACTFULL, mjWARN_CNSTRFULL})
      if (w.data->warning[warning].number > 0)
        throw std::runtime_error("MuJoCo ran out of contact or constraint space in this push (scene '" +
                                 w.scene.source + "'): raise the buffers in mjcf_builder.cpp");
    for (int warning : {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC})
      if (w.data->warning[warning].number > 0)
        throw std::runtime_error("MuJoCo's simulation diverged in this push (scene '" + w.scene.source + "')");
    if (w.touched_frozen.empty()) break;
    for (size_t i : w.touched_frozen) movable[i] = true;  // run the push again with them free
  }
  outcome.poses_after = w.poses();
  outcome.simulated_seconds = w.data->time;
  w.current = outcome.poses_after;
  w.simulated += outcome.simulated_seconds;

  if (r.blocked) {
    outcome.status = PushStatus::kBlocked;
    outcome.landed = landed_on_something;
    outcome.detail = landed_on_something ? "the fingers landed on something on the way down"
                                         : "the gripper stopped: the push force limit was reached";
  } else if (r.touched_static) {
    outcome.status = PushStatus::kTouchedStatic;
    outcome.detail = "a finger touched an object fixed to the table";
  } else {
    const TableSpec& table = w.scene.table;
    for (size_t i = 0; i < w.scene.objects.size() && outcome.status == PushStatus::kOk; ++i) {
      const SceneObject& o = w.scene.objects[i];
      if (o.is_static) continue;
      const Vec3 c = outcome.poses_after[i] * objectCentroid(o);
      const Vec3 z_before = outcome.poses_before[i].linear().col(2), z_after = outcome.poses_after[i].linear().col(2);
      if (std::abs(c.x()) > table.size.x() / 2 || std::abs(c.y()) > table.size.y() / 2 || c.z() < 0.0) {
        outcome.status = PushStatus::kOffTable;
        outcome.detail = "'" + o.id + "' left the table";
      } else if (std::acos(std::clamp(z_before.dot(z_after), -1.0, 1.0)) > w.settings.tip_angle_deg * M_PI / 180.0) {
        outcome.status = PushStatus::kTipped;
        outcome.detail = "'" + o.id + "' tipped over";
      }
    }
  }
  outcome.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return outcome;
}

}  // namespace tactex::sim
