#include "explore_job.hpp"

#include "capture_job.hpp"
#include "tracking_eval.hpp"

#include <tactex/models/action_io.hpp>
#include <tactex/models/capture.hpp>
#include <tactex/models/capture_replay.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/scene_io.hpp>
#include <tactex/sim/simulated_robot.hpp>

#include <filesystem>
#include <map>

namespace tactex {

namespace fs = std::filesystem;

std::string ExploreOptions::validate() const {
  if (out.empty()) return "--out is required";
  if (!planner.empty() && planner != "astar" && planner != "nlopt") return "--planner must be astar or nlopt";
  return "";
}

ExploreSummary runExplore(const ExploreOptions& options) {
  if (const std::string p = options.validate(); !p.empty()) throw InputError("explore: " + p);
  const bool embedded = options.scene.empty();
  Scene scene = embedded ? parseScene(embeddedDefaultScene(), "tabletop.yaml (embedded)", ".") : loadScene(options.scene);
  std::string name = embedded ? "tabletop.yaml (embedded)" : options.scene;
  if (!options.ycb.empty()) {
    if (options.data_dir.empty()) throw InputError("explore --ycb: no data folder (set TACTEX_DATA_DIR or --data-dir)");
    scene = loneYcbScene(scene, options.data_dir, options.ycb);
    name = scene.source;
  }
  experiments::ExploreSettings settings =
      options.config.empty() ? experiments::ExploreSettings{} : experiments::loadExploreSettings(options.config);
  if (options.seed) settings.seed = *options.seed;
  if (!options.planner.empty()) settings.planning.planner.kind = options.planner;
  if (const std::string p = settings.validate(); !p.empty()) throw InputError(options.config.empty() ? "explore" : options.config, p);
  return runExplore(scene, name, settings, options);
}

ExploreSummary runExplore(const Scene& scene, const std::string& scene_name, const experiments::ExploreSettings& settings,
                          const ExploreOptions& options) {
  if (const std::string p = options.validate(); !p.empty()) throw InputError("explore: " + p);
  ExploreSummary summary;
  writeFolderAtomically(options.out, "summary.json", "explore output", [&](const std::string& staging) {
    const std::string capture_dir = (fs::path(staging) / "capture").string();
    experiments::ExploreRunInfo info;
    info.scene = scene_name;
    info.seed = settings.seed;
    info.pictures = options.pictures;
    info.table_size = scene.table.size;
    if (!options.replay.empty()) {
      // Replay: the capture is the sensor; it is copied into the run's capture for the record.
      Capture capture = readCapture(options.replay);
      CaptureReplay replay(capture, scene.robot);
      CaptureWriter writer(capture_dir, capture.intrinsics, capture.T_world_camera, capture.depth_scale);
      writer.setObjects(capture.objects);
      experiments::ExploreRecorder recorder;
      recorder.sensed = [&](int state, const std::vector<RgbdFrame>& frames) {
        for (const RgbdFrame& f : frames) writer.addFrame(f, state);
      };
      recorder.pushed = [&](int after, const PushAction& a) { writer.addAction(toCaptureAction(a, after)); };
      summary.result = experiments::explore(replay, replay, settings, recorder);
      std::map<std::string, std::vector<PoseVector>> poses;  // the states the replay reached
      for (const auto& [id, all] : capture.ground_truth_poses)
        poses[id].assign(all.begin(), all.begin() + std::min<long>(static_cast<long>(all.size()), replay.statesSensed()));
      writer.setGroundTruthPoses(poses);
      writer.commit();
      info.true_objects = &scene.objects;
    } else {
      sim::SimulatedRobotSettings sim_settings;
      sim_settings.sensor.seed = settings.seed;
      sim::SimulatedRobot robot(scene, sim_settings);
      CaptureWriter writer(capture_dir, scene.camera.K, scene.camera.T_world_camera);
      std::vector<CaptureObject> objects;
      for (const SceneObject& o : scene.objects) objects.push_back({o.id, o.mask_value, o.symmetric});
      writer.setObjects(objects);
      std::map<std::string, std::vector<PoseVector>> poses;
      experiments::ExploreRecorder recorder;
      recorder.sensed = [&](int state, const std::vector<RgbdFrame>& frames) {
        for (const RgbdFrame& f : frames) writer.addFrame(f, state);
        const std::vector<Isometry3> now = robot.objectPoses();  // ground truth, for the record
        for (size_t i = 0; i < scene.objects.size(); ++i) poses[scene.objects[i].id].push_back(toPoseVector(now[i]));
      };
      recorder.pushed = [&](int after, const PushAction& a) { writer.addAction(toCaptureAction(a, after)); };
      summary.result = experiments::explore(robot, robot, settings, recorder);
      writer.setGroundTruthPoses(poses);
      writer.commit();
      info.true_objects = &scene.objects;
    }
    summary.scores = experiments::writeExploreOutputs(staging, summary.result, settings, info);
  });
  return summary;
}

}  // namespace tactex
