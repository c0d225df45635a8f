#pragma once
// Touching objects in a height map (our addition to the rock paper's contours; notebooks_docs/rocks.md,
// "Touching rocks"): the pixels standing above the terrain split into one piece per prominent peak.
// Pixels are visited from the highest down and joined to their higher neighbours' pieces (a flood
// from the peaks); where two pieces meet, at a saddle, the one with the lower peak stays apart when
// that peak rises far enough above the saddle, and is merged otherwise (a bump on one rock).

#include <tactex/models/image.hpp>

#include <cstdint>
#include <string>

namespace tactex::perception {

struct HeightBasinSettings {
  double min_prominence = 0.002;  // m (twice the sand's RMS roughness): a lower peak this little above its saddle is a bump...
  double relative_prominence = 0.3;  // ...or this share of the lower peak's own height, whichever is larger
  std::string validate() const;
};

struct HeightBasins {
  Image<std::int32_t> labels;  // 0 outside the mask; 1..count, one per prominent peak
  int count = 0;
};

/// `height`: m above the terrain per pixel, read where `mask` is non-zero (8-connected pieces).
/// Throws std::invalid_argument when the images differ in size or the settings are invalid.
HeightBasins splitAtSaddles(const Image<float>& height, const Image<std::uint8_t>& mask,
                            const HeightBasinSettings& settings = {});

}  // namespace tactex::perception
