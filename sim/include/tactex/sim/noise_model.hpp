#pragma once
// Axial noise of a structured-light depth sensor (Kinect v1 / Xtion class), after Nguyen, Izadi and
// Lovell, "Modeling Kinect sensor noise for improved 3D reconstruction and tracking", 3DIMPVT 2012.

#include <cmath>

namespace tactex::sim {

struct NoiseSettings {
  double temporal_fraction = 0.25;     // temporal sigma as a fraction of the total sigma(z)
  double disparity_step = 1.0 / 8.0;   // px, disparity quantisation (Kinect: 1/8 pixel)
  double grazing_limit_deg = 75.0;     // deg, no return beyond this incidence angle
  bool edge_flicker = true;            // discontinuity pixels jump between fore- and background
  double edge_flicker_probability = 0.5;  // per frame, chance an edge pixel shows the other side
  double edge_jump_min = 0.01;         // m, smallest depth jump that makes a discontinuity
  double edge_jump_relative = 0.02;    // jump threshold also >= this fraction of the depth
  // The colour camera's own imperfections: its optics and demosaicing spread an edge over a pixel or
  // two (a Gaussian blur), and its sensor adds noise per frame. Without them a colour image's edges
  // would coincide pixel for pixel with the ground-truth instance mask, cast by the same rays.
  double color_blur_sigma_px = 0.7;    // px, Gaussian point spread of the colour image
  double color_noise_sigma = 2.0;      // 8-bit levels per channel, per frame

  /// "" when usable, else what is wrong.
  const char* validate() const {
    if (!(temporal_fraction >= 0.0 && temporal_fraction < 1.0)) return "temporal_fraction must be in [0, 1)";
    if (!(disparity_step > 0.0)) return "disparity_step must be positive";
    if (!(grazing_limit_deg > 0.0 && grazing_limit_deg <= 90.0)) return "grazing_limit_deg must be in (0, 90]";
    if (!(edge_flicker_probability >= 0.0 && edge_flicker_probability <= 1.0))
      return "edge_flicker_probability must be in [0, 1]";
    if (!(edge_jump_min > 0.0 && edge_jump_relative >= 0.0)) return "edge jump thresholds must be positive";
    if (!(color_blur_sigma_px >= 0.0 && color_blur_sigma_px <= 5.0)) return "color_blur_sigma_px must be in [0, 5]";
    if (!(color_noise_sigma >= 0.0 && color_noise_sigma <= 64.0)) return "color_noise_sigma must be in [0, 64]";
    return "";
  }
};

/// Total axial standard deviation (m) at z-depth z (m): Nguyen et al. 2012, Eq. (2) (fitted for
/// 10-60 degree incidence), sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2. It already contains the
/// disparity quantisation.
inline double kinectAxialSigma(double z) { return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4); }

/// Depth step (m) of one disparity quantum at z: d = f b / z, so |dz/dd| = z^2 / (f b).
inline double quantisationDepthStep(double z, double focal_px, double baseline_m, double step_px) {
  return z * z / (focal_px * baseline_m) * step_px;
}

/// sigma(z) split into the parts a structured-light sensor shows: a static per-pixel part fixed by
/// the projected pattern, a temporal part redrawn every frame, and the quantisation of disparity
/// (uniform over one step: variance step^2 / 12). static^2 + temporal^2 + quantisation^2 = sigma^2
/// while quantisation alone stays below sigma (true for the Kinect fit at z <= 4 m).
struct NoiseSplit {
  double total = 0.0;         // m
  double static_part = 0.0;   // m
  double temporal = 0.0;      // m
  double quantisation = 0.0;  // m (standard deviation of the rounding error)
};

inline NoiseSplit splitKinectNoise(double z, double focal_px, double baseline_m, const NoiseSettings& s) {
  NoiseSplit n;
  n.total = kinectAxialSigma(z);
  n.temporal = s.temporal_fraction * n.total;
  n.quantisation = quantisationDepthStep(z, focal_px, baseline_m, s.disparity_step) / std::sqrt(12.0);
  const double rest = n.total * n.total - n.temporal * n.temporal - n.quantisation * n.quantisation;
  n.static_part = rest > 0.0 ? std::sqrt(rest) : 0.0;
  return n;
}

}  // namespace tactex::sim
