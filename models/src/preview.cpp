#include <tactex/models/preview.hpp>

#include <algorithm>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace tactex {

Rgb8 turbo(double t) {
  t = std::clamp(t, 0.0, 1.0);
  // Polynomial fit of the Turbo map (Google AI blog, 2019), channels in [0, 1].
  auto poly = [t](double c0, double c1, double c2, double c3, double c4, double c5) {
    return c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * c5))));
  };
  const double r = poly(0.13572138, 4.61539260, -42.66032258, 132.13108234, -152.94239396, 59.28637943);
  const double g = poly(0.09140261, 2.19418839, 4.84296658, -14.18503333, 4.27729857, 2.82956604);
  const double b = poly(0.10667330, 12.64194608, -60.58204836, 110.36276771, -89.90310912, 27.34824973);
  auto to8 = [](double x) { return static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(x, 0.0, 1.0))); };
  return {to8(r), to8(g), to8(b)};
}

Image<Rgb8> depthPreview(const RgbdFrame& frame, double near, double far, const DepthPreviewColors& colors) {
  if (!(near < far)) {
    near = std::numeric_limits<double>::infinity();
    far = 0.0;
    for (size_t i = 0; i < frame.depth.size(); ++i)
      if (frame.status.data[i] == DepthStatus::kValid) {
        near = std::min(near, static_cast<double>(frame.depth.data[i]));
        far = std::max(far, static_cast<double>(frame.depth.data[i]));
      }
    if (!(near < far)) far = near + 1.0;
  }
  Image<Rgb8> out(frame.width(), frame.height());
  for (size_t i = 0; i < out.size(); ++i) {
    switch (frame.status.data[i]) {
      case DepthStatus::kValid: out.data[i] = turbo((far - frame.depth.data[i]) / (far - near)); break;
      case DepthStatus::kShadow: out.data[i] = colors.shadow; break;
      case DepthStatus::kOutOfRange: out.data[i] = colors.out_of_range; break;
      case DepthStatus::kGrazing: out.data[i] = colors.grazing; break;
      case DepthStatus::kNoMeasurement: out.data[i] = colors.no_measurement; break;
    }
  }
  return out;
}

Image<Rgb8> sideBySide(const std::vector<Image<Rgb8>>& images, int gap, Rgb8 gap_color) {
  if (images.empty()) return {};
  const int height = images.front().height;
  int width = 0;
  for (const auto& image : images) {
    if (image.height != height) throw std::invalid_argument("sideBySide: images differ in height");
    width += image.width;
  }
  width += gap * static_cast<int>(images.size() - 1);
  Image<Rgb8> out(width, height, gap_color);
  int x0 = 0;
  for (const auto& image : images) {
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < image.width; ++u) out(x0 + u, v) = image(u, v);
    x0 += image.width + gap;
  }
  return out;
}

Image<Rgb8> contactSheet(const std::vector<Image<Rgb8>>& images, int columns, int shrink, int gap, Rgb8 gap_color) {
  if (images.empty()) return {};
  if (columns < 1 || shrink < 1 || gap < 0) throw std::invalid_argument("contactSheet: bad layout");
  const int w = images.front().width / shrink, h = images.front().height / shrink;
  const int n = static_cast<int>(images.size());
  const int cols = std::min(columns, n), rows = (n + columns - 1) / columns;
  Image<Rgb8> out(cols * w + (cols - 1) * gap, rows * h + (rows - 1) * gap, gap_color);
  for (int k = 0; k < n; ++k) {
    const Image<Rgb8>& image = images[static_cast<size_t>(k)];
    if (image.width != images.front().width || image.height != images.front().height)
      throw std::invalid_argument("contactSheet: images differ in size");
    const int x0 = (k % columns) * (w + gap), y0 = (k / columns) * (h + gap);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        int r = 0, g = 0, b = 0;
        for (int dv = 0; dv < shrink; ++dv)
          for (int du = 0; du < shrink; ++du) {
            const Rgb8& p = image(u * shrink + du, v * shrink + dv);
            r += p.r;
            g += p.g;
            b += p.b;
          }
        const int area = shrink * shrink;
        out(x0 + u, y0 + v) = Rgb8{static_cast<std::uint8_t>(r / area), static_cast<std::uint8_t>(g / area),
                                   static_cast<std::uint8_t>(b / area)};
      }
  }
  return out;
}

void drawLine(Image<Rgb8>& image, const Eigen::Vector2d& a, const Eigen::Vector2d& b, Rgb8 color, int thickness,
              bool arrow) {
  const double length = (b - a).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(length * 2)));
  const int r = std::max(0, thickness / 2);
  auto dot = [&](const Eigen::Vector2d& p) {
    for (int dv = -r; dv <= r; ++dv)
      for (int du = -r; du <= r; ++du) {
        const int u = static_cast<int>(std::lround(p.x())) + du, v = static_cast<int>(std::lround(p.y())) + dv;
        if (image.contains(u, v)) image(u, v) = color;
      }
  };
  for (int k = 0; k <= steps; ++k) dot(a + (b - a) * (static_cast<double>(k) / steps));
  if (arrow && length > 1.0) {
    const Eigen::Vector2d back = (a - b) / length * std::min(12.0, 0.4 * length);
    for (double angle : {0.5, -0.5}) {
      const Eigen::Vector2d wing = Eigen::Rotation2Dd(angle) * back;
      drawLine(image, b, b + wing, color, thickness, false);
    }
  }
}

Image<Rgb8> histogramImage(const std::vector<size_t>& counts, int width, int height, Rgb8 bar) {
  Image<Rgb8> out(width, height, Rgb8{255, 255, 255});
  if (counts.empty()) return out;
  size_t top = 1;
  for (size_t c : counts) top = std::max(top, c);
  const double log_top = std::log10(static_cast<double>(top) + 1.0);
  const int n = static_cast<int>(counts.size());
  for (int k = 0; k < n; ++k) {
    const double h = std::log10(static_cast<double>(counts[static_cast<size_t>(k)]) + 1.0) / log_top;
    const int bar_height = static_cast<int>(std::lround(h * (height - 1)));
    for (int u = k * width / n; u < (k + 1) * width / n - 1; ++u)
      for (int v = height - bar_height; v < height; ++v) out(u, v) = bar;
  }
  return out;
}

std::string previewFileName(const std::string& what, int state) {
  char number[16];
  std::snprintf(number, sizeof(number), "%03d", state);
  return what + "_state" + number + ".png";
}

Rgb8 instanceColor(std::uint16_t mask_value) {
  // A qualitative palette (Tableau 10 without its grey), cycled: neighbouring values stay distinct.
  static constexpr Rgb8 kPalette[] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44}, {214, 39, 40}, {148, 103, 189},
                                      {140, 86, 75},  {227, 119, 194}, {188, 189, 34}, {23, 190, 207}};
  constexpr size_t n = sizeof(kPalette) / sizeof(kPalette[0]);
  return kPalette[(mask_value + n - 1) % n];
}

void tintMask(Image<Rgb8>& image, const Image<std::uint8_t>& mask, Rgb8 c, double alpha) {
  if (!mask.sameSize(image.width, image.height)) throw std::invalid_argument("tintMask: the mask differs in size");
  const auto mix = [alpha](std::uint8_t a, std::uint8_t b) { return static_cast<std::uint8_t>(std::lround((1 - alpha) * a + alpha * b)); };
  for (size_t i = 0; i < image.size(); ++i) {
    if (!mask.data[i]) continue;
    Rgb8& p = image.data[i];
    p = Rgb8{mix(p.r, c.r), mix(p.g, c.g), mix(p.b, c.b)};
  }
}

Image<Rgb8> maskOverlay(const Image<Rgb8>& color, const Image<std::uint16_t>& instance, double alpha) {
  Image<Rgb8> out = color;
  if (instance.empty() || !instance.sameSize(color.width, color.height)) return out;
  auto blend = [alpha](std::uint8_t a, std::uint8_t b) {
    return static_cast<std::uint8_t>(std::lround((1.0 - alpha) * a + alpha * b));
  };
  for (int v = 0; v < color.height; ++v)
    for (int u = 0; u < color.width; ++u) {
      const std::uint16_t m = instance(u, v);
      if (m == 0) continue;
      const Rgb8 tint = instanceColor(m);
      const bool edge = (u + 1 < color.width && instance(u + 1, v) != m) || (u > 0 && instance(u - 1, v) != m) ||
                        (v + 1 < color.height && instance(u, v + 1) != m) || (v > 0 && instance(u, v - 1) != m);
      Rgb8& px = out(u, v);
      px = edge ? tint : Rgb8{blend(px.r, tint.r), blend(px.g, tint.g), blend(px.b, tint.b)};
    }
  return out;
}

}  // namespace tactex
