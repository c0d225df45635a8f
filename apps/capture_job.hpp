#pragma once
// The capture job: a scene seen by the simulated sensor, optionally pushed by scripted actions
// between states, written as a capture with previews.

#include <tactex/models/push_action.hpp>
#include <tactex/models/scene.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace tactex {

struct CaptureOptions {
  std::string out;                   // capture folder (replaced atomically)
  int frames = 1;                    // static frames per state (the noisy-pixel filter needs several)
  std::uint64_t seed = 0;            // sensor noise seed
  double frame_period = 1.0 / 30.0;  // s between frames

  std::string validate() const;
};

struct CaptureSummary {
  int frames = 0;
  int states = 0;
  std::vector<PushStatus> statuses;  // one per action
  std::vector<std::string> details;  // one per action: what went wrong, "" when ok
  double seconds_rendering = 0.0;    // wall time inside the sensor
  double seconds_physics = 0.0;      // wall time inside the physics
  double seconds_simulated = 0.0;    // simulated time of all pushes
  double seconds_total = 0.0;        // including writing
};

/// Renders state 0, then for each action pushes (MuJoCo) and renders the next state; writes the
/// capture (frames, actions with how they went, ground-truth poses per state) and preview/ PNGs.
/// `actions` must have passed checkActions() against `scene`.
CaptureSummary runCapture(const Scene& scene, std::vector<PushAction> actions, const CaptureOptions& options);

/// The push after state k, given the objects' true poses in that state (scene order); nullopt ends
/// the capture. Evaluation scripts use it to aim pushes at where the objects really are.
using NextPush = std::function<std::optional<PushAction>(int k, const std::vector<Isometry3>& T_world_objects)>;

/// The same with pushes chosen one at a time (closed loop over the simulator's true state). Each
/// action is checked with checkAction (InputError when it fails) before it runs.
CaptureSummary runCapture(const Scene& scene, const NextPush& next, const CaptureOptions& options);

/// Texts of configs/scenes/tabletop.yaml and configs/actions/tabletop_demo.yaml, embedded at build time.
const std::string& embeddedDefaultScene();
const std::string& embeddedDemoActions();

}  // namespace tactex
