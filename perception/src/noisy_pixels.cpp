#include <tactex/perception/noisy_pixels.hpp>

#include <cmath>
#include <stdexcept>

namespace tactex::perception {

std::string NoisyPixelSettings::validate() const {
  if (!(eps_std > 0.0)) return "eps_std must be positive";
  if (!(max_missing_fraction >= 0.0 && max_missing_fraction < 1.0)) return "max_missing_fraction must be in [0, 1)";
  return "";
}

const char* toString(NoisyPixelStatus status) {
  switch (status) {
    case NoisyPixelStatus::kOk: return "ok";
    case NoisyPixelStatus::kSingleFrame: return "single_frame";
    case NoisyPixelStatus::kNoValidPixels: return "no_valid_pixels";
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
  if (!any_valid) s.status = NoisyPixelStatus::kNoValidPixels;
  else if (s.frames == 1) s.status = NoisyPixelStatus::kSingleFrame;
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
