#pragma once
// Noisy-pixel filter (thesis Sec. 3.3): with a static camera, pixel (u, v) of every frame of one
// scene state sees the same point; pixels whose depth varies over the frames (edges jumping between
// foreground and background, Fig. 3.6 / 5.13) are unreliable and stay out of change sets.

#include <tactex/models/rgbd_frame.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tactex::perception {

struct NoisyPixelSettings {
  double eps_std = 0.005;              // m: a standard deviation above this is noise (thesis Fig. 5.13)
  double max_missing_fraction = 0.25;  // a pixel missing in more of the frames is unreliable
  double max_drift = 0.003;            // m: a larger median depth change, first to last frame, means
                                       // the camera or the scene moved (noise has zero median)

  std::string validate() const;  // "" when usable
};

enum class NoisyPixelStatus {
  kOk,
  kSingleFrame,     // one frame: no variance; only missing pixels are unreliable
  kNoValidPixels,   // no frame has any valid depth
  kMoved,           // the frames are not of one static view: the median depth change exceeds max_drift
};
const char* toString(NoisyPixelStatus status);

struct DepthStatistics {
  NoisyPixelStatus status = NoisyPixelStatus::kOk;
  int frames = 0;
  Image<float> mean;              // m, thesis Eq. (3.3), over the frames where the pixel is valid; 0 if none
  Image<float> stddev;            // m, square root of thesis Eq. (3.4) (unbiased); 0 below 2 samples
  Image<std::uint8_t> samples;    // frames in which the pixel had a valid depth
  Image<std::uint8_t> reliable;   // 1: use the pixel; 0: noisy or missing too often
  size_t reliable_count = 0;
  size_t noisy_count = 0;         // valid often enough, but std > eps_std
  size_t missing_count = 0;       // missing in too many frames
  double median_drift = 0.0;      // m, median of (last - first frame) depth, every 7th pixel valid in both
};

/// Mean and spread of depth per pixel over the frames of one state. The filter assumes a static
/// camera and scene; a coherent depth change (median over the image, not zero-mean noise at edges)
/// is reported as kMoved, and the per-pixel statistics are then not about noise. Throws std::invalid_argument
/// when there are no frames, frames differ in size, or there are more than 255 frames.
DepthStatistics filterNoisyPixels(const std::vector<const RgbdFrame*>& frames, const NoisyPixelSettings& settings = {});

/// A frame whose depth is the per-pixel mean where reliable, with status kNoMeasurement elsewhere.
RgbdFrame reliableMeanFrame(const DepthStatistics& stats, const RgbdFrame& like);

}  // namespace tactex::perception
