// Segmentation by projecting the object model (thesis Sec. 3.4, Eq. 3.5-3.9), with a z-buffer,
// square splats, an occlusion test against the observed depth and a morphological closing.

#include <tactex/perception/projection.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tactex::perception {

namespace {

// Binary morphology with a square of radius r, separable: a pass along rows, then one along
// columns, each a running count over the window clipped to the w x h block (so outside the block
// counts as 0 for dilation and as 1 for erosion). O(1) per pixel whatever r.
enum class Op { kDilate, kErode };

inline std::uint8_t decide(int count, int len, Op op) {
  return static_cast<std::uint8_t>(op == Op::kDilate ? count > 0 : count == len);
}

void rows(const std::uint8_t* in, int in_stride, std::uint8_t* out, int out_stride, int w, int h, int r, Op op) {
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* a = in + static_cast<std::ptrdiff_t>(y) * in_stride;
    std::uint8_t* b = out + static_cast<std::ptrdiff_t>(y) * out_stride;
    int count = 0;
    for (int x = 0; x < std::min(r, w); ++x) count += a[x] != 0;
    for (int x = 0; x < w; ++x) {
      if (x + r < w) count += a[x + r] != 0;
      const int len = std::min(w - 1, x + r) - std::max(0, x - r) + 1;
      b[x] = decide(count, len, op);
      if (x - r >= 0) count -= a[x - r] != 0;
    }
  }
}

void cols(const std::uint8_t* in, int in_stride, std::uint8_t* out, int out_stride, int w, int h, int r, Op op,
          std::vector<int>& counts) {
  counts.assign(static_cast<size_t>(w), 0);
  int* c = counts.data();
  const auto add = [&](int y, int sign) {
    const std::uint8_t* a = in + static_cast<std::ptrdiff_t>(y) * in_stride;
    for (int x = 0; x < w; ++x) c[x] += sign * (a[x] != 0);
  };
  for (int y = 0; y < std::min(r, h); ++y) add(y, 1);
  for (int y = 0; y < h; ++y) {
    if (y + r < h) add(y + r, 1);
    const int len = std::min(h - 1, y + r) - std::max(0, y - r) + 1;
    std::uint8_t* b = out + static_cast<std::ptrdiff_t>(y) * out_stride;
    for (int x = 0; x < w; ++x) b[x] = decide(c[x], len, op);
    if (y - r >= 0) add(y - r, -1);
  }
}

}  // namespace

std::string ProjectionSettings::validate() const {
  if (!(std::isfinite(splat_size) && splat_size > 0.0)) return "splat_size must be positive";
  if (std::isnan(occlusion_tolerance)) return "occlusion_tolerance must be a number";
  if (std::isnan(see_through_tolerance)) return "see_through_tolerance must be a number";
  if (close_radius < 0) return "close_radius must not be negative";
  return "";
}

std::string GrabCutSettings::validate() const {
  if (iterations < 1) return "iterations must be at least 1";
  if (sure_erode_px < 0) return "sure_erode_px must not be negative";
  if (band_px < 1) return "band_px must be at least 1";
  return "";
}

Image<std::uint8_t> dilateMask(const Image<std::uint8_t>& mask, int radius) {
  if (radius < 0) throw std::invalid_argument("dilateMask: negative radius");
  if (radius == 0 || mask.empty()) return mask;
  Image<std::uint8_t> out(mask.width, mask.height, 0);
  std::vector<std::uint8_t> tmp(mask.size());
  std::vector<int> counts;
  rows(mask.data.data(), mask.width, tmp.data(), mask.width, mask.width, mask.height, radius, Op::kDilate);
  cols(tmp.data(), mask.width, out.data.data(), mask.width, mask.width, mask.height, radius, Op::kDilate, counts);
  return out;
}

ProjectedMask projectPoints(const std::vector<Eigen::Vector3f>& points_obj, const Isometry3& T_camera_obj,
                            const Intrinsics& K, const ProjectionSettings& settings,
                            const Image<float>* observed_depth) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("ProjectionSettings: " + problem);
  if (const std::string problem = K.validate(); !problem.empty())
    throw std::invalid_argument("ProjectionSettings: intrinsics: " + problem);
  if (observed_depth && !observed_depth->sameSize(K.width, K.height))
    throw std::invalid_argument("ProjectionSettings: observed_depth is " + std::to_string(observed_depth->width) +
                                "x" + std::to_string(observed_depth->height) + ", the intrinsics " +
                                std::to_string(K.width) + "x" + std::to_string(K.height));

  const int W = K.width, H = K.height;
  ProjectedMask out;
  out.mask = Image<std::uint8_t>(W, H, 0);
  out.depth = Image<float>(W, H, 0.0f);
  float* zbuf = out.depth.data.data();

  // Splat every point into the z-buffer; pixel (u, v) is the one whose centre is at (u, v).
  const Eigen::Matrix3d R = T_camera_obj.linear();
  const Eigen::Vector3d t = T_camera_obj.translation();
  int u_min = W, u_max = -1, v_min = H, v_max = -1;  // bounding box of the splats
  for (const Eigen::Vector3f& p_obj : points_obj) {
    if (!p_obj.allFinite()) continue;
    const Eigen::Vector3d p = R * p_obj.cast<double>() + t;
    if (!(p.z() > 0.0)) continue;
    // thesis Eq. (3.9): x = K (R | t) p, i.e. u = fx x/z + cx, v = fy y/z + cy
    const double u = K.fx * p.x() / p.z() + K.cx;
    const double v = K.fy * p.y() / p.z() + K.cy;
    // A square of edge splat_size (m) at depth z covers fx s / z pixels (at least one).
    const double hu = 0.5 * std::max(1.0, K.fx * settings.splat_size / p.z());
    const double hv = 0.5 * std::max(1.0, K.fy * settings.splat_size / p.z());
    // Pixels i with u - hu <= i < u + hu.
    const double u0 = std::ceil(u - hu), u1 = std::ceil(u + hu) - 1.0;
    const double v0 = std::ceil(v - hv), v1 = std::ceil(v + hv) - 1.0;
    if (!(u1 >= 0.0 && v1 >= 0.0 && u0 <= W - 1.0 && v0 <= H - 1.0)) continue;  // also NaN
    const int a0 = static_cast<int>(std::max(0.0, u0)), a1 = static_cast<int>(std::min(W - 1.0, u1));
    const int b0 = static_cast<int>(std::max(0.0, v0)), b1 = static_cast<int>(std::min(H - 1.0, v1));
    if (a0 > a1 || b0 > b1) continue;
    const float z = static_cast<float>(p.z());
    for (int b = b0; b <= b1; ++b) {
      float* row = zbuf + static_cast<std::ptrdiff_t>(b) * W;
      for (int a = a0; a <= a1; ++a)
        if (row[a] == 0.0f || z < row[a]) row[a] = z;
    }
    u_min = std::min(u_min, a0), u_max = std::max(u_max, a1);
    v_min = std::min(v_min, b0), v_max = std::max(v_max, b1);
  }
  if (u_max < 0) return out;

  const bool occlusion = observed_depth && settings.occlusion_tolerance > 0.0;
  const float tolerance = static_cast<float>(settings.occlusion_tolerance);
  const auto occluded = [&](size_t i) {  // the scene is measured closer than the model by more than the tolerance
    const float observed = observed_depth->data[i];
    return observed > 0.0f && observed < zbuf[i] - tolerance;
  };
  const bool see_through = observed_depth && settings.see_through_tolerance > 0.0;
  const float behind = static_cast<float>(settings.see_through_tolerance);
  const auto seen_through = [&](size_t i) {  // the view measures a surface behind the model: not the object
    const float observed = observed_depth->data[i];
    return observed > 0.0f && observed > zbuf[i] + behind;
  };

  // Work on the splats' bounding box grown by 2 r: the closing sets nothing beyond the box grown by
  // r, and the erosion windows of those pixels are clipped only at the image edge (which erodes nothing).
  const int r = std::min(settings.close_radius, std::max(W, H));  // larger radii act the same
  const int x0 = std::max(0, u_min - 2 * r), x1 = std::min(W - 1, u_max + 2 * r);
  const int y0 = std::max(0, v_min - 2 * r), y1 = std::min(H - 1, v_max + 2 * r);
  const int w = x1 - x0 + 1, h = y1 - y0 + 1;
  std::uint8_t* mask = out.mask.data.data() + static_cast<std::ptrdiff_t>(y0) * W + x0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = out.depth.index(x0 + x, y0 + y);
      if (zbuf[i] == 0.0f) continue;
      if (occlusion && occluded(i)) {
        ++out.occluded;
        continue;
      }
      if (see_through && seen_through(i)) {
        ++out.seen_through;
        continue;
      }
      mask[static_cast<std::ptrdiff_t>(y) * W + x] = 1;
    }

  if (r > 0) {  // closing: dilate, then erode (reused scratch: no allocation once warm)
    thread_local std::vector<std::uint8_t> s1, s2;
    thread_local std::vector<int> counts;
    const size_t n = static_cast<size_t>(w) * h;
    if (s1.size() < n) {
      s1.resize(n);
      s2.resize(n);
    }
    rows(mask, W, s1.data(), w, w, h, r, Op::kDilate);
    cols(s1.data(), w, s2.data(), w, w, h, r, Op::kDilate, counts);
    rows(s2.data(), w, s1.data(), w, w, h, r, Op::kErode);
    cols(s1.data(), w, mask, W, w, h, r, Op::kErode, counts);
    if (occlusion)  // the closing does not bring back what stands behind something else
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          std::uint8_t& m = mask[static_cast<std::ptrdiff_t>(y) * W + x];
          const size_t i = out.depth.index(x0 + x, y0 + y);
          if (m && zbuf[i] > 0.0f && occluded(i)) m = 0;
        }
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) out.pixels += mask[static_cast<std::ptrdiff_t>(y) * W + x];
  return out;
}

}  // namespace tactex::perception
