#pragma once
// Pictures a person would rather look at than read: colour-mapped depth with the reasons for missing
// depth marked, and instance masks over the colour image.

#include <tactex/models/rgbd_frame.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace tactex {

/// Colours used in depth previews for pixels without a valid depth.
struct DepthPreviewColors {
  Rgb8 no_measurement{0, 0, 0};
  Rgb8 shadow{255, 0, 255};     // range shadow: magenta
  Rgb8 out_of_range{60, 60, 60};
  Rgb8 grazing{255, 255, 255};
};

/// Turbo colour map of depth between near (red) and far (blue), m; when near >= far the range is
/// taken from the frame's valid depths.
Image<Rgb8> depthPreview(const RgbdFrame& frame, double near = 0.0, double far = 0.0,
                         const DepthPreviewColors& colors = {});

/// The colour image with each instance (mask value > 0) tinted in its own colour and outlined.
Image<Rgb8> maskOverlay(const Image<Rgb8>& color, const Image<std::uint16_t>& instance, double alpha = 0.5);

/// Blends `color` into `image` with weight `alpha` wherever `mask` is non-zero (same size).
void tintMask(Image<Rgb8>& image, const Image<std::uint8_t>& mask, Rgb8 color, double alpha);

/// Images of one height placed left to right, separated by `gap` pixels of `gap_color`.
Image<Rgb8> sideBySide(const std::vector<Image<Rgb8>>& images, int gap = 4, Rgb8 gap_color = {255, 255, 255});

/// Images of one size shrunk by `shrink` (box filter) and laid out `columns` to a row, left to right
/// then top to bottom, `gap` pixels apart: e.g. one picture per scene state.
Image<Rgb8> contactSheet(const std::vector<Image<Rgb8>>& images, int columns, int shrink = 2, int gap = 4,
                         Rgb8 gap_color = {255, 255, 255});

/// Draws a line segment (pixel coordinates) `thickness` pixels wide, clipped to the image; with
/// `arrow`, an arrow head at b.
void drawLine(Image<Rgb8>& image, const Eigen::Vector2d& a, const Eigen::Vector2d& b, Rgb8 color, int thickness = 2,
              bool arrow = false);

/// Bar chart of a histogram (counts per bin), log-scaled bar heights, white background.
Image<Rgb8> histogramImage(const std::vector<size_t>& counts, int width = 400, int height = 200, Rgb8 bar = {200, 40, 40});

/// "WHAT_stateNNN.png": the file name of a per-state preview picture (e.g. depth of state 3).
std::string previewFileName(const std::string& what, int state);

/// A distinct colour for a mask value (a 9-colour qualitative palette, cycled).
Rgb8 instanceColor(std::uint16_t mask_value);

/// Turbo colour map (Mikhailov 2019, polynomial approximation), t in [0, 1].
Rgb8 turbo(double t);

}  // namespace tactex
