// settleBorderByColor: a projected mask whose border is off by a pixel is settled on the colour
// image's edge, within its band, and left alone where colour cannot tell the sides apart.

#include <tactex/perception/color_border.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>

namespace tactex::perception {
namespace {

constexpr int kW = 120, kH = 100;
constexpr double kCx = 58.3, kCy = 47.6, kRadius = 26.4;  // px: the object, a disc

bool inDisc(double u, double v, double grow = 0.0) { return std::hypot(u - kCx, v - kCy) <= kRadius + grow; }

/// The truth: pixel centres inside the disc.
Image<std::uint8_t> truthMask() {
  Image<std::uint8_t> m(kW, kH, 0);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) m(u, v) = inDisc(u, v);
  return m;
}

/// A camera's picture of the disc in `object` on `left` (u < kCx) and `right` backgrounds: each
/// pixel the mean of 4 x 4 samples over its area (a pixel's edge blends), plus seeded noise.
Image<Rgb8> picture(Rgb8 object, Rgb8 left, Rgb8 right, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise);
  Image<Rgb8> img(kW, kH);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      double c[3] = {0, 0, 0};
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) {
          const double x = u - 0.375 + 0.25 * a, y = v - 0.375 + 0.25 * b;
          const Rgb8 s = inDisc(x, y) ? object : (x < kCx ? left : right);
          c[0] += s.r / 16.0, c[1] += s.g / 16.0, c[2] += s.b / 16.0;
        }
      const auto level = [&](double x) { return static_cast<std::uint8_t>(std::clamp(x + n(rng), 0.0, 255.0) + 0.5); };
      img(u, v) = Rgb8{level(c[0]), level(c[1]), level(c[2])};
    }
  return img;
}

/// The disc's mask grown by `grow` px (negative: shrunk) and moved by (du, dv), as a projection.
ProjectedMask projection(double grow, double du = 0.0, double dv = 0.0) {
  ProjectedMask p;
  p.mask = Image<std::uint8_t>(kW, kH, 0);
  p.depth = Image<float>(kW, kH, 0.0f);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u)
      if (inDisc(u - du, v - dv, grow)) p.mask(u, v) = 1, p.depth(u, v) = 0.8f, ++p.pixels;
  return p;
}

struct Counts {
  size_t missed = 0, false_positives = 0;
};
Counts compare(const Image<std::uint8_t>& mask, const Image<std::uint8_t>& truth) {
  Counts c;
  for (size_t i = 0; i < mask.size(); ++i) c.missed += truth.data[i] && !mask.data[i], c.false_positives += !truth.data[i] && mask.data[i];
  return c;
}

const Rgb8 kStone{95, 98, 92}, kTable{140, 115, 85}, kBlue{40, 60, 150};

TEST(ColorBorder, AMaskOffByAPixelIsSettledOnTheColourEdge) {
  const Image<std::uint8_t> truth = truthMask();
  const Image<Rgb8> color = picture(kStone, kTable, kTable, 2.0, 1);
  const Image<float> view_depth(kW, kH, 0.9f);
  // Grown by a pixel, shrunk by one, moved by one: the border lands on the truth's.
  for (const auto& [grow, du, dv] : {std::tuple{1.0, 0.0, 0.0}, std::tuple{-1.0, 0.0, 0.0}, std::tuple{0.0, 1.0, -1.0}}) {
    ProjectedMask p = projection(grow, du, dv);
    const Counts before = compare(p.mask, truth);
    const ColorBorderResult r = settleBorderByColor(p, color, view_depth);
    const Counts after = compare(p.mask, truth);
    SCOPED_TRACE("grow " + std::to_string(grow) + " move " + std::to_string(du) + "," + std::to_string(dv));
    EXPECT_GE(before.missed + before.false_positives, 140u);
    // Of the 166 border pixels, those the edge halves are a toss-up between the truth's pixel centre
    // and the picture's area: 5 % of them.
    EXPECT_LE(after.missed + after.false_positives, 9u) << after.missed << " missed, " << after.false_positives << " false";
    // The pixel count and the depth follow the mask.
    size_t set = 0;
    for (size_t i = 0; i < p.mask.size(); ++i) {
      set += p.mask.data[i];
      if (!p.mask.data[i]) EXPECT_EQ(p.depth.data[i], 0.0f);
      else EXPECT_GT(p.depth.data[i], 0.0f);
    }
    EXPECT_EQ(set, p.pixels);
    // What moved is what was wrong: the pixels given up were the false ones, those taken the missed.
    EXPECT_GE(static_cast<double>(r.removed), 0.95 * static_cast<double>(before.false_positives));
    EXPECT_GE(static_cast<double>(r.added), 0.95 * static_cast<double>(before.missed));
  }
}

TEST(ColorBorder, TheBorderMovesByTheBandAtMost) {
  const Image<std::uint8_t> truth = truthMask();
  const Image<Rgb8> color = picture(kStone, kTable, kTable, 2.0, 3);
  for (const int band : {1, 2}) {
    ProjectedMask p = projection(-3.0);  // three pixels short all round
    const ProjectedMask before = p;
    ColorBorderSettings s;
    s.band = band;
    const ColorBorderResult r = settleBorderByColor(p, color, {}, s);
    EXPECT_EQ(r.removed, 0u);
    EXPECT_GT(r.added, 0u);
    for (int v = 0; v < kH; ++v)
      for (int u = 0; u < kW; ++u) {
        if (!p.mask(u, v) || before.mask(u, v)) continue;
        // Within `band` (chessboard) of the original mask, and on the object.
        bool near = false;
        for (int dv = -band; dv <= band; ++dv)
          for (int du = -band; du <= band; ++du) near = near || (before.mask.contains(u + du, v + dv) && before.mask(u + du, v + dv));
        EXPECT_TRUE(near) << u << "," << v;
        EXPECT_TRUE(truth(u, v)) << u << "," << v;
      }
    // The band's pixels are all the object's, so the misses fall by about the band's ring.
    const Counts b = compare(before.mask, truth), a = compare(p.mask, truth);
    EXPECT_LT(a.missed, b.missed);
    EXPECT_GT(a.missed, 0u);
  }
}

TEST(ColorBorder, NoDecisionWithoutContrastOrWithoutSamples) {
  // A stone on a table of nearly its colour: nothing changes, the band's pixels are undecided.
  const Image<Rgb8> flat = picture(kStone, Rgb8{100, 100, 95}, Rgb8{100, 100, 95}, 2.0, 4);
  ProjectedMask p = projection(1.0);
  const ProjectedMask before = p;
  const ColorBorderResult r = settleBorderByColor(p, flat, {});
  EXPECT_EQ(r.added + r.removed, 0u);
  EXPECT_GT(r.undecided, 100u);
  EXPECT_EQ(p.mask.data, before.mask.data);
  // A mask three pixels wide has no pixel two deep: no object samples, no decision.
  const Image<Rgb8> color = picture(kStone, kTable, kTable, 2.0, 5);
  ProjectedMask thin;
  thin.mask = Image<std::uint8_t>(kW, kH, 0);
  thin.depth = Image<float>(kW, kH, 0.0f);
  for (int v = 20; v < 80; ++v)
    for (int u = 10; u < 13; ++u) thin.mask(u, v) = 1, ++thin.pixels;
  const ProjectedMask thin_before = thin;
  EXPECT_EQ(settleBorderByColor(thin, color, {}).added, 0u);
  EXPECT_EQ(thin.mask.data, thin_before.mask.data);
  // An empty mask stays empty.
  ProjectedMask empty = projection(-100.0);
  ASSERT_EQ(empty.pixels, 0u);
  const ColorBorderResult e = settleBorderByColor(empty, color, {});
  EXPECT_EQ(e.added + e.removed + e.undecided, 0u);
}

TEST(ColorBorder, MisuseThrows) {
  const Image<Rgb8> color = picture(kStone, kTable, kTable, 0.0, 6);
  ProjectedMask p = projection(0.0);
  ColorBorderSettings bad;
  bad.band = 0;
  EXPECT_THROW(settleBorderByColor(p, color, {}, bad), std::invalid_argument);
  bad = {};
  bad.window = 1;
  EXPECT_THROW(settleBorderByColor(p, color, {}, bad), std::invalid_argument);
  EXPECT_THROW(settleBorderByColor(p, Image<Rgb8>(kW - 1, kH), {}), std::invalid_argument);
  EXPECT_THROW(settleBorderByColor(p, color, Image<float>(kW, kH + 1)), std::invalid_argument);
}

}  // namespace
}  // namespace tactex::perception
