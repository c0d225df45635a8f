#include <tactex/perception/change_sets.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace tactex::perception {

std::string ChangeSetSettings::validate() const {
  if (!(noise.a >= 0.0 && noise.b >= 0.0 && std::isfinite(noise.z0))) return "noise: a and b must be >= 0";
  if (!(tau_sigmas >= 0.0)) return "tau_sigmas must be >= 0";
  if (!(tau_min > 0.0)) return "tau_min must be positive";
  if (!(color_threshold > 0.0)) return "color_threshold must be positive";
  return "";
}

double ChangeSetSettings::tau(double z) const { return std::max(tau_min, tau_sigmas * noise.sigma(z)); }

namespace {

void checkSizes(const Observation& P, const Observation& Q, const ChangeSetSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("ChangeSetSettings: " + problem);
  if (P.width() != Q.width() || P.height() != Q.height() || !P.frame.status.sameSize(P.width(), P.height()) ||
      !Q.frame.status.sameSize(Q.width(), Q.height()))
    throw std::invalid_argument("computeChangeSets: the views differ in size");
}

/// tau(z) tabulated every millimetre up to 8 m: the per-pixel test is one lookup.
class TauTable {
 public:
  explicit TauTable(const ChangeSetSettings& s) : table_(8001) {
    for (size_t k = 0; k < table_.size(); ++k) table_[k] = static_cast<float>(s.tau(static_cast<double>(k) * 1e-3));
  }
  float operator()(float z) const {
    // Clamped before the cast: converting NaN or a value beyond size_t (z = inf) is undefined.
    const float k = z * 1e3f + 0.5f;
    if (!(k >= 1.0f)) return table_.front();  // also NaN
    if (k >= static_cast<float>(table_.size() - 1)) return table_.back();
    return table_[static_cast<size_t>(k)];
  }

 private:
  std::vector<float> table_;
};

float colorDistance(const Rgb8& a, const Rgb8& b) {
  const float dr = static_cast<float>(a.r) - b.r, dg = static_cast<float>(a.g) - b.g, db = static_cast<float>(a.b) - b.b;
  return std::sqrt(dr * dr + dg * dg + db * db);
}

}  // namespace

ChangeSets computeChangeSets(const Observation& P, const Observation& Q, const ChangeSetSettings& settings,
                             const Image<std::uint8_t>* object_mask_P) {
  checkSizes(P, Q, settings);
  if (object_mask_P && !object_mask_P->sameSize(P.width(), P.height()))
    throw std::invalid_argument("computeChangeSets: the object mask differs in size from the views");
  const auto t0 = std::chrono::steady_clock::now();
  const TauTable tau(settings);
  const bool colors = !P.frame.color.empty() && !Q.frame.color.empty() && P.frame.color.sameSize(P.width(), P.height()) &&
                      Q.frame.color.sameSize(P.width(), P.height());
  const float color_threshold = static_cast<float>(settings.color_threshold);
  ChangeSets c;
  const size_t n = P.frame.depth.size();
  for (size_t i = 0; i < n; ++i) {
    if (!P.reliable(i) || !Q.reliable(i)) {  // unreliable and invalid pixels never enter
      if (P.unmeasured(i) && Q.reliable(i)) c.appeared.push_back(static_cast<std::uint32_t>(i));
      else if (P.reliable(i) && Q.unmeasured(i)) c.vanished.push_back(static_cast<std::uint32_t>(i));
      continue;
    }
    ++c.compared;
    const float pz = P.frame.depth.data[i], qz = Q.frame.depth.data[i];
    const float t = tau(pz);
    const auto pixel = static_cast<std::uint32_t>(i);
    if (qz < pz - t) {  // thesis Fig. 3.2: the new point is closer
      ++c.closer;
      c.plus.push_back(pixel);                                            // q is always in C+
      if (object_mask_P && object_mask_P->data[i]) c.minus.push_back(pixel);  // p only if it was the object
    } else if (qz > pz + t) {  // thesis Fig. 3.3: the new point is farther
      ++c.farther;
      c.minus.push_back(pixel);  // p is always in C-; q is left to ICP
    } else {                     // p_z = q_z within the sensor's noise: no structural change
      ++c.equal;
      if (colors && colorDistance(P.frame.color.data[i], Q.frame.color.data[i]) > color_threshold) {
        ++c.color_changes;
        if (settings.use_color) {  // thesis Sec. 3.1, last paragraph (off by default: light changes)
          c.plus.push_back(pixel);
          c.minus.push_back(pixel);
        }
      }
    }
  }
  // C- was filled in pixel order from two branches: it is sorted already.
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

std::vector<std::uint32_t> closerPixels(const Observation& view, const Observation& other, const ChangeSetSettings& settings) {
  return closerPixels(view, other, PixelBox{0, 0, view.width(), view.height()}, settings);
}

std::vector<std::uint32_t> closerPixels(const Observation& view, const Observation& other, const PixelBox& box,
                                        const ChangeSetSettings& settings) {
  checkSizes(view, other, settings);
  const TauTable tau(settings);
  std::vector<std::uint32_t> out;
  const int u0 = std::max(0, box.u0), u1 = std::min(view.width(), box.u1);
  const int v0 = std::max(0, box.v0), v1 = std::min(view.height(), box.v1);
  for (int v = v0; v < v1; ++v)
    for (int u = u0; u < u1; ++u) {
      const size_t i = static_cast<size_t>(v) * view.width() + u;
      if (!view.reliable(i) || !other.reliable(i)) continue;
      const float z = view.frame.depth.data[i], z_other = other.frame.depth.data[i];
      if (z < z_other - tau(z_other)) out.push_back(static_cast<std::uint32_t>(i));
    }
  return out;
}

Image<std::uint8_t> pixelMask(int width, int height, const std::vector<std::uint32_t>& pixels) {
  Image<std::uint8_t> mask(width, height, 0);
  for (const std::uint32_t i : pixels) {
    if (i >= mask.size()) throw std::invalid_argument("pixelMask: pixel index outside the image");
    mask.data[i] = 1;
  }
  return mask;
}

}  // namespace tactex::perception
