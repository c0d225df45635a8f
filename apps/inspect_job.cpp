#include "inspect_job.hpp"

#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/preview.hpp>
#include <tactex/models/scene_io.hpp>
#include <tactex/perception/initial_push.hpp>
#include <tactex/perception/scene_perception.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>

namespace fs = std::filesystem;
using nlohmann::json;

namespace tactex {

std::string InspectOptions::validate() const {
  if (capture.empty()) return "a capture folder is needed";
  if (out.empty()) return "--out: an output folder is needed";
  if (state < 0) return "--state must be >= 0";
  return "";
}

namespace {

json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
json vec(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }

Image<Rgb8> base(const RgbdFrame& frame) {
  if (!frame.color.empty()) return frame.color;
  return depthPreview(frame);
}

void tint(Image<Rgb8>& image, size_t i, Rgb8 c, double alpha = 0.6) {
  Rgb8& p = image.data[i];
  auto mix = [alpha](std::uint8_t a, std::uint8_t b) { return static_cast<std::uint8_t>(std::lround((1 - alpha) * a + alpha * b)); };
  p = Rgb8{mix(p.r, c.r), mix(p.g, c.g), mix(p.b, c.b)};
}

}  // namespace

InspectSummary inspectCapture(const InspectOptions& options) {
  if (const std::string problem = options.validate(); !problem.empty()) throw InputError(problem);
  const Capture capture = readCapture(options.capture);
  const std::vector<size_t> indices = capture.framesOfState(options.state);
  if (indices.empty()) throw InputError(options.capture, "no frames of state " + std::to_string(options.state));
  std::optional<Scene> scene;
  if (!options.scene.empty()) scene = loadScene(options.scene);
  InspectInput in;
  in.source = fs::absolute(options.capture).string();
  in.state = options.state;
  for (size_t i : indices) in.frames.push_back(loadFrame(capture, i));
  in.camera = capture.camera();
  in.T_world_camera = capture.T_world_camera;
  for (const CaptureObject& o : capture.objects) in.true_ids[o.mask_value] = o.id;
  return inspectFrames(in, options, scene ? &*scene : nullptr);
}

InspectSummary inspectFrames(const InspectInput& in, const InspectOptions& options, const Scene* scene) {
  if (options.out.empty()) throw InputError("inspect: an output folder is needed");
  for (const auto& [section, problem] :
       {std::pair<const char*, std::string>{"filter.noisy_pixels", options.perception.noisy_pixels.validate()},
        {"perception.plane", options.perception.plane.validate()},
        {"perception.candidates", options.perception.candidates.validate()},
        {"perception.initial_push", options.initial_push.validate()}})
    if (!problem.empty()) throw InputError(std::string("inspect: ") + section + ": " + problem);
  if (in.frames.empty()) throw InputError(in.source, "no frames to inspect");
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<const RgbdFrame*> pointers;
  for (const RgbdFrame& f : in.frames) pointers.push_back(&f);
  const std::vector<RgbdFrame>& frames = in.frames;
  const PinholeCamera& camera = in.camera;
  const Isometry3 T_world_camera = in.T_world_camera.value_or(Isometry3::Identity());

  const perception::ScenePerception seen = perception::perceiveScene(
      pointers, camera, options.perception, in.T_world_camera, scene ? &scene->robot : nullptr);
  const perception::DepthStatistics& stats = seen.statistics;
  const OrganizedCloud& cloud = seen.cloud;
  const perception::PlaneFitResult& plane = seen.plane;
  const perception::CandidateResult& candidates = seen.candidates;
  perception::InitialPushResult push;
  // The push is expressed in the world when the capture knows the camera's pose, else in the support
  // plane's own frame (z along its normal): a camera frame's x and y are not directions on the table.
  Isometry3 T_action_camera = T_world_camera;
  if (plane.status == perception::PlaneFitStatus::kOk) {
    if (!in.T_world_camera) T_action_camera = candidates.T_cloud_plane.inverse();
    push = perception::initialPush(cloud, plane.plane, candidates, T_action_camera, options.initial_push);
  }

  InspectSummary summary;
  summary.plane_status = perception::toString(plane.status);
  summary.push_status = plane.status == perception::PlaneFitStatus::kOk ? perception::toString(push.status) : "no_plane";
  summary.candidates = candidates.candidates.size();

  json j;
  j["capture"] = in.source;
  j["state"] = in.state;
  j["frames"] = frames.size();
  j["noisy_pixels"] = {{"status", perception::toString(stats.status)}, {"reliable", stats.reliable_count},
                       {"noisy", stats.noisy_count}, {"missing", stats.missing_count},
                       {"median_drift_m", stats.median_drift}};
  j["plane"] = {{"status", summary.plane_status}, {"frame", "camera"}, {"normal", vec(plane.plane.normal)},
                {"d", plane.plane.d}, {"inliers", plane.inlier_count}, {"rms_m", plane.rms}};

  // Ground truth, where the capture has it: the true plane is world z = 0.
  const bool has_truth = in.T_world_camera.has_value();
  if (has_truth && plane.status == perception::PlaneFitStatus::kOk) {
    const Isometry3 T_camera_world = T_world_camera.inverse();
    const Eigen::Vector3d n_true = T_camera_world.linear() * Eigen::Vector3d::UnitZ();
    summary.plane_angle_error_deg = std::acos(std::clamp(std::abs(plane.plane.normal.dot(n_true)), 0.0, 1.0)) * 180.0 / M_PI;
    j["plane"]["angle_error_deg"] = summary.plane_angle_error_deg;
    if (scene) {
      double worst = 0.0;
      for (double x : {-0.5, 0.5})
        for (double y : {-0.5, 0.5})
          worst = std::max(worst, std::abs(plane.plane.signedDistance(
                                      T_camera_world * Vec3(x * scene->table.size.x(), y * scene->table.size.y(), 0.0))));
      summary.plane_distance_error = worst;
      j["plane"]["distance_error_at_table_corners_m"] = worst;
    }
  }
  if (has_truth) {  // the exploration summary's names (schemas/summary.schema.json), for sweeps of either
    const auto known = [](double v) { return v >= 0.0 ? json(v) : json(nullptr); };
    j["table_plane"] = {{"status", summary.plane_status}, {"angle_error_deg", known(summary.plane_angle_error_deg)},
                        {"distance_error_m", known(summary.plane_distance_error)}};
  }

  const std::map<std::uint16_t, std::string>& ids = in.true_ids;
  j["candidate_count"] = candidates.candidates.size();
  j["candidates"] = json::array();
  std::set<std::string> matched;  // true objects some candidate lies on
  for (const perception::Candidate& c : candidates.candidates) {
    json cj = {{"id", c.id}, {"points", c.pixels.size()}, {"centroid_camera", vec(c.centroid)},
               {"centroid_world", vec(T_world_camera * c.centroid)}, {"height_m", c.height}, {"reachable", c.reachable}};
    cj["footprint_plane"] = json::array();
    for (const Vec2& p : c.footprint) cj["footprint_plane"].push_back(vec(p));
    if (!frames[0].instance.empty()) {  // the true object with the largest mask overlap
      std::map<std::uint16_t, size_t> votes;
      for (size_t i : c.pixels) ++votes[frames[0].instance.data[i]];
      const auto best = std::max_element(votes.begin(), votes.end(), [](auto& a, auto& b) { return a.second < b.second; });
      const std::string object = best->first == 0 || !ids.count(best->first) ? "background" : ids.at(best->first);
      cj["match"] = {{"object", object}, {"overlap", static_cast<double>(best->second) / static_cast<double>(c.pixels.size())}};
      matched.insert(object);
    }
    j["candidates"].push_back(cj);
  }
  if (!frames[0].instance.empty()) {  // true objects no candidate lies on, and how much of each is in view
    std::map<std::uint16_t, size_t> visible;
    for (const std::uint16_t v : frames[0].instance.data)
      if (v != 0) ++visible[v];
    j["unmatched_true_objects"] = json::array();
    for (const auto& [value, id] : ids)
      if (!matched.count(id)) j["unmatched_true_objects"].push_back({{"id", id}, {"visible_pixels", visible[value]}});
    j["true_objects_unmatched"] = j["unmatched_true_objects"].size();
  }
  j["initial_push"] = {{"status", summary.push_status}};
  if (push.status == perception::InitialPushStatus::kOk)
    j["initial_push"].update({{"candidate", push.candidate}, {"type", "translate"}, {"contact", vec(push.action.contact)},
                              {"direction", vec(push.action.direction)}, {"distance", push.action.distance},
                              {"height", push.action.height}, {"frame", in.T_world_camera ? "world" : "support_plane"}});

  j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();  // perception alone

  writeFolderAtomically(options.out, "inspect.json", "inspection", [&](const std::string& staging) {
    const fs::path dir(staging);
    std::ofstream(dir / "inspect.json") << j.dump(2) << "\n";
    if (!options.pictures) return;
    Image<Rgb8> noisy = base(frames[0]);
    for (size_t i = 0; i < noisy.size(); ++i)
      if (stats.samples.data[i] > 0 && !stats.reliable.data[i]) noisy.data[i] = Rgb8{255, 0, 0};
    writePngRgb(noisy, (dir / "noisy.png").string());
    std::vector<size_t> bins(40, 0);  // 0.5 mm bins over 0-20 mm
    for (size_t i = 0; i < stats.stddev.size(); ++i)
      if (stats.samples.data[i] >= 2) ++bins[std::min<size_t>(39, static_cast<size_t>(stats.stddev.data[i] / 0.0005))];
    writePngRgb(histogramImage(bins), (dir / "std_histogram.png").string());
    Image<Rgb8> inliers = base(frames[0]);
    for (size_t i = 0; i < inliers.size(); ++i)
      if (plane.inliers.size() == inliers.size() && plane.inliers[i]) tint(inliers, i, Rgb8{40, 220, 40}, 0.5);
    writePngRgb(inliers, (dir / "plane.png").string());
    Image<Rgb8> picked = base(frames[0]);
    for (size_t i = 0; i < candidates.labels.size(); ++i)
      if (candidates.labels[i] >= 0) tint(picked, i, instanceColor(static_cast<std::uint16_t>(candidates.labels[i] + 1)));
    for (const perception::Candidate& c : candidates.candidates) {  // ids at the centroids
      if (!(c.centroid.z() > 0.0)) continue;
      const Vec2 uv = camera.project(c.centroid);
      drawText(picked, c.id + (c.reachable ? "" : " (out of reach)"), static_cast<int>(uv.x()) - 8, static_cast<int>(uv.y()));
    }
    if (push.status == perception::InitialPushStatus::kOk) {
      // The arrow: 10 cm from the face's centre along the push direction, in the action's frame.
      const Isometry3 T_camera_action = T_action_camera.inverse();
      const Vec3 a = T_action_camera * push.face.centre;
      const Vec3 b = a + 0.1 * Vec3(push.action.direction.x(), push.action.direction.y(), 0.0);
      drawLine(picked, camera.project(T_camera_action * a), camera.project(T_camera_action * b), Rgb8{255, 0, 0}, 3, true);
    }
    writePngRgb(picked, (dir / "candidates.png").string());
  });
  return summary;
}

}  // namespace tactex
