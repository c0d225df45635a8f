#pragma once
// Range-image features of the rock paper (Sec. 2; notebooks_docs/rocks.md, "Features"): range
// shadows, surface discontinuities and surface-normal discontinuities, grouped into connected
// regions. They give partial evidence of an object nearby; no closed boundaries are expected.

#include <tactex/models/range_image.hpp>
#include <tactex/models/terrain.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tactex::perception {

enum FeatureKind : std::uint8_t {
  kShadowFeature = 1,         // the sensor's range shadows
  kDiscontinuityFeature = 2,  // large variation of r = |X - C| between neighbours
  kNormalFeature = 4,         // low dot product of adjacent unit normals
};

struct RockFeatureSettings {
  int edge_window = 31;            // pixels, the "large window" of the adaptive edge threshold
  double edge_k = 3.0;             // threshold = mean + edge_k std of |grad r| over the window
  double edge_floor = 0.002;       // m per pixel: the threshold's lower bound
  double smooth_sigma = 1.0;       // pixels, coordinate images smoothed before the normals
  double normal_smooth_sigma = 1.0;  // pixels, the normals smoothed again
  double normal_angle_deg = 30.0;  // normals this far apart across a pixel make a feature
  int normal_span = 2;             // pixels: the normals compared lie this far to either side
  int min_region_pixels = 4;       // smaller feature regions are dropped as noise

  std::string validate() const;
};

struct FeatureRegion {
  std::vector<int> pixels;  // v * width + u
  std::uint8_t kinds = 0;   // FeatureKind bits present
};

struct RockFeatures {
  Image<std::uint8_t> kinds;  // FeatureKind bits per pixel (after dropping small regions)
  Image<int> region;          // index into regions, -1 elsewhere
  std::vector<FeatureRegion> regions;
  Image<float> range;          // m, r = |X - C|, NaN without range
  Image<float> edge_magnitude;  // m per pixel, |grad r| (Sobel / 8)
  double seconds = 0.0;
};

/// Features of one range image; `sensor` gives C (the range's origin).
RockFeatures extractRockFeatures(const RangeImage& image, const RangeSensorGeometry& sensor,
                                 const RockFeatureSettings& settings = {});

}  // namespace tactex::perception
