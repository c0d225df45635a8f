#include "view_bound_job.hpp"

#include <tactex/experiments/surface_coverage.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/sim/rgbd_sensor.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <ostream>

namespace tactex {

namespace fs = std::filesystem;
using nlohmann::json;

std::string ViewBoundOptions::validate() const {
  if (out.empty()) return "view-bound: no output folder";
  if (!(step_deg > 0.0 && step_deg <= 360.0)) return "view-bound: step_deg must be in (0, 360]";
  if (!(shift >= 0.0 && shift <= 1.0)) return "view-bound: shift must be in [0, 1] m";
  if (frames < 1 || frames > 255) return "view-bound: frames must be in [1, 255]";
  if (const std::string p = filter.validate(); !p.empty()) return "filter: " + p;
  return "";
}

ViewBoundSummary runViewBound(const Scene& scene, const ViewBoundOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string problem = options.validate(); !problem.empty()) throw InputError(problem);
  ViewBoundSummary summary;
  for (const SceneObject& object : scene.objects) {
    if (object.is_static) continue;
    Scene alone = scene;  // nothing else occludes it: a bound for the object's own shape
    alone.objects = {object};
    sim::RgbdSensorSettings sensor_settings;
    sensor_settings.seed = options.seed;
    sim::RgbdSensor sensor(alone, sensor_settings);
    const PinholeCamera& camera = sensor.camera();
    const std::uint16_t mask = sensor.maskValues().front();
    const Isometry3& T_world_start = object.T_world_object;
    const experiments::SurfaceCoverage coverage(object.mesh, T_world_start);
    if (coverage.samples() == 0) throw InputError(scene.source, "object '" + object.id + "' has no surface off the table to score");
    const Vec3 centroid = T_world_start * objectCentroid(object);
    // Moved along the image's horizontal axis, flattened onto the table.
    Vec3 across = camera.T_world_camera.linear().col(0);
    across.z() = 0.0;
    across = across.norm() > 1e-9 ? Vec3(across.normalized()) : Vec3::UnitX();

    ViewBoundObject result;
    result.id = object.id;
    result.symmetric = object.symmetric;
    // Reliable points on the true mask of each view, carried into the start pose's world frame.
    std::vector<Eigen::Vector3f> still, turned, moved, all;
    std::uint64_t frame_index = 0;
    const int turns = static_cast<int>(std::floor(360.0 / options.step_deg + 1e-9));
    std::vector<double> places{0.0};
    if (options.shift > 0.0) places = {0.0, -options.shift, options.shift};
    std::vector<RgbdFrame> frames(static_cast<size_t>(options.frames));
    for (const double offset : places) {
      for (int k = 0; k < turns; ++k) {
        const double yaw = k * options.step_deg * M_PI / 180.0;
        Isometry3 T_move = Isometry3::Identity();
        T_move.translation() = centroid + offset * across;
        T_move.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
        Isometry3 T_to_centroid = Isometry3::Identity();
        T_to_centroid.translation() = -centroid;
        const Isometry3 T_world_object = T_move * T_to_centroid * T_world_start;
        sensor.setObjectPoses({T_world_object});
        std::vector<const RgbdFrame*> views;
        for (RgbdFrame& f : frames) {
          sensor.render(frame_index++, 0.0, f);
          views.push_back(&f);
        }
        const perception::Observation view = perception::observe(views, camera, 0, options.filter);
        const Eigen::Isometry3f T_start_camera = (T_world_start * T_world_object.inverse() * camera.T_world_camera).cast<float>();
        size_t seen = 0;
        for (size_t i = 0; i < view.cloud.points.size(); ++i) {
          const Eigen::Vector3f& q = view.cloud.points[i];
          if (frames.front().instance.data[i] != mask || !q.allFinite()) continue;
          const Eigen::Vector3f p = T_start_camera * q;
          ++seen;
          all.push_back(p);
          if (offset == 0.0) turned.push_back(p);
          if (k == 0) moved.push_back(p);
          if (k == 0 && offset == 0.0) still.push_back(p);
        }
        result.views_without_points += seen == 0;
      }
    }
    result.one_view = coverage.share(still);
    result.turned = coverage.share(turned);
    if (options.shift > 0.0) {
      result.moved = coverage.share(moved);
      result.turned_and_moved = coverage.share(all);
    }
    summary.objects.push_back(result);
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const auto number = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  json j = {{"scene", scene.source}, {"step_deg", options.step_deg}, {"shift_m", options.shift},
            {"frames", options.frames}, {"seed", options.seed}, {"seconds", summary.seconds}, {"objects", json::array()}};
  for (const ViewBoundObject& o : summary.objects)
    j["objects"].push_back({{"id", o.id},
                            {"symmetric", o.symmetric},
                            {"completeness", {{"one_view", number(o.one_view)},
                                              {"turned", number(o.turned)},
                                              {"moved", number(o.moved)},
                                              {"turned_and_moved", number(o.turned_and_moved)}}},
                            {"views_without_points", o.views_without_points}});
  writeFolderAtomically(options.out, "view_bound.json", "view-bound output", [&](const std::string& staging) {
    writeFileAtomically((fs::path(staging) / "view_bound.json").string(), [&](std::ostream& o) { o << j.dump(2) << "\n"; }, false);
  });
  return summary;
}

}  // namespace tactex
