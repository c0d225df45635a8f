#include "capture_job.hpp"

#include <tactex/models/action_io.hpp>
#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/preview.hpp>
#include <tactex/sim/physics.hpp>
#include <tactex/sim/rgbd_sensor.hpp>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>

namespace fs = std::filesystem;

namespace tactex {

std::string CaptureOptions::validate() const {
  if (out.empty()) return "--out: an output folder is needed";
  if (frames < 1 || frames > 10000) return "--frames: must be between 1 and 10000";
  if (!(frame_period > 0.0)) return "frame period must be positive";
  return "";
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

CaptureSummary runCapture(const Scene& scene, std::vector<PushAction> actions, const CaptureOptions& options) {
  if (actions.empty()) return runCapture(scene, NextPush{}, options);
  return runCapture(
      scene,
      [&actions](int k, const std::vector<Isometry3>&) -> std::optional<PushAction> {
        if (static_cast<size_t>(k) >= actions.size()) return std::nullopt;
        return actions[static_cast<size_t>(k)];
      },
      options);
}

CaptureSummary runCapture(const Scene& scene, const NextPush& next, const CaptureOptions& options) {
  const auto t0 = Clock::now();
  if (const std::string problem = options.validate(); !problem.empty()) throw InputError(problem);

  sim::RgbdSensorSettings settings;
  settings.seed = options.seed;
  sim::RgbdSensor sensor(scene, settings);
  std::unique_ptr<sim::PhysicsWorld> physics;
  CaptureSummary summary;
  if (next) {
    const auto p0 = Clock::now();
    physics = std::make_unique<sim::PhysicsWorld>(scene);  // objects settle on the table first
    summary.seconds_physics += since(p0);
  }

  CaptureWriter writer(options.out, scene.camera.K, scene.camera.T_world_camera);
  std::vector<CaptureObject> objects;
  for (const SceneObject& object : scene.objects) objects.push_back({object.id, object.mask_value, object.symmetric});
  writer.setObjects(objects);
  std::map<std::string, std::vector<PoseVector>> poses;

  const fs::path preview = fs::path(writer.stagingFolder()) / "preview";
  fs::create_directories(preview);
  std::vector<Image<Rgb8>> sheet;  // one mask overlay per state
  int frame_index = 0;

  auto renderState = [&](int state, const std::vector<Isometry3>& T_world_objects) {
    for (size_t i = 0; i < scene.objects.size(); ++i) poses[scene.objects[i].id].push_back(toPoseVector(T_world_objects[i]));
    sensor.setObjectPoses(T_world_objects);
    for (int k = 0; k < options.frames; ++k, ++frame_index) {
      const auto r0 = Clock::now();
      // Frames come frame_period apart; each push adds its simulated duration.
      const double time = frame_index * options.frame_period + summary.seconds_simulated;
      const RgbdFrame frame = sensor.render(static_cast<std::uint64_t>(frame_index), time);
      summary.seconds_rendering += since(r0);
      writer.addFrame(frame, state);
      if (k == 0) {  // one set of pictures per state
        const Image<Rgb8> depth = depthPreview(frame);
        const Image<Rgb8> mask = maskOverlay(frame.color, frame.instance);
        writePngRgb(frame.color, (preview / previewFileName("color", state)).string());
        writePngRgb(depth, (preview / previewFileName("depth", state)).string());
        writePngRgb(mask, (preview / previewFileName("mask", state)).string());
        if (state == 0) writePngRgb(sideBySide({frame.color, depth, mask}), (preview / previewFileName("overview", 0)).string());
        sheet.push_back(mask);
      }
      ++summary.frames;
    }
  };

  std::vector<Isometry3> T_world_objects;
  if (physics) T_world_objects = physics->objectPoses();
  else
    for (const SceneObject& object : scene.objects) T_world_objects.push_back(object.T_world_object);
  renderState(0, T_world_objects);

  int k = 0;
  for (std::optional<PushAction> action; next && (action = next(k, T_world_objects)); ++k) {
    if (const std::string problem = checkAction(*action, scene); !problem.empty())
      throw InputError("push " + std::to_string(k) + ": " + problem);
    const auto p0 = Clock::now();
    const sim::PushOutcome outcome = physics->execute(*action);
    summary.seconds_physics += since(p0);
    summary.seconds_simulated += outcome.simulated_seconds;
    action->executed = true;
    action->status = outcome.status;
    action->gripper_path = outcome.gripper_path;
    summary.statuses.push_back(outcome.status);
    summary.details.push_back(outcome.detail);
    writer.addAction(toCaptureAction(*action, k));
    T_world_objects = outcome.poses_after;
    renderState(k + 1, T_world_objects);
  }
  summary.states = k + 1;
  writer.setGroundTruthPoses(poses);
  if (sheet.size() > 1) writePngRgb(contactSheet(sheet, 3, 2), (preview / "states.png").string());
  writer.commit();
  summary.seconds_total = since(t0);
  return summary;
}

}  // namespace tactex
