#include "rocks_job.hpp"

#include <tactex/experiments/rock_perception.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/preview.hpp>
#include <tactex/models/statistics.hpp>
#include <tactex/models/terrain_io.hpp>
#include <tactex/perception/rock_features.hpp>
#include <tactex/perception/rock_selection.hpp>
#include <tactex/sim/range_sensor.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using nlohmann::json;

namespace tactex {

namespace {

Image<Rgb8> grey(const RangeImage& image) {
  Image<Rgb8> out(image.width(), image.height());
  for (size_t i = 0; i < out.data.size(); ++i) out.data[i] = {image.intensity.data[i], image.intensity.data[i], image.intensity.data[i]};
  return out;
}

/// Fig. 6: features over the intensity image (shadows blue, discontinuities red, normals yellow).
Image<Rgb8> featurePicture(const RangeImage& image, const perception::RockFeatures& f) {
  Image<Rgb8> out = grey(image);
  for (size_t i = 0; i < out.data.size(); ++i) {
    const std::uint8_t k = f.kinds.data[i];
    if (k & perception::kDiscontinuityFeature) out.data[i] = {230, 40, 40};
    else if (k & perception::kNormalFeature) out.data[i] = {240, 210, 40};
    else if (k & perception::kShadowFeature) out.data[i] = {40, 90, 230};
  }
  drawText(out, "features", 4, 12);
  return out;
}

/// Fig. 12 in the image: kept shadows, A, B and the starting points S.
Image<Rgb8> selectionPicture(const RangeImage& image, const RangeSensorGeometry& sensor, const perception::ObjectSelection& s) {
  Image<Rgb8> out = grey(image);
  const Isometry3 T_camera_world = sensor.camera.T_world_camera.inverse();
  const auto pixel = [&](const Vec3& p) { return sensor.camera.project(T_camera_world * p); };
  for (const perception::ShadowRegion& r : s.shadows) {
    const Rgb8 c = r.verdict == perception::ShadowVerdict::kKept ? Rgb8{40, 90, 230} : Rgb8{120, 120, 160};
    for (const int i : r.pixels) out.data[static_cast<size_t>(i)] = c;
    if (r.verdict != perception::ShadowVerdict::kKept && r.verdict != perception::ShadowVerdict::kMerged) continue;
    drawLine(out, pixel(r.A), pixel(r.B), {250, 250, 250}, 1);
  }
  for (const perception::StartPoint& p : s.starts) {
    const Eigen::Vector2d c(p.u, p.v);
    drawLine(out, c - Eigen::Vector2d(3, 0), c + Eigen::Vector2d(3, 0), {40, 230, 40}, 1);
    drawLine(out, c - Eigen::Vector2d(0, 3), c + Eigen::Vector2d(0, 3), {40, 230, 40}, 1);
  }
  drawText(out, "selection", 4, 12);
  return out;
}

/// Fig. 8: each contour over the intensity image, its region tinted, its start marked.
Image<Rgb8> contourPicture(const RangeImage& image, const experiments::RockPerceptionResult& r) {
  Image<Rgb8> out = grey(image);
  for (size_t k = 0; k < r.detections.size(); ++k) {
    const Rgb8 c = instanceColor(static_cast<std::uint16_t>(k + 1));
    tintMask(out, r.detections[k].region, c, 0.35);
    for (const Eigen::Vector2i& p : r.detections[k].contour.contour) out(p.x(), p.y()) = c;
    const Eigen::Vector2d s(r.detections[k].start.u, r.detections[k].start.v);
    drawLine(out, s - Eigen::Vector2d(2, 0), s + Eigen::Vector2d(2, 0), {255, 255, 255}, 1);
    drawLine(out, s - Eigen::Vector2d(0, 2), s + Eigen::Vector2d(0, 2), {255, 255, 255}, 1);
  }
  drawText(out, "contours", 4, 12);
  return out;
}

/// Fig. 9: the fitted superquadrics as wireframes over the intensity image.
Image<Rgb8> superquadricPicture(const RangeImage& image, const RangeSensorGeometry& sensor,
                                const experiments::RockPerceptionResult& r) {
  Image<Rgb8> out = grey(image);
  const Isometry3 T_camera_world = sensor.camera.T_world_camera.inverse();
  for (size_t k = 0; k < r.detections.size(); ++k) {
    const solvers::SuperquadricFit& fit = r.detections[k].fit;
    if (fit.status == solvers::SuperquadricFitStatus::kTooFewPoints || fit.status == solvers::SuperquadricFitStatus::kFailed) continue;
    // Parallels and meridians of the parametric surface (rock paper Sec. 3.2, makeSuperquadric's).
    const solvers::Superquadric& q = fit.superquadric;
    const Rgb8 c = instanceColor(static_cast<std::uint16_t>(k + 1));
    const auto spow = [](double x, double e) { return std::copysign(std::pow(std::abs(x), e), x); };
    const auto pixel = [&](double eta, double omega) {
      const double ce = spow(std::cos(eta), q.e[0]);
      const Vec3 p(q.a.x() * ce * spow(std::cos(omega), q.e[1]), q.a.y() * ce * spow(std::sin(omega), q.e[1]),
                   q.a.z() * spow(std::sin(eta), q.e[0]));
      return sensor.camera.project(T_camera_world * (q.T_world_sq * p));
    };
    constexpr double kPi = 3.14159265358979323846;
    constexpr int kSamples = 32;
    for (int i = 1; i < 6; ++i) {  // parallels
      const double eta = -kPi / 2 + kPi * i / 6;
      for (int j = 0; j < kSamples; ++j)
        drawLine(out, pixel(eta, 2 * kPi * j / kSamples), pixel(eta, 2 * kPi * (j + 1) / kSamples), c, 1);
    }
    for (int i = 0; i < 8; ++i) {  // meridians
      const double omega = 2 * kPi * i / 8;
      for (int j = 0; j < kSamples; ++j)
        drawLine(out, pixel(-kPi / 2 + kPi * j / kSamples, omega), pixel(-kPi / 2 + kPi * (j + 1) / kSamples, omega), c, 1);
    }
  }
  drawText(out, "superquadrics", 4, 12);
  return out;
}

/// Fig. 11: each deformable surface's snapshots (initial, t0 / 2, t0, final) as wireframes, left to right.
Image<Rgb8> surfacePicture(const RangeImage& image, const RangeSensorGeometry& sensor, const experiments::RockPerceptionResult& r) {
  const Isometry3 T_camera_world = sensor.camera.T_world_camera.inverse();
  std::vector<Image<Rgb8>> panels;
  size_t stages = 0;
  for (const experiments::RockDetection& d : r.detections) stages = std::max(stages, d.surface.snapshots.size());
  for (size_t k = 0; k < std::max<size_t>(1, stages); ++k) {
    Image<Rgb8> out = grey(image);
    for (size_t i = 0; i < r.detections.size(); ++i) {
      const auto& snapshots = r.detections[i].surface.snapshots;
      const TriangleMesh* mesh = k < snapshots.size() ? &snapshots[k] : nullptr;
      if (!mesh && k + 1 == stages && r.detections[i].surface.status != perception::DeformableSurfaceStatus::kNoData)
        mesh = &r.detections[i].surface.mesh;
      if (!mesh) continue;
      const Rgb8 c = instanceColor(static_cast<std::uint16_t>(i + 1));
      const auto pixel = [&](int v) { return sensor.camera.project(T_camera_world * mesh->vertices[static_cast<size_t>(v)].cast<double>()); };
      for (const Eigen::Vector3i& t : mesh->triangles)
        for (int e = 0; e < 3; ++e)
          if (t[e] < t[(e + 1) % 3]) drawLine(out, pixel(t[e]), pixel(t[(e + 1) % 3]), c, 1);
    }
    drawText(out, "surfaces " + std::to_string(k), 4, 12);
    panels.push_back(std::move(out));
  }
  return sideBySide(panels);
}

}  // namespace

std::string RocksOptions::validate() const {
  if (scene.empty()) return "--scene is required";
  if (out.empty()) return "--out is required";
  if (stage != "perception") return "unknown --stage '" + stage + "' (this build runs: perception)";
  if (terrains < 1) return "--terrains must be at least 1";
  if (model != "superquadric" && model != "surface") return "unknown --model '" + model + "' (superquadric, surface)";
  return "";
}

namespace {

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
      pooled.perception_s += r.perception_s;
      for (const auto& [from, to] : {std::pair{&r.ious, &pooled.ious}, std::pair{&r.size_errors, &pooled.size_errors},
                                     std::pair{&r.center_errors, &pooled.center_errors},
                                     std::pair{&r.surface_distances, &pooled.surface_distances}})
        to->insert(to->end(), from->begin(), from->end());
      terrains.push_back({{"seed", *one.seed}, {"rocks", r.rocks}, {"graspable", r.graspable},
                          {"graspable_detected", r.graspable_detected}, {"detections", r.detections},
                          {"matched", r.detections_matched}, {"folder", "terrains/seed_" + std::to_string(*one.seed)}});
    }
    pooled.recall = pooled.graspable ? static_cast<double>(pooled.graspable_detected) / pooled.graspable : 0.0;
    pooled.precision = pooled.detections ? static_cast<double>(pooled.detections_matched) / pooled.detections : 0.0;
    pooled.contour_iou_median = median(pooled.ious);
    pooled.size_error_median = median(pooled.size_errors);
    pooled.center_error_median = median(pooled.center_errors);
    pooled.surface_distance_median = pooled.surface_distances.empty() ? -1.0 : median(pooled.surface_distances);
    pooled.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const json j = {{"scene", options.scene}, {"seeds", {first, first + static_cast<std::uint64_t>(options.terrains) - 1}},
                    {"stage", options.stage},
                    {"detection", {{"recall", pooled.recall}, {"precision", pooled.precision}, {"graspable", pooled.graspable},
                                   {"graspable_detected", pooled.graspable_detected}, {"detections", pooled.detections},
                                   {"matched", pooled.detections_matched}}},
                    {"contour_iou_median", pooled.contour_iou_median},
                    {"model", options.model},
                    {"surface_distance_median_m", pooled.surface_distance_median >= 0.0 ? json(pooled.surface_distance_median) : json(nullptr)},
                    {"fit", {{"size_error_median", pooled.size_error_median}, {"center_error_median_m", pooled.center_error_median},
                             {"error_function", solvers::toString(experiments::RockPerceptionSettings{}.fit.error)}}},
                    {"terrains", terrains},
                    {"perception_s", pooled.perception_s},
                    {"wall_time_s", pooled.wall_time_s}};
    writeFileAtomically((fs::path(staging) / "summary.json").string(), [&](std::ostream& out) { out << j.dump(2) << "\n"; }, false);
  });
  return pooled;
}

}  // namespace

RocksSummary runRocks(const RocksOptions& options) {
  if (const std::string p = options.validate(); !p.empty()) throw InputError("rocks: " + p);
  if (options.terrains > 1) return runTerrains(options);
  return runTerrain(options);
}

namespace {

RocksSummary runTerrain(const RocksOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const TerrainScene scene = loadTerrainScene(options.scene, options.seed);
  const sim::RangeSensor sensor(scene);
  const sim::RangeCapture capture = sensor.capture(0);
  // Perception sees the range image and the sensor model only.
  experiments::RockPerceptionSettings settings;
  settings.surfaces = options.model == "surface";
  const experiments::RockPerceptionResult result = experiments::perceiveRocks(capture.image, sensor.geometry(), settings);
  // Scoring (ground truth from here on).
  const experiments::RockPerceptionScores scores = experiments::scoreRockPerception(result, scene, capture.rock_ids);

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
  summary.center_error_median = scores.center_error_median;
  summary.perception_s = result.seconds_features + result.seconds_selection + result.seconds_contours + result.seconds_fits +
                         result.seconds_surfaces;
  summary.surface_distance_median = scores.surface_distance_median;

  json rocks = json::array();
  for (const experiments::RockTruthScore& t : scores.rocks) {
    const Rock& r = scene.rocks[static_cast<size_t>(t.rock)];
    rocks.push_back({{"id", r.id}, {"size_m", rockSize(r)}, {"height_m", rockHeight(r)}, {"burial", r.burial},
                     {"visible_pixels", t.visible_pixels}, {"graspable", t.graspable}, {"detection", t.detection}});
  }
  json detections = json::array();
  for (size_t k = 0; k < result.detections.size(); ++k) {
    const experiments::RockDetection& d = result.detections[k];
    const experiments::DetectionScore& ds = scores.detections[k];
    const solvers::Superquadric& q = d.fit.superquadric;
    const Vec3 c = q.T_world_sq.translation();
    const Eigen::AngleAxisd aa(q.T_world_sq.linear());
    json j = {{"start", {d.start.u, d.start.v}},
              {"contour", {{"status", perception::toString(d.contour.status)}, {"iterations", d.contour.iterations},
                           {"pixels", d.contour.points.size()}}},
              {"region_pixels", std::count(d.region.data.begin(), d.region.data.end(), 1)},
              {"superquadric", {{"status", solvers::toString(d.fit.status)}, {"a_m", {q.a.x(), q.a.y(), q.a.z()}},
                                {"e", {q.e.x(), q.e.y()}}, {"center_m", {c.x(), c.y(), c.z()}},
                                {"rotation_axis_angle", {aa.axis().x() * aa.angle(), aa.axis().y() * aa.angle(), aa.axis().z() * aa.angle()}},
                                {"rms_radial_m", d.fit.rms_radial_distance}, {"iterations", d.fit.iterations}}},
              {"rock", ds.rock >= 0 ? json(scene.rocks[static_cast<size_t>(ds.rock)].id) : json(nullptr)},
              {"iou", ds.iou}, {"matched", ds.matched}};
    if (ds.rock >= 0) summary.ious.push_back(ds.iou);
    if (d.surface.status != perception::DeformableSurfaceStatus::kNoData) {
      const Vec3& m = d.surface.center_of_mass;
      j["surface"] = {{"iterations", d.surface.iterations}, {"volume_m3", d.surface.volume},
                      {"center_of_mass_m", {m.x(), m.y(), m.z()}},
                      {"main_axis", {d.surface.main_axis.x(), d.surface.main_axis.y(), d.surface.main_axis.z()}}};
      if (ds.surface_distance >= 0.0) {
        j["surface_distance_m"] = ds.surface_distance;
        summary.surface_distances.push_back(ds.surface_distance);
      }
    }
    if (ds.size_error >= 0.0) {
      j["size_error"] = ds.size_error, j["center_error_m"] = ds.center_error;
      j["axis_errors"] = {ds.axis_errors.x(), ds.axis_errors.y(), ds.axis_errors.z()};
      summary.size_errors.push_back(ds.size_error);
      summary.center_errors.push_back(ds.center_error);
    }
    detections.push_back(j);
  }
  json shadows = json::array();
  for (const perception::ShadowRegion& r : result.selection.shadows)
    shadows.push_back({{"pixels", r.pixels.size()}, {"verdict", perception::toString(r.verdict)},
                       {"implied_height_m", r.implied_height}, {"width_m", r.width},
                       {"A_m", {r.A.x(), r.A.y(), r.A.z()}}, {"B_m", {r.B.x(), r.B.y(), r.B.z()}},
                       {"light", {r.light.x(), r.light.y()}}});
  size_t feature_pixels[3] = {0, 0, 0};
  for (const std::uint8_t k : result.features.kinds.data)
    for (int b = 0; b < 3; ++b) feature_pixels[b] += (k >> b) & 1;

  writeFolderAtomically(options.out, "summary.json", "rocks output", [&](const std::string& staging) {
    const fs::path dir(staging);
    writeRangeImage(capture.image, (dir / "range").string());
    if (options.pictures) {
      writePngRgb(featurePicture(capture.image, result.features), (dir / "features.png").string());
      writePngRgb(selectionPicture(capture.image, sensor.geometry(), result.selection), (dir / "selection.png").string());
      writePngRgb(contourPicture(capture.image, result), (dir / "contours.png").string());
      writePngRgb(superquadricPicture(capture.image, sensor.geometry(), result), (dir / "superquadrics.png").string());
      if (settings.surfaces) writePngRgb(surfacePicture(capture.image, sensor.geometry(), result), (dir / "surfaces.png").string());
    }
    summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const json j = {
        {"scene", options.scene},
        {"seed", scene.seed},
        {"stage", options.stage},
        {"detection", {{"recall", scores.recall}, {"precision", scores.precision}, {"graspable", scores.graspable},
                       {"graspable_detected", scores.graspable_detected}, {"detections", result.detections.size()},
                       {"matched", scores.detections_matched}}},
        {"contour_iou_median", scores.contour_iou_median},
        {"model", options.model},
        {"surface_distance_median_m", scores.surface_distance_median >= 0.0 ? json(scores.surface_distance_median) : json(nullptr)},
        {"fit", {{"size_error_median", scores.size_error_median}, {"center_error_median_m", scores.center_error_median},
                 {"error_function", solvers::toString(experiments::RockPerceptionSettings{}.fit.error)}}},
        {"rocks", rocks},
        {"detections", detections},
        {"features", {{"regions", result.features.regions.size()}, {"shadow_pixels", feature_pixels[0]},
                      {"discontinuity_pixels", feature_pixels[1]}, {"normal_pixels", feature_pixels[2]}}},
        {"selection", {{"shadows", shadows}, {"starts", result.selection.starts.size()}}},
        {"time_split_s", {{"features", result.seconds_features}, {"selection", result.seconds_selection},
                          {"contours", result.seconds_contours}, {"fits", result.seconds_fits}}},
        {"wall_time_s", summary.wall_time_s}};
    writeFileAtomically((dir / "summary.json").string(), [&](std::ostream& out) { out << j.dump(2) << "\n"; }, false);
  });
  return summary;
}

}  // namespace

}  // namespace tactex
