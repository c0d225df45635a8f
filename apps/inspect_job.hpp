#pragma once
// tactex inspect: what scene perception makes of one state of a capture, as pictures and JSON.

#include <string>

namespace tactex {

struct InspectOptions {
  std::string capture;  // capture folder
  std::string out;      // output folder (replaced when complete)
  int state = 0;        // which scene state to inspect
  std::string scene;    // optional scene file: the robot's reach and the true table, for scoring

  std::string validate() const;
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

}  // namespace tactex
