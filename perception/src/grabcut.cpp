// GrabCut refinement of a projected mask on the colour image (thesis Sec. 5.2.2's suggestion).

#include <tactex/perception/projection.hpp>

#include "square_kernel.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <stdexcept>

namespace tactex::perception {

namespace {

using detail::squareKernel;

// GrabCut fits 5-component colour GMMs to either side (k-means needs at least that many samples).
constexpr int kMinSamples = 5;

// Restores OpenCV's thread-local RNG (k-means seeding inside grabCut draws from it) on scope exit.
class FixedRng {
 public:
  explicit FixedRng(std::uint64_t seed) : saved_(cv::theRNG()) { cv::theRNG() = cv::RNG(seed); }
  ~FixedRng() { cv::theRNG() = saved_; }
  FixedRng(const FixedRng&) = delete;
  FixedRng& operator=(const FixedRng&) = delete;

 private:
  cv::RNG saved_;
};

}  // namespace

Image<std::uint8_t> refineWithGrabCut(const Image<std::uint8_t>& mask, const Image<Rgb8>& color,
                                      const GrabCutSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("GrabCutSettings: " + problem);
  if (color.empty()) return mask;
  if (!color.sameSize(mask.width, mask.height))
    throw std::invalid_argument("refineWithGrabCut: mask and colour image differ in size");

  // Bounding box of the mask, grown by the band: GrabCut runs on this crop only.
  int u_min = mask.width, u_max = -1, v_min = mask.height, v_max = -1;
  for (int v = 0; v < mask.height; ++v)
    for (int u = 0; u < mask.width; ++u)
      if (mask(u, v)) {
        u_min = std::min(u_min, u), u_max = std::max(u_max, u);
        v_min = std::min(v_min, v), v_max = std::max(v_max, v);
      }
  if (u_max < 0) return mask;
  const int band = std::min(settings.band_px, std::max(mask.width, mask.height));
  const int x0 = std::max(0, u_min - band), x1 = std::min(mask.width - 1, u_max + band);
  const int y0 = std::max(0, v_min - band), y1 = std::min(mask.height - 1, v_max + band);
  const cv::Rect crop(x0, y0, x1 - x0 + 1, y1 - y0 + 1);

  // Seeds. The erosion runs on the whole mask, so that near the crop's edge it sees the real
  // neighbourhood; OpenCV's default border neither erodes nor dilates at the image edge.
  cv::Mat binary(mask.height, mask.width, CV_8UC1);
  for (int v = 0; v < mask.height; ++v)
    for (int u = 0; u < mask.width; ++u) binary.at<std::uint8_t>(v, u) = mask(u, v) ? 1 : 0;
  cv::Mat sure, near;
  if (settings.sure_erode_px > 0)
    cv::erode(binary, sure, squareKernel(settings.sure_erode_px));
  else
    sure = binary;
  cv::dilate(binary(crop), near, squareKernel(band));  // the crop holds all of the dilation
  cv::Mat seeds(crop.size(), CV_8UC1);
  int foreground = 0, background = 0;
  for (int y = 0; y < crop.height; ++y)
    for (int x = 0; x < crop.width; ++x) {
      const int u = x0 + x, v = y0 + y;
      std::uint8_t label = cv::GC_BGD;
      if (sure.at<std::uint8_t>(v, u))
        label = cv::GC_FGD;
      else if (binary.at<std::uint8_t>(v, u))
        label = cv::GC_PR_FGD;
      else if (near.at<std::uint8_t>(y, x))
        label = cv::GC_PR_BGD;
      seeds.at<std::uint8_t>(y, x) = label;
      (label == cv::GC_FGD || label == cv::GC_PR_FGD ? foreground : background) += 1;
    }
  if (foreground < kMinSamples || background < kMinSamples) return mask;  // nothing to fit a model to

  cv::Mat bgr(crop.size(), CV_8UC3);
  for (int y = 0; y < crop.height; ++y)
    for (int x = 0; x < crop.width; ++x) {
      const Rgb8& c = color(x0 + x, y0 + y);
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(c.b, c.g, c.r);
    }

  cv::Mat bgd_model, fgd_model;
  {
    const FixedRng fixed(0);  // reproducible k-means initialisation of the GMMs
    cv::grabCut(bgr, seeds, cv::Rect(), bgd_model, fgd_model, settings.iterations, cv::GC_INIT_WITH_MASK);
  }

  Image<std::uint8_t> out(mask.width, mask.height, 0);
  for (int y = 0; y < crop.height; ++y)
    for (int x = 0; x < crop.width; ++x) {
      const std::uint8_t label = seeds.at<std::uint8_t>(y, x);
      if (label == cv::GC_FGD || label == cv::GC_PR_FGD) out(x0 + x, y0 + y) = 1;
    }
  return out;
}

}  // namespace tactex::perception
