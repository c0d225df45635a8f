#pragma once
// Scores of a segmentation against ground truth (the only place ground truth enters perception's
// numbers; callers read it from the capture). Thesis Sec. 5.2, Fig. 5.8.

#include <tactex/models/image.hpp>

#include <cstdint>

namespace tactex::perception {

struct MaskScores {
  size_t truth_pixels = 0;      // ground-truth object pixels
  size_t labelled_pixels = 0;   // pixels the mask sets
  size_t true_positives = 0;
  double recall = 0.0;          // correct object pixels / ground-truth object pixels
  double false_positive_rate = 0.0;  // background pixels labelled object / ground-truth object pixels (Fig. 5.8 right)
  double precision = 0.0;       // correct / labelled (1 when nothing is labelled)
  double iou = 0.0;             // |mask n truth| / |mask u truth|
};

/// Scores `mask` (non-zero = object) against the pixels of `truth` equal to `truth_value`. Pixels
/// where `ignore` is non-zero (if given; e.g. no ground truth) are not counted. Throws
/// std::invalid_argument when sizes differ.
MaskScores scoreMask(const Image<std::uint8_t>& mask, const Image<std::uint16_t>& truth, std::uint16_t truth_value,
                     const Image<std::uint8_t>* ignore = nullptr);

}  // namespace tactex::perception
