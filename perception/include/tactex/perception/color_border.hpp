#pragma once
// The border of a projected mask settled by the colour image: the thesis's suggestion
// (Sec. 5.2.2: "our segmentation could be used to initialize a color image based segmentation
// algorithm as a post-processing step"), kept local. A model's projection places its silhouette
// to within the splats' size and the depth sensor's edge noise (mixed pixels, a pixel or two), where
// the colour camera's edge is sharp. So only the pixels within `band` of the mask's border are
// decided again, each by the nearer of two local mean colours: the object's just inside and the
// background's just outside. Far from the border the mask is the projection's.

#include <tactex/models/image.hpp>
#include <tactex/perception/projection.hpp>

#include <cstddef>
#include <string>

namespace tactex::perception {

struct ColorBorderSettings {
  bool enabled = true;          // segmentation masks (SceneTracker::projectedMask) are settled by colour
  int band = 1;                 // px: pixels this close to the border, either side, are decided again
  int gap = 1;                  // px between the band and the pixels that give the mean colours
  int window = 6;               // px: half-side of the square around a pixel whose samples give its means
  int min_samples = 8;          // either side's mean from fewer pixels: no decision
  double min_contrast = 24.0;   // RGB units (0-255, Euclidean): means closer than this, no decision
  std::string validate() const;
};

struct ColorBorderResult {
  std::size_t added = 0;      // pixels outside the mask taken in
  std::size_t removed = 0;    // pixels of the mask given up
  std::size_t undecided = 0;  // band pixels left as they were (too few samples, or too little contrast)
};

/// Settles the border of `mask` (its pixels count and depth kept consistent: removed pixels lose
/// their depth, added ones get `view_depth`'s where it has one) on `color`. A pixel within `band`
/// (chessboard distance) of the border, inside or outside, is in the mask when its colour is nearer
/// the mean of the mask's pixels at least band + gap deep (inside) than the mean of the pixels at
/// least band + gap beyond the mask (outside), both within `window` of it. One pass: the border
/// moves by at most `band`. Needs at least min_samples on each side and means at least
/// min_contrast apart, else the pixel keeps its label. `view_depth` may be empty. Throws
/// std::invalid_argument on invalid settings or images that differ in size.
ColorBorderResult settleBorderByColor(ProjectedMask& mask, const Image<Rgb8>& color, const Image<float>& view_depth,
                                      const ColorBorderSettings& settings = {});

}  // namespace tactex::perception
