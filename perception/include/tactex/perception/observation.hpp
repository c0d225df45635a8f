#pragma once
// What perception keeps of one scene state: the frames' reliable mean depth (thesis Sec. 3.3), as a
// frame, an organized camera-frame cloud with normals, and the colour image. Change sets, tracking
// and projection all work on observations, so they run the same on simulated and real captures.

#include <tactex/models/capture.hpp>
#include <tactex/models/point_cloud.hpp>
#include <tactex/perception/noisy_pixels.hpp>

#include <Eigen/Core>
#include <vector>

namespace tactex::perception {

struct ObservationSettings {
  NoisyPixelSettings noisy_pixels;
  int normal_radius = 3;  // px between the points a normal is taken from (organizedNormals)
  std::string validate() const;
};

struct Observation {
  int state = 0;
  Intrinsics intrinsics;                  // of the camera that took the frames
  NoisyPixelStatus filter_status = NoisyPixelStatus::kOk;
  RgbdFrame frame;                        // reliable mean depth (kValid only where reliable); colour of the first frame
  OrganizedCloud cloud;                   // camera frame; NaN where not reliable
  std::vector<Eigen::Vector3f> normals;   // per pixel, unit, towards the camera; NaN where unknown
  Image<float> stddev;                    // m, per-pixel depth spread over the frames (0 below 2 samples)
  Image<std::uint8_t> samples;            // frames in which the pixel had a valid depth (empty: unknown)

  int width() const { return frame.width(); }
  int height() const { return frame.height(); }
  bool reliable(size_t i) const { return frame.status.data[i] == DepthStatus::kValid; }
  /// No frame measured the pixel: nothing within the sensor's range there (or a range shadow), as
  /// opposed to a noisy pixel. False when `samples` is unknown.
  bool unmeasured(size_t i) const { return !samples.empty() && samples.data[i] == 0; }
};

/// Filters the frames of one state (filterNoisyPixels) and builds the observation. Throws
/// std::invalid_argument like filterNoisyPixels on misuse (no frames, sizes differ).
Observation observe(const std::vector<const RgbdFrame*>& frames, const PinholeCamera& camera, int state,
                    const ObservationSettings& settings = {});

/// The observation of one state of a recorded capture (all its frames of that state), ground truth
/// left out; the first frame's instance mask goes to `instance` when given (for scoring only).
/// Throws InputError naming the capture (no frames of the state) or the file (loadFrame).
Observation observeCaptureState(const Capture& capture, int state, const ObservationSettings& settings = {},
                                Image<std::uint16_t>* instance = nullptr);

}  // namespace tactex::perception
