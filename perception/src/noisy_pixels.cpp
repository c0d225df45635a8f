#include <tactex/perception/noisy_pixels.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tactex::perception {

std::string NoisyPixelSettings::validate() const {
  if (!(eps_std > 0.0)) return "eps_std must be positive";
  if (!(max_missing_fraction >= 0.0 && max_missing_fraction < 1.0)) return "max_missing_fraction must be in [0, 1)";
  if (!(max_drift > 0.0)) return "max_drift must be positive";
  return "";
}

const char* toString(NoisyPixelStatus status) {
  switch (status) {
    case NoisyPixelStatus::kOk: return "ok";
    case NoisyPixelStatus::kSingleFrame: return "single_frame";
    case NoisyPixelStatus::kNoValidPixels: return "no_valid_pixels";
    case NoisyPixelStatus::kMoved: return "moved";
  }
  return "?";
}

DepthStatistics filterNoisyPixels(const std::vector<const RgbdFrame*>& frames, const NoisyPixelSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("NoisyPixelSettings: " + problem);
  if (frames.empty()) throw std::invalid_argument("filterNoisyPixels: no frames");
  if (frames.size() > 255) throw std::invalid_argument("filterNoisyPixels: at most 255 frames");
  const int W = frames.front()->width(), H = frames.front()->height();
  for (const RgbdFrame* f : frames)
    if (f->width() != W || f->height() != H || !f->status.sameSize(W, H))
      throw std::invalid_argument("filterNoisyPixels: frames differ in size");

  DepthStatistics s;
  s.frames = static_cast<int>(frames.size());
  s.mean = Image<float>(W, H, 0.0f);
  s.stddev = Image<float>(W, H, 0.0f);
  s.samples = Image<std::uint8_t>(W, H, 0);
  s.reliable = Image<std::uint8_t>(W, H, 0);
  const size_t n_pixels = s.mean.size();
  // Two passes per pixel: the mean (Eq. 3.3), then the squared deviations from it (Eq. 3.4), which
  // is exact where a one-pass sum of squares would cancel at metre depths and millimetre spreads.
  std::vector<double> sum(n_pixels, 0.0);
  for (const RgbdFrame* f : frames)
    for (size_t i = 0; i < n_pixels; ++i)
      if (f->status.data[i] == DepthStatus::kValid) {
        sum[i] += f->depth.data[i];
        ++s.samples.data[i];
      }
  for (size_t i = 0; i < n_pixels; ++i)
    if (s.samples.data[i] > 0) s.mean.data[i] = static_cast<float>(sum[i] / s.samples.data[i]);
  std::vector<double> squares(n_pixels, 0.0);
  for (const RgbdFrame* f : frames)
    for (size_t i = 0; i < n_pixels; ++i)
      if (f->status.data[i] == DepthStatus::kValid) {
        const double e = f->depth.data[i] - s.mean.data[i];
        squares[i] += e * e;
      }

  const double min_samples = (1.0 - settings.max_missing_fraction) * s.frames;
  bool any_valid = false;
  for (size_t i = 0; i < n_pixels; ++i) {
    const int n = s.samples.data[i];
    any_valid |= n > 0;
    if (n >= 2) s.stddev.data[i] = static_cast<float>(std::sqrt(squares[i] / (n - 1)));
    if (n == 0 || n < min_samples - 1e-9) {
      ++s.missing_count;
    } else if (s.stddev.data[i] > settings.eps_std) {
      ++s.noisy_count;
    } else {
      s.reliable.data[i] = 1;
      ++s.reliable_count;
    }
  }
  // Motion against noise: noise leaves the median depth change at zero; a moved camera or scene shifts
  // the depth of most pixels the same way.
  if (s.frames > 1) {
    const RgbdFrame& first = *frames.front();
    const RgbdFrame& last = *frames.back();
    std::vector<float> change;  // every 7th pixel is plenty for a median
    change.reserve(n_pixels / 7 + 1);
    for (size_t i = 0; i < n_pixels; i += 7)
      if (first.status.data[i] == DepthStatus::kValid && last.status.data[i] == DepthStatus::kValid)
        change.push_back(last.depth.data[i] - first.depth.data[i]);
    if (!change.empty()) {
      std::nth_element(change.begin(), change.begin() + static_cast<std::ptrdiff_t>(change.size() / 2), change.end());
      s.median_drift = change[change.size() / 2];
    }
  }
  if (!any_valid) s.status = NoisyPixelStatus::kNoValidPixels;
  else if (s.frames == 1) s.status = NoisyPixelStatus::kSingleFrame;
  else if (std::abs(s.median_drift) > settings.max_drift) s.status = NoisyPixelStatus::kMoved;
  return s;
}

RgbdFrame reliableMeanFrame(const DepthStatistics& stats, const RgbdFrame& like) {
  RgbdFrame out;
  out.color = like.color;
  out.time = like.time;
  out.depth = Image<float>(stats.mean.width, stats.mean.height, 0.0f);
  out.status = Image<DepthStatus>(stats.mean.width, stats.mean.height, DepthStatus::kNoMeasurement);
  for (size_t i = 0; i < out.depth.size(); ++i)
    if (stats.reliable.data[i]) {
      out.depth.data[i] = stats.mean.data[i];
      out.status.data[i] = DepthStatus::kValid;
    }
  return out;
}

}  // namespace tactex::perception
