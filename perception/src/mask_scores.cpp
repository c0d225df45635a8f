// Scores of a mask against ground truth (thesis Sec. 5.2, Fig. 5.8).
// Empty cases: recall is 1 when there is no truth pixel (nothing to find), precision 1 when nothing
// is labelled, IoU 1 when both are empty; the false-positive rate is 0 without false positives and
// +infinity with false positives but no truth pixel.

#include <tactex/perception/mask_scores.hpp>

#include <limits>
#include <stdexcept>

namespace tactex::perception {

MaskScores scoreMask(const Image<std::uint8_t>& mask, const Image<std::uint16_t>& truth, std::uint16_t truth_value,
                     const Image<std::uint8_t>* ignore) {
  if (!mask.sameSize(truth.width, truth.height))
    throw std::invalid_argument("scoreMask: mask and ground truth differ in size");
  if (ignore && !ignore->sameSize(truth.width, truth.height))
    throw std::invalid_argument("scoreMask: ignore mask and ground truth differ in size");

  MaskScores s;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (ignore && ignore->data[i]) continue;
    const bool object = truth.data[i] == truth_value;
    const bool labelled = mask.data[i] != 0;
    s.truth_pixels += object;
    s.labelled_pixels += labelled;
    s.true_positives += object && labelled;
  }
  const size_t false_positives = s.labelled_pixels - s.true_positives;
  const size_t union_pixels = s.truth_pixels + false_positives;
  const auto ratio = [](size_t a, size_t b) { return static_cast<double>(a) / static_cast<double>(b); };
  s.recall = s.truth_pixels > 0 ? ratio(s.true_positives, s.truth_pixels) : 1.0;
  if (s.truth_pixels > 0)
    s.false_positive_rate = ratio(false_positives, s.truth_pixels);
  else
    s.false_positive_rate = false_positives > 0 ? std::numeric_limits<double>::infinity() : 0.0;
  s.precision = s.labelled_pixels > 0 ? ratio(s.true_positives, s.labelled_pixels) : 1.0;
  s.iou = union_pixels > 0 ? ratio(s.true_positives, union_pixels) : 1.0;
  return s;
}

}  // namespace tactex::perception
