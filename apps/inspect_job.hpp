#pragma once
// tactex inspect: what scene perception makes of one state of a capture, as pictures and JSON.

#include <tactex/models/rgbd_frame.hpp>
#include <tactex/models/scene.hpp>
#include <tactex/perception/initial_push.hpp>
#include <tactex/perception/scene_perception.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace tactex {

struct InspectOptions {
  std::string capture;  // capture folder
  std::string out;      // output folder (replaced when complete)
  int state = 0;        // which scene state to inspect
  std::string scene;    // optional scene file: the robot's reach and the true table, for scoring
  bool pictures = true;  // noisy.png, std_histogram.png, plane.png, candidates.png beside inspect.json
  // The configuration's filter and perception sections (ExploreSettings::scenePerceptionSettings
  // and perception.initial_push; `--config`), the defaults without one.
  perception::ScenePerceptionSettings perception;
  perception::InitialPushSettings initial_push;

  std::string validate() const;
};

/// The frames of one state, from a capture or straight from a sensor (the `inspect` sweep command).
struct InspectInput {
  std::string source;  // what the frames came from (inspect.json "capture")
  int state = 0;
  std::vector<RgbdFrame> frames;
  PinholeCamera camera;
  std::optional<Isometry3> T_world_camera;      // known for simulated captures: world-frame scores and pushes
  std::map<std::uint16_t, std::string> true_ids;  // instance mask value -> true object id (scoring only)
};

struct InspectSummary {
  std::string plane_status, push_status;
  size_t candidates = 0;
  double plane_angle_error_deg = -1.0;  // < 0 when there is no ground truth
  double plane_distance_error = -1.0;   // m, at the true table corners
};

/// Runs the noisy-pixel filter, the support plane, candidates and the initial push on the frames
/// of one state and writes, into options.out: noisy.png (unreliable pixels in red), std_histogram.png
/// (per-pixel depth std, 0-20 mm, log counts), plane.png (inliers in green), candidates.png
/// (candidates coloured, the initial push as an arrow) and inspect.json.
InspectSummary inspectCapture(const InspectOptions& options);

/// The same on frames in memory; `truth` (the scene, for the robot's reach and the table's corners)
/// may be null. options.capture, state and scene are not read.
InspectSummary inspectFrames(const InspectInput& input, const InspectOptions& options, const Scene* truth);

}  // namespace tactex
