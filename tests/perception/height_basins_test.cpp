// Touching objects in a height map (perception::splitAtSaddles): two rocks meeting at a saddle are
// two pieces exactly when the lower one's peak rises far enough above it, and the pieces cover the
// mask.

#include <tactex/perception/height_basins.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace tactex {
namespace {

/// Rocks as Gaussian domes (m) on a 60 x 40 grid, touching rocks as the upper envelope of theirs;
/// the mask is where they stand above 1.5 mm.
struct Domes {
  Image<float> height{60, 40, 0.0f};
  Image<std::uint8_t> mask{60, 40, 0};
  static double dome(double u, double v, double u0, double v0, double peak, double sigma) {
    return peak * std::exp(-((u - u0) * (u - u0) + (v - v0) * (v - v0)) / (2 * sigma * sigma));
  }
  void add(double u0, double v0, double peak, double sigma) {
    for (int v = 0; v < height.height; ++v)
      for (int u = 0; u < height.width; ++u)
        height(u, v) = std::max(height(u, v), static_cast<float>(dome(u, v, u0, v0, peak, sigma)));
    for (size_t i = 0; i < mask.data.size(); ++i) mask.data[i] = height.data[i] > 0.0015f ? 1 : 0;
  }
};

TEST(HeightBasins, TwoTouchingRocksAreTwoPiecesWhenTheLowerOnesPeakIsProminent) {
  // A 30 mm rock and a 12 mm one at distances from 6 to 16 pixels: the saddle between them falls
  // as they part. The rule (defaults): apart when 12 mm - saddle >= max(2 mm, 0.3 x 12 mm).
  int split = 0, merged = 0;
  for (int d = 6; d <= 16; ++d) {
    Domes b;
    b.add(20, 20, 0.030, 5.0);
    b.add(20 + d, 20, 0.012, 3.0);
    const perception::HeightBasins h = perception::splitAtSaddles(b.height, b.mask);
    // The saddle on the line between the centres (the envelope's lowest point there), and whether
    // the small rock's peak is a peak of the envelope at all.
    double saddle = 1.0;
    for (int u = 20; u <= 20 + d; ++u) saddle = std::min(saddle, static_cast<double>(b.height(u, 20)));
    const double low_peak = b.height(20 + d, 20);
    const bool own_peak = Domes::dome(20 + d, 20, 20, 20, 0.030, 5.0) < 0.012;
    const bool apart = own_peak && low_peak - saddle >= std::max(0.002, 0.3 * low_peak) + 1e-4;
    const bool together = !own_peak || low_peak - saddle < std::max(0.002, 0.3 * low_peak) - 1e-4;
    if (apart) {
      ++split;
      ASSERT_EQ(h.count, 2) << "distance " << d;
      EXPECT_EQ(h.labels(20, 20), 1);  // numbered from the highest peak
      EXPECT_EQ(h.labels(20 + d, 20), 2);
    } else if (together) {
      ++merged;
      EXPECT_EQ(h.count, 1) << "distance " << d;
    }
    for (size_t i = 0; i < b.mask.data.size(); ++i) EXPECT_EQ(h.labels.data[i] > 0, b.mask.data[i] != 0);
  }
  EXPECT_GE(split, 3);
  EXPECT_GE(merged, 3);
}

TEST(HeightBasins, TheRelativeRuleKeepsTwoTopsOfOneRockTogether) {
  // Two 20 mm tops with a 15 mm saddle: 5 mm clears the 2 mm absolute rule, not 0.3 x 20 mm.
  Domes b;
  b.add(20, 20, 0.020, 4.0);
  b.add(20 + 2.0 * 4.0 * std::sqrt(-2.0 * std::log(0.75)), 20, 0.020, 4.0);  // crossing at 15 mm
  EXPECT_EQ(perception::splitAtSaddles(b.height, b.mask).count, 1);
  perception::HeightBasinSettings absolute_only;
  absolute_only.relative_prominence = 0.0;
  EXPECT_EQ(perception::splitAtSaddles(b.height, b.mask, absolute_only).count, 2);
  // Rocks apart (the mask not connected) are two pieces whatever the rule.
  Domes apart;
  apart.add(12, 20, 0.010, 3.0);
  apart.add(45, 20, 0.010, 3.0);
  perception::HeightBasinSettings never;
  never.min_prominence = 1.0;  // m
  EXPECT_EQ(perception::splitAtSaddles(apart.height, apart.mask, never).count, 2);
}

TEST(HeightBasins, MismatchedImagesAndBadSettingsAreErrors) {
  EXPECT_THROW(perception::splitAtSaddles(Image<float>(4, 4, 0.0f), Image<std::uint8_t>(4, 5, 1)), std::invalid_argument);
  perception::HeightBasinSettings bad;
  bad.relative_prominence = 1.5;
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_THROW(perception::splitAtSaddles(Image<float>(4, 4, 0.0f), Image<std::uint8_t>(4, 4, 1), bad), std::invalid_argument);
}

}  // namespace
}  // namespace tactex
