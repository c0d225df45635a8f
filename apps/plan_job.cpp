#include "plan_job.hpp"

#include <tactex/models/error.hpp>
#include <tactex/models/footprint.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/ply_io.hpp>
#include <tactex/models/scene_io.hpp>
#include <tactex/models/capture.hpp>
#include <tactex/perception/observation.hpp>
#include <tactex/planning/astar.hpp>
#include <tactex/planning/nlopt_planner.hpp>
#include <tactex/planning/push_geometry.hpp>
#include <tactex/planning/scene_problem.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

namespace tactex {

namespace fs = std::filesystem;
using json = nlohmann::json;
using planning::Configuration;

std::string PlanOptions::validate() const {
  if (track.empty()) return "a track folder is required";
  if (model.empty()) return "--model is required";
  if (out.empty()) return "--out is required";
  if (const std::string p = planner.validate(); !p.empty()) return "planner: " + p;
  return "";
}

namespace {

json readJson(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(path.string() + ": not valid JSON (" + e.what() + ")");
  }
}

Isometry3 matrixOf(const json& m, const std::string& where) {
  if (!m.is_array() || m.size() != 16) throw InputError(where + ": T_camera_obj is not a 4x4 row-major matrix");
  std::array<double, 16> a{};
  for (size_t k = 0; k < 16; ++k) a[k] = m[k].get<double>();
  return fromRowMajor(a);
}

/// The model's points in the camera frame at its last tracked state.
std::vector<Eigen::Vector3f> modelPoints(const fs::path& track, const json& model) {
  const std::string id = model.at("id").get<std::string>();
  const json& states = model.at("states");
  if (!states.is_array() || states.empty()) throw InputError((track / "track.json").string() + ": model " + id + " has no states");
  const Isometry3 T_camera_obj = matrixOf(states.back().at("T_camera_obj"), (track / "track.json").string());
  const std::vector<Eigen::Vector3f> obj = readPointsPly((track / "models" / (id + ".ply")).string()).points;
  std::vector<Eigen::Vector3f> out;
  out.reserve(obj.size());
  for (const Eigen::Vector3f& p : obj) out.push_back((T_camera_obj * p.cast<double>()).cast<float>());
  return out;
}

cv::Point pixel(const Vec2& p, const Vec2& origin, double scale, int height) {
  return {static_cast<int>(std::lround((p.x() - origin.x()) * scale)),
          height - 1 - static_cast<int>(std::lround((p.y() - origin.y()) * scale))};
}

void drawPolygon(cv::Mat& image, const std::vector<Vec2>& polygon, const Vec2& origin, double scale, const cv::Scalar& colour,
                 int thickness = 1) {
  if (polygon.size() < 2) return;
  std::vector<cv::Point> points;
  for (const Vec2& p : polygon) points.push_back(pixel(p, origin, scale, image.rows));
  cv::polylines(image, points, true, colour, thickness, cv::LINE_AA);
}

json pose(const Configuration& c) { return {{"x", c.x}, {"y", c.y}, {"theta_deg", c.theta * 180.0 / M_PI}}; }

json planJson(const planning::PlanResult& r) {
  json j = {{"status", planning::toString(r.status)}, {"seconds", r.seconds}, {"iterations", r.iterations}};
  if (r.status == planning::PlanStatus::kOk) {
    j["goal"] = pose(r.goal);
    j["goal_potential"] = r.goal_potential;
    j["path_free"] = r.path_free;
    j["goal_clearance_m"] = r.goal_clearance;
    j["path"] = json::array();
    for (const Configuration& c : r.path) j["path"].push_back(pose(c));
  }
  return j;
}

json actionJson(const PushAction& a, double clearance) {
  json j = {{"type", toString(a.type)}, {"height", a.height}, {"gripper_clearance_m", clearance}};
  if (a.type == PushAction::Type::kTranslate) {
    j["contact"] = {a.contact.x(), a.contact.y()};
    j["direction"] = {a.direction.x(), a.direction.y()};
    j["distance"] = a.distance;
  } else {
    j["contact"] = {a.contact.x(), a.contact.y()};
    j["center"] = {a.center.x(), a.center.y()};
    j["angle_deg"] = a.angle * 180.0 / M_PI;
    j["waypoints"] = json::array();
    for (const GripperWaypoint& w : a.waypoints) j["waypoints"].push_back({w.x, w.y, w.yaw});
  }
  return j;
}

/// The footprint moved by a translation (for the rotational push after the translational one).
planning::Footprint moved(planning::Footprint f, const Vec2& by) {
  for (Vec2& p : f.hull) p += by;
  f.centre += by;
  return f;
}

}  // namespace

PlanSummary planFromTrack(const PlanOptions& options) {
  if (const std::string p = options.validate(); !p.empty()) throw InputError("plan: " + p);
  const fs::path track(options.track);
  const std::string track_json = (track / "track.json").string();
  const json tj = readJson(track / "track.json");
  // The support plane (camera frame) as tracking found it.
  const json& plane = tj.contains("plane") ? tj["plane"] : json::object();
  if (plane.value("status", std::string()) != "ok" || !plane.contains("normal") || !plane.contains("d"))
    throw InputError(track_json + ": no support plane (status '" + plane.value("status", std::string("missing")) +
                     "'; track.json from an older tactex has none either: run `tactex track` again)");
  const Vec3 normal(plane["normal"][0].get<double>(), plane["normal"][1].get<double>(), plane["normal"][2].get<double>());
  const Isometry3 T_camera_plane = planning::planeFrame(normal, plane["d"].get<double>(), Vec3::UnitX());
  // The model, and the others as obstacles.
  const json* model = nullptr;
  std::string ids;
  for (const json& m : tj.at("models")) {
    ids += (ids.empty() ? "" : ", ") + m.at("id").get<std::string>();
    if (m.at("id") == options.model) model = &m;
  }
  if (!model) throw InputError(track_json + ": no model '" + options.model + "' (models: " + ids + ")");
  if (!model->value("movable", true)) throw InputError(track_json + ": model '" + options.model + "' is not movable");
  planning::PlanningProblem problem;
  const std::vector<Vec2> own = planning::projectToPlane(modelPoints(track, *model), T_camera_plane);
  problem.object = planning::computeFootprint(own);
  if (problem.object.status != planning::FootprintStatus::kOk)
    throw InputError(track_json + ": model '" + options.model + "' has no footprint (" + planning::toString(problem.object.status) + ")");
  for (const json& m : tj.at("models")) {
    if (&m == model) continue;
    const Polygon2 hull = convexHull(planning::projectToPlane(modelPoints(track, m), T_camera_plane));
    if (hull.size() >= 3) problem.obstacle_polygons.push_back(hull);
  }
  // The capture's last state: points above the plane that are not the model's, and the table.
  const Capture capture = readCapture(tj.at("capture").get<std::string>());
  const int last = capture.stateCount() - 1;
  if (last < 0) throw InputError(capture.root + ": the capture has no frames");
  std::vector<RgbdFrame> frames;
  for (const size_t i : capture.framesOfState(last)) frames.push_back(loadFrame(capture, i));
  std::vector<const RgbdFrame*> pointers;
  for (const RgbdFrame& f : frames) pointers.push_back(&f);
  const perception::Observation view = perception::observe(pointers, capture.camera(), last);
  planning::SceneObstacles scene_obstacles = planning::sceneObstacles(view.cloud, T_camera_plane, own);
  problem.obstacle_points = std::move(scene_obstacles.points);
  problem.table = std::move(scene_obstacles.support);
  if (problem.table.size() < 3) throw InputError(capture.root + ": the last state shows too little of the support plane");
  // The robot's reach: from the scene (world frame), else unlimited.
  std::string reach_source = "none given (--scene): unlimited";
  Vec2 table_centre = Vec2::Zero();
  for (const Vec2& p : problem.table) table_centre += p;
  table_centre /= static_cast<double>(problem.table.size());
  problem.reach = {table_centre, 0.0, 100.0};
  planning::PushGeometrySettings geometry;  // the scene's gripper, else the defaults
  if (!options.scene.empty()) {
    const Scene scene = loadScene(options.scene);
    geometry.finger_radius = scene.robot.gripper.finger_radius;
    geometry.finger_gap = scene.robot.gripper.finger_gap;
    const Isometry3 T_world_camera = capture.T_world_camera.value_or(scene.camera.T_world_camera);
    const Vec3 base = T_camera_plane.inverse() * (T_world_camera.inverse() * Vec3(scene.robot.base.x(), scene.robot.base.y(), 0.0));
    problem.reach = {base.head<2>(), scene.robot.reach_min, scene.robot.reach_max};
    reach_source = options.scene;
  }

  const planning::PotentialField field(problem, options.planner);
  const planning::SceneCollision collision(problem);
  const planning::PlanResult astar = planning::AStarPlanner().plan(field, collision);
  const planning::PlanResult nlopt = planning::NloptPlanner().plan(field, collision);
  const planning::PlanResult& chosen = options.planner.kind == "nlopt" ? nlopt : astar;
  PlanSummary summary{planning::toString(astar.status), planning::toString(nlopt.status), astar.seconds, nlopt.seconds, 0};

  json j;
  j["track"] = fs::absolute(track).string();
  j["model"] = options.model;
  j["frame"] = "support plane: origin on it, z along its normal towards the camera, x along the camera's x; metres";
  j["T_camera_plane"] = toRowMajor(T_camera_plane);
  j["footprint"] = {{"centre", {problem.object.centre.x(), problem.object.centre.y()}},
                    {"o1", {problem.object.o1.x(), problem.object.o1.y()}},
                    {"l1", problem.object.l1}, {"l2", problem.object.l2}, {"near_circular", problem.object.near_circular},
                    {"area_m2", problem.object.area}};
  j["obstacles"] = {{"points", problem.obstacle_points.size()}, {"models", problem.obstacle_polygons.size()}};
  j["reach"] = {{"source", reach_source}, {"base", {problem.reach.base.x(), problem.reach.base.y()}},
                {"min", problem.reach.min}, {"max", problem.reach.max}};
  j["potential"] = {{"min", field.minimum()}, {"max", field.maximum()}, {"seconds", field.seconds()}};
  j["planners"] = {{"astar", planJson(astar)}, {"nlopt", planJson(nlopt)}};
  j["planner"] = options.planner.kind;
  j["actions"] = json::array();
  std::vector<PushAction> actions;
  if (chosen.status == planning::PlanStatus::kOk) {
    const Vec2 translation(chosen.goal.x - chosen.start.x, chosen.goal.y - chosen.start.y);
    const planning::TranslationalPush t = planning::translationalPush(problem.object, translation, geometry);
    if (t.ok) actions.push_back(t.action);
    else j["not_pushed"].push_back("translate: " + t.why);
    const planning::RotationalPush r = planning::rotationalPush(moved(problem.object, t.ok ? translation : Vec2::Zero()),
                                                                chosen.goal.theta, geometry);
    if (r.ok) actions.push_back(r.action);
    else j["not_pushed"].push_back("rotate: " + r.why);
  }
  for (const PushAction& a : actions) j["actions"].push_back(actionJson(a, planning::gripperClearance(a, geometry, collision)));
  summary.actions = static_cast<int>(actions.size());

  // The picture: the potential at the chosen goal's theta slice (inadmissible: dark), obstacles,
  // table, reach, start and goal footprints, the A* path, the NLopt goal, the pushes.
  const double scale = 400.0;  // px per m
  const Vec2 origin = field.origin();
  const int W = static_cast<int>(std::ceil(field.nx() * field.cell() * scale)), H = static_cast<int>(std::ceil(field.ny() * field.cell() * scale));
  int gi = 0, gj = 0, k = 0;
  if (chosen.status == planning::PlanStatus::kOk) field.cellOf(chosen.goal, gi, gj, k);
  cv::Mat level(field.ny(), field.nx(), CV_8U, cv::Scalar(0)), mask(field.ny(), field.nx(), CV_8U, cv::Scalar(0));
  const double lo = field.minimum(), hi = std::max(field.maximum(), lo + 1e-9);
  for (int j2 = 0; j2 < field.ny(); ++j2)
    for (int i2 = 0; i2 < field.nx(); ++i2) {
      const size_t n = field.index(i2, j2, k);
      if (!field.admissible(n)) continue;
      mask.at<std::uint8_t>(field.ny() - 1 - j2, i2) = 1;
      level.at<std::uint8_t>(field.ny() - 1 - j2, i2) = static_cast<std::uint8_t>(255.0 * (hi - field.potential(n)) / (hi - lo));
    }
  cv::Mat colour, big, big_mask;
  cv::applyColorMap(level, colour, cv::COLORMAP_VIRIDIS);
  colour.setTo(cv::Scalar(40, 40, 40), mask == 0);
  cv::resize(colour, big, cv::Size(W, H), 0, 0, cv::INTER_NEAREST);
  for (const Vec2& p : problem.obstacle_points) cv::circle(big, pixel(p, origin, scale, H), 1, cv::Scalar(255, 255, 255), -1);
  for (const auto& polygon : problem.obstacle_polygons) drawPolygon(big, polygon, origin, scale, cv::Scalar(255, 255, 255), 2);
  drawPolygon(big, problem.table, origin, scale, cv::Scalar(255, 255, 0), 1);
  for (const double r : {problem.reach.min, problem.reach.max})
    if (r > 0.0 && r < 10.0) cv::circle(big, pixel(problem.reach.base, origin, scale, H), static_cast<int>(r * scale), cv::Scalar(0, 140, 255), 1, cv::LINE_AA);
  drawPolygon(big, problem.object.hull, origin, scale, cv::Scalar(255, 255, 255), 2);
  const auto footprintAt = [&](const Configuration& c) {
    return planning::transformPolygon(problem.object.hull, problem.object.centre, c.theta,
                                      Vec2(c.x, c.y) - problem.object.centre);
  };
  if (astar.status == planning::PlanStatus::kOk) {
    std::vector<cv::Point> path;
    for (const Configuration& c : astar.path) path.push_back(pixel({c.x, c.y}, origin, scale, H));
    cv::polylines(big, path, false, cv::Scalar(0, 255, 255), 2, cv::LINE_AA);
    drawPolygon(big, footprintAt(astar.goal), origin, scale, cv::Scalar(0, 255, 0), 2);
  }
  if (nlopt.status == planning::PlanStatus::kOk) drawPolygon(big, footprintAt(nlopt.goal), origin, scale, cv::Scalar(255, 0, 255), 2);
  const double w = 0.5 * geometry.finger_gap + geometry.finger_radius;
  for (const PushAction& a : actions) {
    const std::vector<GripperWaypoint> way = gripperWaypoints(a, geometry.finger_radius, 0.01);
    for (const GripperWaypoint& g : {way.front(), way.back()}) {
      const Vec2 across(-std::sin(g.yaw), std::cos(g.yaw));
      for (const double side : {1.0, -1.0})
        cv::circle(big, pixel(Vec2(g.x, g.y) + side * w * across, origin, scale, H),
                   std::max(2, static_cast<int>(geometry.finger_radius * scale)), cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
    }
    cv::circle(big, pixel(a.contact, origin, scale, H), 3, cv::Scalar(0, 0, 255), -1);
  }
  const std::string slice = std::to_string(static_cast<int>(std::lround(k * field.thetaStep() * 180.0 / M_PI)));
  cv::putText(big, "U at theta " + slice + " deg (bright: low, dark grey: inadmissible); white: object, obstacles",
              cv::Point(6, 14), cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::putText(big, "green: A* goal, yellow: its path; magenta: NLopt goal; red: fingers, push points; orange: reach",
              cv::Point(6, 28), cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);

  writeFolderAtomically(options.out, "plan.json", "plan output", [&](const std::string& staging) {
    writeFileAtomically((fs::path(staging) / "plan.json").string(), [&](std::ostream& o) { o << j.dump(2) << "\n"; }, false);
    std::vector<std::uint8_t> png;
    cv::imencode(".png", big, png);
    writeFileAtomically((fs::path(staging) / "plan.png").string(),
                        [&](std::ostream& o) { o.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size())); });
  });
  return summary;
}

}  // namespace tactex
