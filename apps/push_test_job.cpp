#include "push_test_job.hpp"

#include <tactex/models/statistics.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/footprint.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/planning/astar.hpp>
#include <tactex/planning/nlopt_planner.hpp>
#include <tactex/sim/simulated_robot.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <stdexcept>

namespace tactex {

namespace fs = std::filesystem;
using planning::Configuration;

std::string PushTestOptions::validate() const {
  if (out.empty()) return "--out is required";
  if (pushes < 1) return "--pushes must be at least 1";
  if (!(sample_spacing > 0.0)) return "sample_spacing must be positive";
  if (const std::string p = planner.validate(); !p.empty()) return "planner: " + p;
  return "";
}

namespace {

constexpr double kDeg = M_PI / 180.0;

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The oracle model: points on the object's true surface (posed) whose faces look at the camera,
/// projected on the table (world xy: the plane frame of a table at z = 0).
std::vector<Vec2> oraclePoints(const SceneObject& object, const Isometry3& T_world_object, const Vec3& camera,
                               double spacing, std::mt19937_64& rng) {
  const auto facing = [&](const Vec3& a, const Vec3&, const Vec3&, const Vec3& n) { return n.dot(camera - a) > 0.0; };
  std::vector<Vec2> out;
  for (const Vec3& p : sampleSurface(object.mesh, T_world_object, spacing, rng, facing)) out.push_back(p.head<2>());
  return out;
}

planning::PlanningProblem problemFor(const Scene& scene, const std::vector<Isometry3>& poses, size_t target,
                                     std::mt19937_64& rng, double spacing) {
  planning::PlanningProblem p;
  p.object = planning::computeFootprint(
      oraclePoints(scene.objects[target], poses[target], scene.camera.T_world_camera.translation(), spacing, rng));
  for (size_t i = 0; i < scene.objects.size(); ++i)
    if (i != target) p.obstacle_polygons.push_back(footprint(scene.objects[i].mesh, poses[i]));
  const Vec2 half = 0.5 * scene.table.size;
  p.table = {{-half.x(), -half.y()}, {half.x(), -half.y()}, {half.x(), half.y()}, {-half.x(), half.y()}};
  p.reach = {scene.robot.base, scene.robot.reach_min, scene.robot.reach_max};
  return p;
}

nlohmann::json number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

}  // namespace

namespace {

/// The planned pushes of every movable object of one scene, appended to `summary`.
void pushScene(const Scene& scene, const PushTestOptions& options, std::mt19937_64& rng, PushTestSummary& summary) {
  // The simulated robot re-runs a push MuJoCo diverges on with a smaller time step, and undoes it
  // when that fails too (simulated_robot.hpp).
  sim::SimulatedRobot world(scene);
  planning::PushGeometrySettings geometry;
  geometry.finger_radius = scene.robot.gripper.finger_radius;
  geometry.finger_gap = scene.robot.gripper.finger_gap;
  const auto planner = planning::makePlanner(options.planner);
  const planning::Reach reach{scene.robot.base, scene.robot.reach_min, scene.robot.reach_max};

  for (size_t target = 0; target < scene.objects.size(); ++target) {
    const SceneObject& object = scene.objects[target];
    if (object.is_static) continue;
    // Push heights as the scripted pushes use: a third of the object's height, within 1.5-5 cm.
    const Isometry3 T_world_object = world.objectPoses()[target];
    double top = 0.0;
    for (const Eigen::Vector3f& v : object.mesh.vertices) top = std::max(top, (T_world_object * v.cast<double>()).z());
    geometry.height = std::clamp(0.35 * top, 0.015, 0.05);
    bool failed = false;  // the simulation diverged on this object: on to the next
    for (int round = 0; round < options.pushes && !failed; ++round) {
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<Isometry3> poses = world.objectPoses();
      const planning::PlanningProblem problem = problemFor(scene, poses, target, rng, options.sample_spacing);
      PushRecord base;
      base.object = object.id;
      base.scene = scene.source;
      base.round = round;
      if (problem.object.status != planning::FootprintStatus::kOk) {
        base.type = "plan";
        base.status = std::string("footprint ") + planning::toString(problem.object.status);
        summary.pushes.push_back(base);
        break;
      }
      const planning::PotentialField field(problem, options.planner);
      const planning::SceneCollision collision(problem);
      const planning::PlanResult plan = planner->plan(field, collision);
      summary.seconds_planning += seconds(t0);
      ++summary.planned;
      if (plan.status != planning::PlanStatus::kOk) {
        base.type = "plan";
        base.status = planning::toString(plan.status);
        summary.pushes.push_back(base);
        break;
      }
      const Vec2 translation(plan.goal.x - plan.start.x, plan.goal.y - plan.start.y);
      // Both pushes of the plan: translate, then rotate the footprint where it then stands.
      for (const char* type : {"translate", "rotate"}) {
        PushRecord r = base;
        r.type = type;
        poses = world.objectPoses();
        const bool translate = std::string(type) == "translate";
        // The problem where the object now stands (after the translation, for the rotation).
        const planning::PlanningProblem here =
            translate ? problem : problemFor(scene, poses, target, rng, options.sample_spacing);
        const planning::Footprint& now = here.object;
        PushAction action;
        if (translate) {
          const planning::TranslationalPush p = planning::translationalPush(now, translation, geometry);
          if (!p.ok) {
            r.status = "not pushed: " + p.why;
            summary.pushes.push_back(r);
            continue;
          }
          action = p.action;
          r.planned_m = translation.norm();
        } else {
          if (now.status != planning::FootprintStatus::kOk) {
            r.status = "not pushed: no footprint";
            summary.pushes.push_back(r);
            continue;
          }
          const planning::RotationalPush p = planning::rotationalPush(now, plan.goal.theta, geometry);
          if (!p.ok) {
            r.status = "not pushed: " + p.why;
            summary.pushes.push_back(r);
            continue;
          }
          action = p.action;
          r.planned_deg = plan.goal.theta / kDeg;
        }
        action.target = object.id;
        // The planning's FCL scene serves the translation; the rotation's is built where the object now is.
        r.gripper_clearance_m = translate ? planning::gripperClearance(action, geometry, collision)
                                          : planning::gripperClearance(action, geometry, planning::SceneCollision(here));
        if (r.gripper_clearance_m < 0.0) {
          r.status = "not pushed: the fingers' path meets another object";
          summary.pushes.push_back(r);
          continue;
        }
        if (const std::string problem_text = checkAction(action, scene); !problem_text.empty()) {
          r.status = "not pushed: " + problem_text;
          summary.pushes.push_back(r);
          continue;
        }
        const auto tp = std::chrono::steady_clock::now();
        ExecutionReport outcome;
        const std::vector<Isometry3> before = world.objectPoses();
        try {
          outcome = world.execute(action);
        } catch (const std::runtime_error& e) {
          // MuJoCo diverged even with a smaller step (a known instability with the tall box, see
          // notebooks_docs/planning.md): recorded as failed; the robot has undone the push, and the
          // run goes on with the next object.
          summary.seconds_physics += seconds(tp);
          r.status = e.what();
          summary.pushes.push_back(r);
          ++summary.simulation_failures;
          std::cout << "  " << object.id << " push " << round + 1 << " " << type << ": " << r.status << "\n";
          failed = true;
          break;
        }
        const std::vector<Isometry3> after = world.objectPoses();
        summary.seconds_physics += seconds(tp);
        r.executed = true;
        ++summary.executed;
        r.status = toString(outcome.status);
        if (outcome.status == PushStatus::kTouchedStatic) ++summary.collisions;
        // The footprint's centre carried by the true motion.
        const Isometry3 motion = after[target] * before[target].inverse();
        const Vec3 c0(now.centre.x(), now.centre.y(), 0.0);
        const Vec2 moved = (motion * c0 - c0).head<2>();
        const double turn = std::remainder(yawOf(after[target]) - yawOf(before[target]), 2 * M_PI);
        r.executed_m = moved.norm();
        r.executed_deg = turn / kDeg;
        if (translate) {
          r.error = (moved - translation).norm();
          r.unwanted = std::abs(turn) / kDeg;
        } else {
          r.error = std::abs(turn - plan.goal.theta) / kDeg;
          r.unwanted = moved.norm();
        }
        const Vec2 centre_after = (motion * c0).head<2>();
        const double from_base = (centre_after - reach.base).norm();
        if (from_base < reach.min || from_base > reach.max) ++summary.out_of_reach;
        std::cout << "  " << object.id << " push " << round + 1 << " " << type << ": " << r.status << ", planned "
                  << (translate ? r.planned_m : r.planned_deg) << (translate ? " m" : " deg") << ", executed "
                  << (translate ? r.executed_m : r.executed_deg) << (translate ? " m" : " deg") << "\n";
        summary.pushes.push_back(r);
      }
    }
  }
}

}  // namespace

PushTestSummary runPushTest(const Scene& scene, const PushTestOptions& options) {
  return runPushTest(std::vector<Scene>{scene}, options);
}

PushTestSummary runPushTest(const std::vector<Scene>& scenes, const PushTestOptions& options) {
  if (const std::string p = options.validate(); !p.empty()) throw InputError("push-test: " + p);
  if (scenes.empty()) throw InputError("push-test: no scene to push");
  PushTestSummary summary;
  std::mt19937_64 rng(options.seed);
  for (const Scene& scene : scenes) {
    std::cout << "scene " << scene.source << "\n";
    pushScene(scene, options, rng, summary);
  }
  std::vector<double> te, tu, re, ru;
  for (const PushRecord& r : summary.pushes) {
    if (!r.executed || r.status != "ok") continue;
    if (r.type == "translate") {
      te.push_back(r.error);
      tu.push_back(r.unwanted);
    } else {
      re.push_back(r.error);
      ru.push_back(r.unwanted);
    }
  }
  summary.translate_median_error_m = median(te);
  summary.translate_median_unwanted_rot_deg = median(tu);
  summary.rotate_median_error_deg = median(re);
  summary.rotate_median_unwanted_trans_m = median(ru);

  nlohmann::json j;
  j["model"] = "oracle: the true mesh surface facing the camera, no noise (not perception's model)";
  j["planner"] = options.planner.kind;
  j["translate"] = {{"median_error_m", number(summary.translate_median_error_m)},
                    {"median_unwanted_rot_deg", number(summary.translate_median_unwanted_rot_deg)}};
  j["rotate"] = {{"median_error_deg", number(summary.rotate_median_error_deg)},
                 {"median_unwanted_trans_m", number(summary.rotate_median_unwanted_trans_m)}};
  j["collisions"] = summary.collisions;
  j["simulation_failures"] = summary.simulation_failures;
  j["out_of_reach"] = summary.out_of_reach;
  j["planned"] = summary.planned;
  j["executed"] = summary.executed;
  j["seconds"] = {{"planning", summary.seconds_planning}, {"physics", summary.seconds_physics}};
  for (const PushRecord& r : summary.pushes) {
    j["pushes"].push_back({{"scene", r.scene}, {"object", r.object}, {"round", r.round}, {"type", r.type}, {"status", r.status},
                           {"executed", r.executed},
                           {"planned", r.type == "rotate" ? number(r.planned_deg) : number(r.planned_m)},
                           {"executed_motion", r.type == "rotate" ? number(r.executed_deg) : number(r.executed_m)},
                           {"error", number(r.error)}, {"unwanted", number(r.unwanted)},
                           {"gripper_clearance_m", number(r.gripper_clearance_m)}});
  }
  writeFolderAtomically(options.out, "push_test.json", "push-test output", [&](const std::string& staging) {
    writeFileAtomically((fs::path(staging) / "push_test.json").string(),
                        [&](std::ostream& o) { o << j.dump(2) << "\n"; }, false);
  });
  return summary;
}

}  // namespace tactex
