#pragma once
// One RGB-D frame as a sensor (real or simulated) delivers it.

#include <tactex/models/image.hpp>

#include <cstdint>

namespace tactex {

/// Why a pixel has or lacks a depth measurement. Real captures know only kValid / kNoMeasurement;
/// the simulator also says why a measurement is missing.
enum class DepthStatus : std::uint8_t {
  kValid = 0,
  kNoMeasurement = 1,  // nothing hit, or a real sensor's 0
  kShadow = 2,         // range shadow: the projector cannot see the point the camera sees
  kOutOfRange = 3,     // closer than min_range or farther than max_range
  kGrazing = 4,        // surface seen at grazing incidence (dropout)
};

struct RgbdFrame {
  Image<float> depth;                // z-depth along the optical axis, m; 0 where not valid
  Image<DepthStatus> status;         // same size as depth
  Image<Rgb8> color;                 // may be empty (depth-only sensors)
  Image<std::uint16_t> instance;     // ground-truth instance mask values, 0 = background; may be empty
  Image<float> depth_ground_truth;   // noise-free depth, simulation on request; may be empty
  double time = 0.0;                 // s

  bool valid(int u, int v) const { return status(u, v) == DepthStatus::kValid; }
  int width() const { return depth.width; }
  int height() const { return depth.height; }
  /// Number of pixels with a valid depth.
  size_t validCount() const;
};

}  // namespace tactex
