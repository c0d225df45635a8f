#pragma once
// Segmentation by projection (thesis Sec. 3.4, Eq. 3.5-3.9): the object model projected with the
// pinhole model x = K (R | t) p into a state's image gives the object's mask there.

#include <tactex/models/camera.hpp>
#include <tactex/models/image.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace tactex::perception {

struct ProjectionSettings {
  double splat_size = 0.002;        // m: each model point covers a square of this edge (>= 1 px); the
                                    // models' default voxel: wider splats only grow the silhouette
  double occlusion_tolerance = 0.01;  // m: where the observed depth is closer than the model's by more,
                                      // something else stands in front: not the object. <= 0: off
  double see_through_tolerance = 0.0;  // m: > 0: where the observed depth is farther than the model's by more,
                                       // the view sees past the model (its silhouette is a little wide, a
                                       // point is off): not the object. Off by default (the thesis projects
                                       // the model alone); exploration turns it on
  int close_radius = 1;             // px: morphological closing of the mask (fills splat gaps); 0 off
  std::string validate() const;
};

struct ProjectedMask {
  Image<std::uint8_t> mask;  // 1: the object
  Image<float> depth;        // m, z-buffer of the model (0 where empty)
  size_t pixels = 0;         // set in mask
  size_t occluded = 0;       // pixels the z-buffer had but the observed depth put in front
  size_t seen_through = 0;   // pixels the z-buffer had but the observed depth put behind (see_through_tolerance)
};

/// Projects `points_obj` (the model's frame) placed by `T_camera_obj` into the image of `K` with a
/// z-buffer and square splats (thesis Eq. 3.9). With `observed_depth` (m, 0 = none; same size),
/// pixels where the scene is closer than the model by occlusion_tolerance are dropped.
ProjectedMask projectPoints(const std::vector<Eigen::Vector3f>& points_obj, const Isometry3& T_camera_obj,
                            const Intrinsics& K, const ProjectionSettings& settings = {},
                            const Image<float>* observed_depth = nullptr);

struct GrabCutSettings {
  int iterations = 3;        // OpenCV grabCut iterations
  int sure_erode_px = 4;     // pixels eroded from the projected mask are "sure object"
  int band_px = 12;          // the band this far around the mask is "probably background"; beyond it "sure background"
  std::string validate() const;
};

/// The thesis's Sec. 5.2.2 suggestion: refine a projected mask on the colour image with OpenCV's
/// GrabCut, seeded from it (mask: probable object, eroded mask: sure object, a band around it:
/// probable background, the rest: sure background). Returns the mask unchanged when `color` is
/// empty or the mask is empty.
Image<std::uint8_t> refineWithGrabCut(const Image<std::uint8_t>& mask, const Image<Rgb8>& color,
                                      const GrabCutSettings& settings = {});

/// Morphological dilation of a 0/1 mask by a square of radius r pixels.
Image<std::uint8_t> dilateMask(const Image<std::uint8_t>& mask, int radius);

}  // namespace tactex::perception
