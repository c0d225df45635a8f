// Mask scores (thesis Sec. 5.2, Fig. 5.8) on hand-made masks with counts worked out by hand.

#include <tactex/perception/mask_scores.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace tactex::perception {
namespace {

template <typename T>
Image<T> image(int w, int h, const std::vector<int>& values) {
  Image<T> out(w, h);
  for (size_t i = 0; i < values.size(); ++i) out.data[i] = static_cast<T>(values[i]);
  return out;
}

// Object 2 occupies pixels 0-3; pixels 5-6 are object 1 (not the one scored), the rest background.
const Image<std::uint16_t> kTruth = image<std::uint16_t>(5, 2, {2, 2, 2, 2, 0, 1, 1, 0, 0, 0});
const Image<std::uint8_t> kMask = image<std::uint8_t>(5, 2, {1, 1, 255, 0, 1, 1, 0, 0, 0, 0});

TEST(MaskScoreTest, CountsAndRatiosOfAHandMadeMask) {
  const MaskScores s = scoreMask(kMask, kTruth, 2);
  EXPECT_EQ(s.truth_pixels, 4u);
  EXPECT_EQ(s.labelled_pixels, 5u);  // any non-zero value labels
  EXPECT_EQ(s.true_positives, 3u);
  EXPECT_DOUBLE_EQ(s.recall, 0.75);               // 3 / 4
  EXPECT_DOUBLE_EQ(s.false_positive_rate, 0.5);   // 2 false positives (background, other object) / 4
  EXPECT_DOUBLE_EQ(s.precision, 0.6);             // 3 / 5
  EXPECT_DOUBLE_EQ(s.iou, 0.5);                   // 3 / (4 + 2)
}

TEST(MaskScoreTest, ScoresTheRequestedObjectValue) {
  const MaskScores s = scoreMask(kMask, kTruth, 1);  // object 1: pixels 5, 6
  EXPECT_EQ(s.truth_pixels, 2u);
  EXPECT_EQ(s.true_positives, 1u);
  EXPECT_DOUBLE_EQ(s.recall, 0.5);
  EXPECT_DOUBLE_EQ(s.false_positive_rate, 2.0);  // 4 false positives / 2
  EXPECT_DOUBLE_EQ(s.precision, 0.2);
  EXPECT_DOUBLE_EQ(s.iou, 1.0 / 6.0);  // 1 / (2 + 4)
}

TEST(MaskScoreTest, IgnoredPixelsAreNotCounted) {
  const Image<std::uint8_t> ignore = image<std::uint8_t>(5, 2, {0, 0, 0, 1, 0, 1, 0, 0, 0, 0});
  const MaskScores s = scoreMask(kMask, kTruth, 2, &ignore);
  EXPECT_EQ(s.truth_pixels, 3u);     // pixel 3 ignored
  EXPECT_EQ(s.labelled_pixels, 4u);  // pixel 5 ignored
  EXPECT_EQ(s.true_positives, 3u);
  EXPECT_DOUBLE_EQ(s.recall, 1.0);
  EXPECT_DOUBLE_EQ(s.false_positive_rate, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.precision, 0.75);
  EXPECT_DOUBLE_EQ(s.iou, 0.75);
}

TEST(MaskScoreTest, EmptyCases) {
  const Image<std::uint8_t> nothing(5, 2, 0);
  const MaskScores none = scoreMask(nothing, kTruth, 7);  // no truth, nothing labelled: perfect
  EXPECT_EQ(none.truth_pixels, 0u);
  EXPECT_DOUBLE_EQ(none.recall, 1.0);
  EXPECT_DOUBLE_EQ(none.precision, 1.0);
  EXPECT_DOUBLE_EQ(none.iou, 1.0);
  EXPECT_DOUBLE_EQ(none.false_positive_rate, 0.0);

  const MaskScores missed = scoreMask(nothing, kTruth, 2);  // truth, nothing labelled
  EXPECT_DOUBLE_EQ(missed.recall, 0.0);
  EXPECT_DOUBLE_EQ(missed.precision, 1.0);
  EXPECT_DOUBLE_EQ(missed.iou, 0.0);
  EXPECT_DOUBLE_EQ(missed.false_positive_rate, 0.0);

  const MaskScores phantom = scoreMask(kMask, kTruth, 7);  // labelled, no truth
  EXPECT_DOUBLE_EQ(phantom.recall, 1.0);
  EXPECT_DOUBLE_EQ(phantom.precision, 0.0);
  EXPECT_DOUBLE_EQ(phantom.iou, 0.0);
  EXPECT_TRUE(std::isinf(phantom.false_positive_rate));

  const MaskScores exact = scoreMask(image<std::uint8_t>(5, 2, {1, 1, 1, 1, 0, 0, 0, 0, 0, 0}), kTruth, 2);
  EXPECT_DOUBLE_EQ(exact.iou, 1.0);
  EXPECT_DOUBLE_EQ(exact.false_positive_rate, 0.0);
}

TEST(MaskScoreTest, SizeMismatchThrows) {
  EXPECT_THROW(scoreMask(Image<std::uint8_t>(4, 2, 0), kTruth, 2), std::invalid_argument);
  const Image<std::uint8_t> ignore(5, 3, 0);
  EXPECT_THROW(scoreMask(kMask, kTruth, 2, &ignore), std::invalid_argument);
}

}  // namespace
}  // namespace tactex::perception
