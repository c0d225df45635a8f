#include "rocks_job.hpp"

#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/preview.hpp>
#include <tactex/models/terrain_io.hpp>
#include <tactex/perception/rock_features.hpp>
#include <tactex/perception/rock_selection.hpp>
#include <tactex/sim/range_sensor.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>

namespace fs = std::filesystem;
using nlohmann::json;

namespace tactex {

namespace {

// The gripper's range (rock paper Sec. 6; rocks.md): what a clam-shell gripper can take.
constexpr double kGraspMinSize = 0.02, kGraspMaxSize = 0.08;  // m
constexpr double kGraspMaxBurial = 0.3;
constexpr int kMinVisiblePixels = 20;  // a rock the sensor barely sees is not expected to be found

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

}  // namespace

std::string RocksOptions::validate() const {
  if (scene.empty()) return "--scene is required";
  if (out.empty()) return "--out is required";
  if (stage != "perception") return "unknown --stage '" + stage + "' (this build runs: perception)";
  return "";
}

RocksSummary runRocks(const RocksOptions& options) {
  if (const std::string p = options.validate(); !p.empty()) throw InputError("rocks: " + p);
  const auto t0 = std::chrono::steady_clock::now();
  const TerrainScene scene = loadTerrainScene(options.scene, options.seed);
  const sim::RangeSensor sensor(scene);
  const sim::RangeCapture capture = sensor.capture(0);
  // Perception sees the range image and the sensor model only.
  const perception::RockFeatures features = perception::extractRockFeatures(capture.image, sensor.geometry());
  const perception::ObjectSelection selection = perception::selectObjects(capture.image, sensor.geometry());

  // Scoring (ground truth from here on).
  RocksSummary summary;
  summary.rocks = static_cast<int>(scene.rocks.size());
  std::vector<int> visible(scene.rocks.size() + 1, 0);
  for (const std::uint16_t id : capture.rock_ids.data) ++visible[id];
  json rocks = json::array();
  std::set<int> found;
  json starts = json::array();
  for (const perception::StartPoint& s : selection.starts) {
    const int id = capture.rock_ids(s.u, s.v);
    if (id > 0) ++summary.starts_on_rocks, found.insert(id);
    starts.push_back({{"pixel", {s.u, s.v}}, {"point_m", {s.point.x(), s.point.y(), s.point.z()}},
                      {"rock", id > 0 ? json(scene.rocks[static_cast<size_t>(id - 1)].id) : json(nullptr)}});
  }
  summary.starts = static_cast<int>(selection.starts.size());
  for (const Rock& r : scene.rocks) {
    const double size = rockSize(r);
    const bool graspable = size >= kGraspMinSize && size <= kGraspMaxSize && r.burial <= kGraspMaxBurial &&
                           visible[r.mask_value] >= kMinVisiblePixels;
    const bool has_start = found.count(r.mask_value) > 0;
    summary.graspable += graspable;
    summary.graspable_found += graspable && has_start;
    rocks.push_back({{"id", r.id}, {"size_m", size}, {"height_m", rockHeight(r)}, {"burial", r.burial},
                     {"visible_pixels", visible[r.mask_value]}, {"graspable", graspable}, {"start_found", has_start}});
  }
  json shadows = json::array();
  for (const perception::ShadowRegion& r : selection.shadows)
    shadows.push_back({{"pixels", r.pixels.size()}, {"verdict", perception::toString(r.verdict)},
                       {"implied_height_m", r.implied_height}, {"width_m", r.width},
                       {"A_m", {r.A.x(), r.A.y(), r.A.z()}}, {"B_m", {r.B.x(), r.B.y(), r.B.z()}},
                       {"light", {r.light.x(), r.light.y()}}});
  summary.features_s = features.seconds;
  summary.selection_s = selection.seconds;
  size_t feature_pixels[3] = {0, 0, 0};
  for (const std::uint8_t k : features.kinds.data)
    for (int b = 0; b < 3; ++b) feature_pixels[b] += (k >> b) & 1;

  writeFolderAtomically(options.out, "summary.json", "rocks output", [&](const std::string& staging) {
    const fs::path dir(staging);
    writeRangeImage(capture.image, (dir / "range").string());
    if (options.pictures) {
      writePngRgb(featurePicture(capture.image, features), (dir / "features.png").string());
      writePngRgb(selectionPicture(capture.image, sensor.geometry(), selection), (dir / "selection.png").string());
    }
    summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const json j = {
        {"scene", options.scene},
        {"seed", scene.seed},
        {"stage", options.stage},
        {"rocks", rocks},
        {"features", {{"regions", features.regions.size()}, {"shadow_pixels", feature_pixels[0]},
                      {"discontinuity_pixels", feature_pixels[1]}, {"normal_pixels", feature_pixels[2]}}},
        {"selection", {{"shadows", shadows}, {"starts", starts},
                       {"starts_on_rocks", summary.starts_on_rocks},
                       {"precision", summary.starts ? static_cast<double>(summary.starts_on_rocks) / summary.starts : 0.0},
                       {"graspable", summary.graspable}, {"graspable_found", summary.graspable_found},
                       {"recall", summary.graspable ? static_cast<double>(summary.graspable_found) / summary.graspable : 0.0}}},
        {"time_split_s", {{"features", summary.features_s}, {"selection", summary.selection_s}}},
        {"wall_time_s", summary.wall_time_s}};
    writeFileAtomically((dir / "summary.json").string(), [&](std::ostream& out) { out << j.dump(2) << "\n"; }, false);
  });
  return summary;
}

}  // namespace tactex
