#include "rocks_job.hpp"

#include "rocks_pictures.hpp"

#include <tactex/experiments/rock_cycle.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/preview.hpp>
#include <tactex/models/statistics.hpp>
#include <tactex/models/terrain_io.hpp>
#include <tactex/sim/rock_site.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using nlohmann::json;

namespace tactex {

std::string RocksOptions::validate() const {
  if (scene.empty()) return "--scene is required";
  if (out.empty()) return "--out is required";
  if (stage != "perception" && stage != "cycle") return "unknown --stage '" + stage + "' (perception, cycle)";
  if (terrains < 1) return "--terrains must be at least 1";
  if (model != "superquadric" && model != "surface") return "unknown --model '" + model + "' (superquadric, surface)";
  if (!solvers::superquadricErrorFromString(fit_error))
    return "unknown --fit-error '" + fit_error + "' (paper, solina-bajcsy, radial)";
  if (footprint_stride < 0) return "--footprint-stride must be >= 0 (0: no footprints)";
  return "";
}

namespace {

json vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
json optionalMetric(double v) { return v >= 0.0 && std::isfinite(v) ? json(v) : json(nullptr); }

double fraction(int num, int den) { return den > 0 ? static_cast<double>(num) / den : 0.0; }

/// The grasp scores; a single terrain's also say why its cycle stopped.
json graspJson(const RocksSummary& s, const char* stop = nullptr) {
  json j = {{"graspable", s.grasp_graspable}, {"attempted", s.grasp_attempted}, {"succeeded", s.grasp_succeeded},
            {"success_rate", s.grasp_graspable > 0 ? json(fraction(s.grasp_succeeded, s.grasp_graspable)) : json(nullptr)},
            {"grasps", s.grasps}, {"holding", s.holding}, {"lifted_rocks", s.lifted_rocks}};
  if (stop) j["stop"] = stop;
  return j;
}

json timeJson(const RocksSummary& s) {
  return {{"perception", s.perception_s}, {"planning", s.planning_s}, {"physics_wall", s.physics_wall_s},
          {"physics_simulated", s.physics_sim_s},
          {"cycle_excluding_physics_per_grasp", s.grasps > 0 ? json((s.perception_s + s.planning_s) / s.grasps) : json(nullptr)}};
}

RocksSummary runTerrain(const RocksOptions& options);

/// Several terrains, seeds seed, seed + 1, ...: each in terrains/seed_K/, the pooled scores beside.
RocksSummary runTerrains(const RocksOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t first = options.seed ? *options.seed : loadTerrainScene(options.scene).seed;
  RocksSummary pooled;
  json terrains = json::array();
  writeFolderAtomically(options.out, "summary.json", "rocks output", [&](const std::string& staging) {
    for (int k = 0; k < options.terrains; ++k) {
      RocksOptions one = options;
      one.terrains = 1;
      one.seed = first + static_cast<std::uint64_t>(k);
      one.pictures = options.pictures && k == 0;  // pictures of the first terrain only
      one.out = (fs::path(staging) / "terrains" / ("seed_" + std::to_string(*one.seed))).string();
      const RocksSummary r = runTerrain(one);
      pooled.rocks += r.rocks, pooled.graspable += r.graspable, pooled.graspable_detected += r.graspable_detected;
      pooled.starts += r.starts, pooled.detections += r.detections, pooled.detections_matched += r.detections_matched;
      pooled.perception_s += r.perception_s, pooled.planning_s += r.planning_s;
      pooled.physics_wall_s += r.physics_wall_s, pooled.physics_sim_s += r.physics_sim_s;
      pooled.grasp_graspable += r.grasp_graspable, pooled.grasp_attempted += r.grasp_attempted;
      pooled.grasp_succeeded += r.grasp_succeeded, pooled.grasps += r.grasps, pooled.holding += r.holding;
      pooled.lifted_rocks += r.lifted_rocks;
      for (const auto& [from, to] : {std::pair{&r.ious, &pooled.ious}, std::pair{&r.size_errors, &pooled.size_errors},
                                     std::pair{&r.size_errors_full_view, &pooled.size_errors_full_view},
                                     std::pair{&r.center_errors, &pooled.center_errors},
                                     std::pair{&r.surface_distances, &pooled.surface_distances}})
        to->insert(to->end(), from->begin(), from->end());
      json t = {{"seed", *one.seed}, {"rocks", r.rocks}, {"graspable", r.graspable},
                {"graspable_detected", r.graspable_detected}, {"detections", r.detections},
                {"matched", r.detections_matched}, {"folder", "terrains/seed_" + std::to_string(*one.seed)}};
      if (options.stage == "cycle")
        t["grasp"] = {{"graspable", r.grasp_graspable}, {"attempted", r.grasp_attempted}, {"succeeded", r.grasp_succeeded},
                      {"grasps", r.grasps}};
      terrains.push_back(t);
    }
    pooled.recall = fraction(pooled.graspable_detected, pooled.graspable);
    pooled.precision = fraction(pooled.detections_matched, pooled.detections);
    pooled.contour_iou_median = median(pooled.ious);
    pooled.size_error_median = median(pooled.size_errors);
    pooled.size_error_full_view_median = median(pooled.size_errors_full_view);
    pooled.center_error_median = median(pooled.center_errors);
    pooled.surface_distance_median = pooled.surface_distances.empty() ? -1.0 : median(pooled.surface_distances);
    pooled.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    json j = {{"scene", options.scene}, {"seeds", {first, first + static_cast<std::uint64_t>(options.terrains) - 1}},
              {"stage", options.stage},
              {"detection", {{"recall", pooled.recall}, {"precision", pooled.precision}, {"graspable", pooled.graspable},
                             {"graspable_detected", pooled.graspable_detected}, {"detections", pooled.detections},
                             {"matched", pooled.detections_matched}}},
              {"contour_iou_median", pooled.contour_iou_median},
              {"model", options.model},
              {"surface_distance_median_m", optionalMetric(pooled.surface_distance_median)},
              {"fit", {{"size_error_median", pooled.size_error_median}, {"center_error_median_m", pooled.center_error_median},
                       {"size_error_full_view_median", pooled.size_error_full_view_median},
                       {"error_function", options.fit_error}, {"footprint_stride", options.footprint_stride},
                       {"enclose_points", options.enclose_points}}},
              {"terrains", terrains},
              {"perception_s", pooled.perception_s},
              {"time_split_s", timeJson(pooled)},
              {"wall_time_s", pooled.wall_time_s}};
    if (options.stage == "cycle") j["grasp"] = graspJson(pooled);
    writeFileAtomically((fs::path(staging) / "summary.json").string(), [&](std::ostream& out) { out << j.dump(2) << "\n"; }, false);
  });
  return pooled;
}

json detectionsJson(const experiments::RockPerceptionResult& result, const experiments::RockPerceptionScores& scores,
                    const TerrainScene& scene, RocksSummary& summary) {
  json detections = json::array();
  for (size_t k = 0; k < result.detections.size(); ++k) {
    const experiments::RockDetection& d = result.detections[k];
    const experiments::DetectionScore& ds = scores.detections[k];
    const solvers::Superquadric& q = d.fit.superquadric;
    const Eigen::AngleAxisd aa(q.T_world_sq.linear());
    json j = {{"start", {d.start.u, d.start.v}}, {"start_source", perception::toString(d.start.source)},
              {"contour", {{"status", perception::toString(d.contour.status)}, {"iterations", d.contour.iterations},
                           {"pixels", d.contour.points.size()}}},
              {"region_pixels", std::count(d.region.data.begin(), d.region.data.end(), 1)},
              {"superquadric", {{"status", solvers::toString(d.fit.status)}, {"a_m", vec3(q.a)},
                                {"fitted_a_m", vec3(d.fit.fitted_a)}, {"e", {q.e.x(), q.e.y()}}, {"center_m", vec3(q.T_world_sq.translation())},
                                {"rotation_axis_angle", vec3(aa.axis() * aa.angle())},
                                {"rms_radial_m", d.fit.rms_radial_distance}, {"iterations", d.fit.iterations}}},
              {"rock", ds.rock >= 0 ? json(scene.rocks[static_cast<size_t>(ds.rock)].id) : json(nullptr)},
              {"iou", ds.iou}, {"matched", ds.matched}};
    if (ds.rock >= 0) summary.ious.push_back(ds.iou);
    if (d.surface.status != perception::DeformableSurfaceStatus::kNoData) {
      j["surface"] = {{"iterations", d.surface.iterations}, {"volume_m3", d.surface.volume},
                      {"center_of_mass_m", vec3(d.surface.center_of_mass)}, {"main_axis", vec3(d.surface.main_axis)}};
      if (ds.surface_distance >= 0.0) {
        j["surface_distance_m"] = ds.surface_distance;
        summary.surface_distances.push_back(ds.surface_distance);
      }
    }
    if (ds.size_error >= 0.0) {
      j["size_error"] = ds.size_error, j["center_error_m"] = ds.center_error;
      j["axis_errors"] = vec3(ds.axis_errors);
      summary.size_errors.push_back(ds.size_error);
      if (ds.size_error_full_view >= 0.0) {
        j["size_error_full_view"] = ds.size_error_full_view;
        summary.size_errors_full_view.push_back(ds.size_error_full_view);
      }
      summary.center_errors.push_back(ds.center_error);
    }
    detections.push_back(j);
  }
  return detections;
}

RocksSummary runTerrain(const RocksOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const TerrainScene scene = loadTerrainScene(options.scene, options.seed);
  const bool cycle = options.stage == "cycle";
  experiments::RockCycleSettings settings;
  settings.model = experiments::rockModelFromString(options.model);
  settings.perception.surfaces = settings.model == experiments::RockModel::kSurface;
  settings.perception.fit.error = solvers::superquadricErrorFromString(options.fit_error).value();  // validated
  settings.perception.footprint_stride = options.footprint_stride;
  settings.perception.fit.enclose_points = options.enclose_points;
  sim::SimulatedRockSite site(scene);
  settings.grasp.jaw_radius = site.gripper().jaw_radius;
  settings.grasp.open_angle = site.gripper().open_angle;
  // Ground truth recorded at each capture, for scoring only: the cycle sees the range images.
  std::vector<Image<std::uint16_t>> ids;
  experiments::RockCycleRecorder recorder;
  recorder.sensed = [&](int) { ids.push_back(site.lastRockIds()); };
  experiments::RockCycleResult run;
  if (cycle) {
    run = experiments::runRockCycle(site, site, settings, recorder);
  } else {
    experiments::RockCycleStep step;
    step.image = site.capture();
    recorder.sensed(0);
    step.perception = experiments::perceiveRocks(step.image, site.geometry(), settings.perception);
    run.seconds_perception = step.perception.seconds_features + step.perception.seconds_selection +
                             step.perception.seconds_contours + step.perception.seconds_fits + step.perception.seconds_surfaces;
    run.steps.push_back(std::move(step));
  }
  const experiments::RockPerceptionResult& result = run.steps.front().perception;
  const RangeImage& first_image = run.steps.front().image;
  // Part I's scores: the first capture.
  const experiments::RockPerceptionScores scores = experiments::scoreRockPerception(result, scene, ids.front(), {}, settings.perception.fit);

  RocksSummary summary;
  summary.rocks = static_cast<int>(scene.rocks.size());
  summary.graspable = scores.graspable;
  summary.graspable_detected = scores.graspable_detected;
  summary.starts = static_cast<int>(result.selection.starts.size());
  summary.detections = static_cast<int>(result.detections.size());
  summary.detections_matched = scores.detections_matched;
  summary.recall = scores.recall;
  summary.precision = scores.precision;
  summary.contour_iou_median = scores.contour_iou_median;
  summary.size_error_median = scores.size_error_median;
  summary.size_error_full_view_median = scores.size_error_full_view_median;
  summary.center_error_median = scores.center_error_median;
  summary.surface_distance_median = scores.surface_distance_median;
  summary.perception_s = run.seconds_perception;
  summary.planning_s = run.seconds_planning;
  summary.physics_wall_s = run.wall_seconds_gripper;
  summary.physics_sim_s = run.seconds_gripper;
  summary.grasps = run.grasps;
  summary.holding = run.holding;

  // Grasp scores (ground truth): graspable = part I's rule and the true geometry's plan clear of neighbours.
  std::vector<bool> grasp_graspable(scene.rocks.size(), false), attempted(scene.rocks.size(), false);
  std::vector<bool> picked(scene.rocks.size(), false);
  std::vector<std::string> truth_plan(scene.rocks.size());
  json attempts = json::array(), steps = json::array();
  if (cycle) {
    for (size_t i = 0; i < scene.rocks.size(); ++i) {
      const planning::ClamshellGraspPlan p = experiments::truthGraspPlan(scene, static_cast<int>(i), settings.grasp);
      truth_plan[i] = p.status == planning::GraspPlanStatus::kOk ? "ok" : p.reason;
      grasp_graspable[i] = scores.rocks[i].graspable && p.status == planning::GraspPlanStatus::kOk;
    }
    size_t g = 0;
    for (size_t s = 0; s < run.steps.size(); ++s) {
      const experiments::RockCycleStep& step = run.steps[s];
      json skipped = json::array();
      for (const experiments::GraspCandidate& c : step.candidates) {
        const int rock = experiments::overlapWithRocks(step.perception.detections[static_cast<size_t>(c.detection)].region, ids[s], scene).rock;
        if (!c.skipped.empty())
          skipped.push_back({{"detection", c.detection}, {"reason", c.skipped},
                             {"rock", rock >= 0 ? json(scene.rocks[static_cast<size_t>(rock)].id) : json(nullptr)}});
      }
      json js = {{"step", s}, {"detections", step.perception.detections.size()}, {"skipped", skipped},
                 {"planning_s", step.seconds_planning}};
      if (step.chosen >= 0) {
        const experiments::GraspCandidate& c = step.candidates[static_cast<size_t>(step.chosen)];
        const int rock = experiments::overlapWithRocks(step.perception.detections[static_cast<size_t>(c.detection)].region, ids[s], scene).rock;
        if (rock >= 0) attempted[static_cast<size_t>(rock)] = true;
        const sim::GraspTruth& truth = site.grasps().at(g++);
        json lifted = json::array();
        for (int i : truth.picked) {
          picked[static_cast<size_t>(i)] = true;
          attempted[static_cast<size_t>(i)] = true;
          lifted.push_back(scene.rocks[static_cast<size_t>(i)].id);
        }
        const Eigen::Vector3d o = c.plan.T_world_gripper.translation();
        attempts.push_back(
            {{"step", s}, {"detection", c.detection},
             {"target", {{"center_of_mass_m", vec3(c.target.center_of_mass)}, {"main_axis", vec3(c.target.main_axis.normalized())},
                         {"size_m", c.target.size}}},
             {"plan", {{"gripper_m", vec3(o)}, {"yaw_rad", c.plan.yaw}, {"nominal_yaw_rad", c.plan.nominal_yaw},
                       {"yaws_tried", c.plan.yaws_tried}}},
             {"report", {{"status", toString(step.report.status)}, {"detail", step.report.detail}, {"seconds", step.report.seconds}}},
             {"truth", {{"aimed_at", rock >= 0 ? json(scene.rocks[static_cast<size_t>(rock)].id) : json(nullptr)},
                        {"lifted", lifted}, {"status", sim::toString(truth.execution.status)}, {"detail", truth.execution.detail},
                        {"lifted_height_m", truth.execution.lifted_height},
                        {"max_other_displacement_m", truth.execution.max_other_displacement},
                        {"open_jaws_touched", truth.execution.open_jaws_touched}, {"wall_s", truth.execution.wall_seconds}}}});
        js["grasp"] = attempts.size() - 1;
      }
      steps.push_back(js);
    }
    for (size_t i = 0; i < scene.rocks.size(); ++i) {
      summary.grasp_graspable += grasp_graspable[i];
      summary.grasp_attempted += grasp_graspable[i] && attempted[i];
      summary.grasp_succeeded += grasp_graspable[i] && picked[i];
      summary.lifted_rocks += picked[i];
    }
  }

  json rocks = json::array();
  for (const experiments::RockTruthScore& t : scores.rocks) {
    const Rock& r = scene.rocks[static_cast<size_t>(t.rock)];
    json j = {{"id", r.id}, {"size_m", rockSize(r)}, {"height_m", rockHeight(r)}, {"burial", r.burial},
              {"visible_pixels", t.visible_pixels}, {"graspable", t.graspable}, {"detection", t.detection}};
    if (cycle) {
      const auto i = static_cast<size_t>(t.rock);
      j["grasp"] = {{"graspable", static_cast<bool>(grasp_graspable[i])}, {"truth_plan", truth_plan[i]},
                    {"attempted", static_cast<bool>(attempted[i])}, {"picked", static_cast<bool>(picked[i])}};
    }
    rocks.push_back(j);
  }
  const json detections = detectionsJson(result, scores, scene, summary);
  json shadows = json::array();
  for (const perception::ShadowRegion& r : result.selection.shadows)
    shadows.push_back({{"pixels", r.pixels.size()}, {"verdict", perception::toString(r.verdict)},
                       {"implied_height_m", r.implied_height}, {"width_m", r.width},
                       {"A_m", vec3(r.A)}, {"B_m", vec3(r.B)}, {"light", {r.light.x(), r.light.y()}}});
  size_t feature_pixels[3] = {0, 0, 0};
  for (const std::uint8_t k : result.features.kinds.data)
    for (int b = 0; b < 3; ++b) feature_pixels[b] += (k >> b) & 1;

  writeFolderAtomically(options.out, "summary.json", "rocks output", [&](const std::string& staging) {
    const fs::path dir(staging);
    writeRangeImage(first_image, (dir / "range").string());
    const RangeSensorGeometry geometry = site.geometry();
    if (options.pictures) {
      writePngRgb(featurePicture(first_image, result.features), (dir / "features.png").string());
      writePngRgb(selectionPicture(first_image, geometry, result.selection), (dir / "selection.png").string());
      writePngRgb(contourPicture(first_image, result), (dir / "contours.png").string());
      writePngRgb(superquadricPicture(first_image, geometry, result), (dir / "superquadrics.png").string());
      if (settings.perception.surfaces) writePngRgb(surfacePicture(first_image, geometry, result), (dir / "surfaces.png").string());
      if (cycle) {
        // The grasps in order, then what the last capture left and why.
        std::vector<Image<Rgb8>> tiles;
        size_t a = 0;
        for (const experiments::RockCycleStep& step : run.steps) {
          if (step.chosen < 0) continue;
          const bool held = step.report.status == GraspReport::kHolding;
          tiles.push_back(graspTile(step, step.chosen, geometry, settings.grasp,
                                    "#" + std::to_string(++a) + " " + toString(step.report.status),
                                    held ? Rgb8{80, 240, 80} : Rgb8{250, 80, 80}));
        }
        const experiments::RockCycleStep& last = run.steps.back();
        for (size_t k = 0; k < last.candidates.size(); ++k)
          if (!last.candidates[k].skipped.empty() && last.candidates[k].has_model)
            tiles.push_back(graspTile(last, static_cast<int>(k), geometry, settings.grasp,
                                      "left: " + std::string(planning::toString(last.candidates[k].plan.status)), {250, 220, 60}));
        if (!tiles.empty()) writePngRgb(contactSheet(tiles, 4, 1), (dir / "grasps.png").string());
      }
    }
    summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    json j = {
        {"scene", options.scene},
        {"seed", scene.seed},
        {"stage", options.stage},
        {"detection", {{"recall", scores.recall}, {"precision", scores.precision}, {"graspable", scores.graspable},
                       {"graspable_detected", scores.graspable_detected}, {"detections", result.detections.size()},
                       {"matched", scores.detections_matched}}},
        {"contour_iou_median", scores.contour_iou_median},
        {"model", options.model},
        {"surface_distance_median_m", optionalMetric(scores.surface_distance_median)},
        {"fit", {{"size_error_median", scores.size_error_median}, {"center_error_median_m", scores.center_error_median},
                 {"size_error_full_view_median", scores.size_error_full_view_median},
                 {"error_function", solvers::toString(settings.perception.fit.error)},
                 {"footprint_stride", settings.perception.footprint_stride},
                 {"enclose_points", settings.perception.fit.enclose_points}}},
        {"rocks", rocks},
        {"detections", detections},
        {"features", {{"regions", result.features.regions.size()}, {"shadow_pixels", feature_pixels[0]},
                      {"discontinuity_pixels", feature_pixels[1]}, {"normal_pixels", feature_pixels[2]}}},
        {"selection", {{"shadows", shadows}, {"starts", result.selection.starts.size()},
                       {"occluding_edge_starts", result.selection.edge_starts},
                       {"height_peaks", result.selection.peak_regions}, {"height_peak_starts", result.selection.peak_starts}}},
        {"contours_recentred", result.recentred},
        {"perception_time_split_s", {{"features", result.seconds_features}, {"selection", result.seconds_selection},
                                     {"contours", result.seconds_contours}, {"fits", result.seconds_fits},
                                     {"surfaces", result.seconds_surfaces}}},
        {"time_split_s", timeJson(summary)},
        {"wall_time_s", summary.wall_time_s}};
    if (cycle) {
      j["grasp"] = graspJson(summary, experiments::toString(run.stop));
      j["attempts"] = attempts;
      j["cycle"] = steps;
    }
    writeFileAtomically((dir / "summary.json").string(), [&](std::ostream& out) { out << j.dump(2) << "\n"; }, false);
  });
  return summary;
}

}  // namespace

RocksSummary runRocks(const RocksOptions& options) {
  if (const std::string p = options.validate(); !p.empty()) throw InputError("rocks: " + p);
  if (options.terrains > 1) return runTerrains(options);
  return runTerrain(options);
}

}  // namespace tactex
