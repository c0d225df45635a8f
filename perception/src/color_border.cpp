#include <tactex/perception/color_border.hpp>

#include "square_kernel.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <stdexcept>
#include <vector>

namespace tactex::perception {

namespace {

using detail::squareKernel;

/// Sums over the samples of one side (r, g, b, count), as a summed-area table of the region of interest.
class SideSums {
 public:
  SideSums(const cv::Mat& samples, const Image<Rgb8>& color, const cv::Rect& roi)
      : w_(roi.width + 1), table_(static_cast<size_t>(roi.width + 1) * static_cast<size_t>(roi.height + 1)) {
    for (int y = 0; y < roi.height; ++y) {
      std::array<double, 4> row{};
      for (int x = 0; x < roi.width; ++x) {
        if (samples.at<std::uint8_t>(y, x)) {
          const Rgb8& c = color(roi.x + x, roi.y + y);
          row[0] += c.r, row[1] += c.g, row[2] += c.b, row[3] += 1.0;
        }
        const std::array<double, 4>& up = at(x + 1, y);
        std::array<double, 4>& here = at(x + 1, y + 1);
        for (int k = 0; k < 4; ++k) here[k] = up[k] + row[k];
      }
    }
  }
  /// Sums over the ROI's pixels [x0, x1) x [y0, y1).
  std::array<double, 4> sum(int x0, int y0, int x1, int y1) const {
    std::array<double, 4> s{};
    for (int k = 0; k < 4; ++k) s[k] = at(x1, y1)[k] - at(x0, y1)[k] - at(x1, y0)[k] + at(x0, y0)[k];
    return s;
  }

 private:
  std::array<double, 4>& at(int x, int y) { return table_[static_cast<size_t>(y) * static_cast<size_t>(w_) + static_cast<size_t>(x)]; }
  const std::array<double, 4>& at(int x, int y) const {
    return table_[static_cast<size_t>(y) * static_cast<size_t>(w_) + static_cast<size_t>(x)];
  }
  int w_;
  std::vector<std::array<double, 4>> table_;
};

}  // namespace

std::string ColorBorderSettings::validate() const {
  if (band < 1) return "band must be at least 1";
  if (gap < 0) return "gap must be >= 0";
  if (window < band + gap + 1) return "window must be at least band + gap + 1";
  if (min_samples < 1) return "min_samples must be at least 1";
  if (!(min_contrast >= 0.0)) return "min_contrast must be >= 0";
  return {};
}

ColorBorderResult settleBorderByColor(ProjectedMask& out, const Image<Rgb8>& color, const Image<float>& view_depth,
                                      const ColorBorderSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("ColorBorderSettings: " + problem);
  const int W = out.mask.width, H = out.mask.height;
  if (!color.sameSize(W, H) || !out.depth.sameSize(W, H) || (!view_depth.empty() && !view_depth.sameSize(W, H)))
    throw std::invalid_argument("settleBorderByColor: the mask, its depth, the colour and the view's depth differ in size");
  ColorBorderResult result;
  // The region of interest: the mask's bounding box, grown by what the windows reach.
  int u0 = W, u1 = -1, v0 = H, v1 = -1;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      if (out.mask(u, v)) u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  if (u1 < 0) return result;
  const int grow = settings.band + settings.window;
  const int bx = std::max(0, u0 - grow), by = std::max(0, v0 - grow);
  const cv::Rect box(bx, by, std::min(W - 1, u1 + grow) - bx + 1, std::min(H - 1, v1 + grow) - by + 1);
  cv::Mat mask(box.height, box.width, CV_8U);
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x) mask.at<std::uint8_t>(y, x) = out.mask(box.x + x, box.y + y) ? 255 : 0;
  // Beyond the image is neither side: erosion keeps, dilation adds nothing there.
  cv::Mat eroded, dilated, inside, outside;
  cv::erode(mask, eroded, squareKernel(settings.band));
  cv::dilate(mask, dilated, squareKernel(settings.band));
  cv::erode(mask, inside, squareKernel(settings.band + settings.gap));
  cv::dilate(mask, outside, squareKernel(settings.band + settings.gap));
  cv::bitwise_not(outside, outside);
  const SideSums object(inside, color, box), background(outside, color, box);
  const double min_contrast2 = settings.min_contrast * settings.min_contrast;
  std::vector<std::pair<int, int>> flips;  // decided after all are read: one pass over the original mask
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x) {
      const bool in = mask.at<std::uint8_t>(y, x) != 0;
      const bool in_band = in ? eroded.at<std::uint8_t>(y, x) == 0 : dilated.at<std::uint8_t>(y, x) != 0;
      if (!in_band) continue;
      const int x0 = std::max(0, x - settings.window), x1 = std::min(box.width, x + settings.window + 1);
      const int y0 = std::max(0, y - settings.window), y1 = std::min(box.height, y + settings.window + 1);
      const std::array<double, 4> so = object.sum(x0, y0, x1, y1), sb = background.sum(x0, y0, x1, y1);
      if (so[3] < settings.min_samples || sb[3] < settings.min_samples) {
        ++result.undecided;
        continue;
      }
      const Eigen::Vector3d mean_object(so[0] / so[3], so[1] / so[3], so[2] / so[3]);
      const Eigen::Vector3d mean_background(sb[0] / sb[3], sb[1] / sb[3], sb[2] / sb[3]);
      if ((mean_object - mean_background).squaredNorm() < min_contrast2) {
        ++result.undecided;
        continue;
      }
      const Rgb8& c = color(box.x + x, box.y + y);
      const Eigen::Vector3d rgb(c.r, c.g, c.b);
      const bool object_like = (rgb - mean_object).squaredNorm() < (rgb - mean_background).squaredNorm();
      if (object_like != in) flips.emplace_back(box.x + x, box.y + y);
    }
  for (const auto& [u, v] : flips) {
    const size_t i = out.mask.index(u, v);
    if (out.mask.data[i]) {
      out.mask.data[i] = 0, out.depth.data[i] = 0.0f, --out.pixels, ++result.removed;
    } else {
      out.mask.data[i] = 1, ++out.pixels, ++result.added;
      out.depth.data[i] = view_depth.empty() ? 0.0f : view_depth.data[i];
    }
  }
  return result;
}

}  // namespace tactex::perception
