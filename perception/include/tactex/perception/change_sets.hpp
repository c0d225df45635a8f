#pragma once
// Change sets between an old state P and a new state Q seen by a static camera (thesis Sec. 3.1,
// Figs. 3.2-3.3): corresponding points are the same pixel; C- holds old points that disappeared,
// C+ new points that appeared.

#include <tactex/models/image.hpp>
#include <tactex/perception/observation.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tactex::perception {

/// Axial depth noise of the sensor, sigma(z) = a + b (z - z0)^2 (m). The defaults are the Kinect /
/// Xtion fit of Nguyen, Izadi and Lovell (3DIMPVT 2012, Eq. 2); set them for another sensor.
struct DepthNoiseModel {
  double a = 0.0012;  // m
  double b = 0.0019;  // 1/m
  double z0 = 0.4;    // m
  double sigma(double z) const { return a + b * (z - z0) * (z - z0); }
};

struct ChangeSetSettings {
  DepthNoiseModel noise;
  double tau_sigmas = 2.0;   // tau(z) = max(tau_min, tau_sigmas * sigma(z)): depths closer than tau are "equal"
  double tau_min = 0.003;    // m
  bool use_color = false;    // thesis Sec. 3.1, last paragraph: equal depth but a colour change also counts
  double color_threshold = 60.0;  // Euclidean RGB distance (0..441) that makes a colour change
  std::string validate() const;   // "" when usable
  double tau(double z) const;     // m
};

struct ChangeSets {
  std::vector<std::uint32_t> minus;  // C-: pixel indices into the old view P
  std::vector<std::uint32_t> plus;   // C+: pixel indices into the new view Q
  size_t compared = 0;   // pixels reliable and valid in both views
  size_t equal = 0;      // |p_z - q_z| <= tau
  size_t closer = 0;     // q_z < p_z - tau: the new point is closer
  size_t farther = 0;    // q_z > p_z + tau: the new point is farther
  size_t color_changes = 0;  // equal depth, colour changed (counted whether or not use_color is on)
  // Beside the rules (our addition): pixels one view measured nothing at in any frame
  // (Observation::unmeasured) and the other reliably. Not in C- or C+; the caller decides.
  std::vector<std::uint32_t> appeared;  // unmeasured in P, reliable in Q: pixel indices into Q
  std::vector<std::uint32_t> vanished;  // reliable in P, unmeasured in Q: pixel indices into P
  double seconds = 0.0;
};

/// Applies the rules of thesis Sec. 3.1 at every pixel reliable in both views:
///   |p_z - q_z| <= tau(p_z): no change (with use_color, a colour change adds q to C+ and p to C-);
///   q_z < p_z - tau: q in C+, and p in C- only where `object_mask_P` (the moved object's mask in P,
///                    from projecting its current model) is set: without a mask, no p;
///   q_z > p_z + tau: p in C-, q ignored.
/// Unreliable and invalid pixels never enter; those unmeasured in one view and reliable in the other
/// are listed apart (`appeared`, `vanished`). Throws std::invalid_argument when the views or the mask
/// differ in size.
ChangeSets computeChangeSets(const Observation& P, const Observation& Q, const ChangeSetSettings& settings = {},
                             const Image<std::uint8_t>* object_mask_P = nullptr);

/// The pixels of a view that are closer than in another view by more than tau (both reliable):
/// where the object stands in `view` but not in `other` if only that object moved between them. This
/// is C+ of (other -> view) and, equally, C- of (view -> other) under the farther rule.
/// A pixel rectangle [u0, u1) x [v0, v1).
struct PixelBox {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
};

std::vector<std::uint32_t> closerPixels(const Observation& view, const Observation& other,
                                        const ChangeSetSettings& settings = {});
/// The same, only inside `box` (clipped to the image).
std::vector<std::uint32_t> closerPixels(const Observation& view, const Observation& other, const PixelBox& box,
                                        const ChangeSetSettings& settings = {});

/// A binary mask (0/1) of the given pixels.
Image<std::uint8_t> pixelMask(int width, int height, const std::vector<std::uint32_t>& pixels);

}  // namespace tactex::perception
