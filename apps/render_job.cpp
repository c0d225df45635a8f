#include "render_job.hpp"

#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/preview.hpp>
#include <tactex/sim/rgbd_sensor.hpp>

#include <chrono>
#include <filesystem>
#include <map>

namespace fs = std::filesystem;

namespace tactex {

std::string RenderOptions::validate() const {
  if (out.empty()) return "--out: an output folder is needed";
  if (frames < 1 || frames > 10000) return "--frames: must be between 1 and 10000";
  if (!(frame_period > 0.0)) return "frame period must be positive";
  return "";
}

RenderSummary renderCapture(const Scene& scene, const RenderOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  if (const std::string problem = options.validate(); !problem.empty()) throw InputError(problem);

  sim::RgbdSensorSettings settings;
  settings.seed = options.seed;
  sim::RgbdSensor sensor(scene, settings);

  CaptureWriter writer(options.out, scene.camera.K, scene.camera.T_world_camera);
  std::vector<CaptureObject> objects;
  std::map<std::string, std::vector<PoseVector>> poses;
  for (const SceneObject& object : scene.objects) {
    objects.push_back({object.id, object.mask_value, object.symmetric});
    poses[object.id] = {toPoseVector(object.T_world_object)};
  }
  writer.setObjects(objects);
  writer.setGroundTruthPoses(poses);

  const fs::path preview = fs::path(writer.stagingFolder()) / "preview";
  fs::create_directories(preview);
  RenderSummary summary;
  for (int k = 0; k < options.frames; ++k) {
    const auto r0 = Clock::now();
    const RgbdFrame frame = sensor.render(static_cast<std::uint64_t>(k), k * options.frame_period);
    summary.seconds_rendering += std::chrono::duration<double>(Clock::now() - r0).count();
    writer.addFrame(frame, 0);
    if (k == 0) {  // one set of pictures per state
      const Image<Rgb8> depth = depthPreview(frame);
      const Image<Rgb8> mask = maskOverlay(frame.color, frame.instance);
      writePngRgb(frame.color, (preview / "color_state000.png").string());
      writePngRgb(depth, (preview / "depth_state000.png").string());
      writePngRgb(mask, (preview / "mask_state000.png").string());
      writePngRgb(sideBySide({frame.color, depth, mask}), (preview / "overview_state000.png").string());
    }
    ++summary.frames;
  }
  writer.commit();
  summary.states = 1;
  summary.seconds_total = std::chrono::duration<double>(Clock::now() - t0).count();
  return summary;
}

}  // namespace tactex
