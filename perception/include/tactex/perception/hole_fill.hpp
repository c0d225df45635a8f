#pragma once
// Holes in a projected mask closed where the view shows the object's own surface: our addition to
// the thesis's segmentation by projection (Sec. 3.4). A model holds only what the change sets caught,
// and the middle of a wide face that only ever slid in its own plane never changed depth: its
// projection can have a hole there (the tabletop's cereal box, seed 2: a 2 x 6 cm strip, recall
// 0.85). A hole is a region outside the mask that the mask encloses (4-connected, off the image
// border); it is filled when what the view measured in it is the object's surface: above the
// support (not the table seen through a mug's handle) and within the depths of the mask around it
// (not a surface behind the object).

#include <tactex/models/image.hpp>
#include <tactex/perception/observation.hpp>
#include <tactex/perception/projection.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tactex::perception {

struct HoleFillSettings {
  bool enabled = true;            // segmentation masks (SceneTracker::projectedMask) have their holes filled
  double max_fraction = 0.3;      // holes larger than this share of the mask's pixels stay
  double depth_tolerance = 0.01;  // m: a hole's measured depths may exceed the range of its border's by this
  double min_measured = 0.5;      // share of a hole's pixels the view must have measured reliably
  double min_consistent = 0.95;   // share of those measured pixels that must be above the support and in range
  std::string validate() const;
};

struct HoleFillResult {
  std::size_t holes = 0;    // enclosed regions found
  std::size_t filled = 0;   // of them, filled
  std::size_t pixels = 0;   // pixels added
};

/// Fills the holes of `mask` (see the file comment), judged on `view`'s reliable depths and
/// `above_support` (per pixel: the point is not the support). Filled pixels join the mask without a
/// model depth (ProjectedMask::depth stays 0 there). Throws std::invalid_argument on invalid
/// settings or inputs that differ in size.
HoleFillResult fillEnclosedHoles(ProjectedMask& mask, const Observation& view, const std::vector<std::uint8_t>& above_support,
                                 const HoleFillSettings& settings = {});

}  // namespace tactex::perception
