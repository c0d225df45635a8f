#pragma once
// The render job: a scene seen by the simulated sensor, written as a capture with previews.

#include <tactex/models/scene.hpp>

#include <cstdint>
#include <string>

namespace tactex {

struct RenderOptions {
  std::string out;            // capture folder (replaced atomically)
  int frames = 1;             // static frames per state (the noisy-pixel filter needs several)
  std::uint64_t seed = 0;     // sensor noise seed
  double frame_period = 1.0 / 30.0;  // s between frames

  std::string validate() const;
};

struct RenderSummary {
  int frames = 0;
  int states = 0;
  double seconds_rendering = 0.0;  // wall time inside the sensor
  double seconds_total = 0.0;      // including writing
};

/// Renders state 0 of `scene` (`frames` frames) into a capture at options.out, with preview/ PNGs.
RenderSummary renderCapture(const Scene& scene, const RenderOptions& options);

/// Text of configs/scenes/tabletop.yaml, embedded at build time.
const std::string& embeddedDefaultScene();

}  // namespace tactex
