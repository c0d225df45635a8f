// rock paper Sec. 2, the three feature types (notebooks_docs/rocks.md, "Features").

#include <tactex/perception/rock_features.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tactex::perception {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Gaussian smoothing of `values` over the pixels where `weight` is 1 (normalised convolution).
cv::Mat smoothValid(const cv::Mat& values, const cv::Mat& weight, double sigma) {
  cv::Mat num, den;
  cv::GaussianBlur(values.mul(weight), num, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  cv::GaussianBlur(weight, den, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  cv::Mat out = num / cv::max(den, 1e-6);
  return out;
}

}  // namespace

std::string RockFeatureSettings::validate() const {
  if (edge_window < 3 || edge_window % 2 == 0) return "edge_window must be an odd number >= 3";
  if (!(edge_k >= 0.0) || !(edge_floor > 0.0)) return "edge_k must be >= 0 and edge_floor > 0";
  if (!(smooth_sigma > 0.0) || !(normal_smooth_sigma > 0.0)) return "smoothing sigmas must be positive";
  if (!(normal_angle_deg > 0.0 && normal_angle_deg < 90.0)) return "normal_angle_deg must be in (0, 90)";
  if (min_region_pixels < 1) return "min_region_pixels must be at least 1";
  if (normal_span < 1) return "normal_span must be at least 1";
  return "";
}

RockFeatures extractRockFeatures(const RangeImage& image, const RangeSensorGeometry& sensor,
                                 const RockFeatureSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("RockFeatureSettings: " + problem);
  if (const std::string problem = image.validate(); !problem.empty())
    throw std::invalid_argument("extractRockFeatures: " + problem);
  const auto t0 = std::chrono::steady_clock::now();
  const int W = image.width(), H = image.height();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Eigen::Vector3f C = sensor.camera.T_world_camera.translation().cast<float>();
  cv::Mat X(H, W, CV_32F), Y(H, W, CV_32F), Z(H, W, CV_32F), R(H, W, CV_32F), valid(H, W, CV_32F);
  RockFeatures out;
  out.range = Image<float>(W, H, nan);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector3f p = image.point(u, v);
      const bool ok = p.allFinite();
      valid.at<float>(v, u) = ok ? 1.0f : 0.0f;
      X.at<float>(v, u) = ok ? p.x() : 0.0f;
      Y.at<float>(v, u) = ok ? p.y() : 0.0f;
      Z.at<float>(v, u) = ok ? p.z() : 0.0f;
      R.at<float>(v, u) = ok ? (p - C).norm() : 0.0f;
      if (ok) out.range(u, v) = R.at<float>(v, u);
    }
  cv::Mat all_valid;  // 3 x 3 neighbourhood fully measured: only there is a gradient defined
  cv::erode(valid, all_valid, cv::Mat::ones(3, 3, CV_8U), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));

  // Surface discontinuities: |grad r| (Sobel, per pixel), thresholded by the window's statistics.
  cv::Mat gx, gy, magnitude;
  cv::Sobel(R, gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(R, gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0.0, cv::BORDER_REPLICATE);
  cv::magnitude(gx, gy, magnitude);
  magnitude = magnitude.mul(all_valid);
  const cv::Size window(settings.edge_window, settings.edge_window);
  cv::Mat sum, sum_sq, count;
  cv::boxFilter(magnitude, sum, CV_32F, window, cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  cv::boxFilter(magnitude.mul(magnitude), sum_sq, CV_32F, window, cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  cv::boxFilter(all_valid, count, CV_32F, window, cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  out.edge_magnitude = Image<float>(W, H, 0.0f);

  // Surface-normal discontinuities: smoothed coordinates, normals from central differences, the
  // normals smoothed again, then the smallest dot product with the 4-neighbours.
  const cv::Mat Xs = smoothValid(X, valid, settings.smooth_sigma), Ys = smoothValid(Y, valid, settings.smooth_sigma),
                Zs = smoothValid(Z, valid, settings.smooth_sigma);
  cv::Mat Nx(H, W, CV_32F, 0.0f), Ny(H, W, CV_32F, 0.0f), Nz(H, W, CV_32F, 0.0f);
  for (int v = 1; v + 1 < H; ++v)
    for (int u = 1; u + 1 < W; ++u) {
      if (all_valid.at<float>(v, u) == 0.0f) continue;
      const Eigen::Vector3f du(Xs.at<float>(v, u + 1) - Xs.at<float>(v, u - 1), Ys.at<float>(v, u + 1) - Ys.at<float>(v, u - 1),
                               Zs.at<float>(v, u + 1) - Zs.at<float>(v, u - 1));
      const Eigen::Vector3f dv(Xs.at<float>(v + 1, u) - Xs.at<float>(v - 1, u), Ys.at<float>(v + 1, u) - Ys.at<float>(v - 1, u),
                               Zs.at<float>(v + 1, u) - Zs.at<float>(v - 1, u));
      Eigen::Vector3f n = du.cross(dv);
      const float len = n.norm();
      if (!(len > 0.0f)) continue;
      n /= len;
      const Eigen::Vector3f p(Xs.at<float>(v, u), Ys.at<float>(v, u), Zs.at<float>(v, u));
      if (n.dot(C - p) < 0.0f) n = -n;  // facing the camera
      Nx.at<float>(v, u) = n.x(), Ny.at<float>(v, u) = n.y(), Nz.at<float>(v, u) = n.z();
    }
  cv::Mat has_normal;
  cv::compare(Nx.mul(Nx) + Ny.mul(Ny) + Nz.mul(Nz), 0.5, has_normal, cv::CMP_GT);
  has_normal.convertTo(has_normal, CV_32F, 1.0 / 255.0);
  const cv::Mat Nxs = smoothValid(Nx, has_normal, settings.normal_smooth_sigma),
                Nys = smoothValid(Ny, has_normal, settings.normal_smooth_sigma),
                Nzs = smoothValid(Nz, has_normal, settings.normal_smooth_sigma);
  const float min_dot = static_cast<float>(std::cos(settings.normal_angle_deg * kPi / 180.0));
  const auto normalAt = [&](int u, int v) {
    return Eigen::Vector3f(Nxs.at<float>(v, u), Nys.at<float>(v, u), Nzs.at<float>(v, u)).normalized();
  };

  cv::Mat features(H, W, CV_8U, cv::Scalar(0));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      std::uint8_t k = 0;
      if (image.shadow(u, v)) k |= kShadowFeature;
      const float m = magnitude.at<float>(v, u);
      out.edge_magnitude(u, v) = m;
      const float n = count.at<float>(v, u);
      if (n > 1.0f && all_valid.at<float>(v, u) > 0.0f) {
        const float mean = sum.at<float>(v, u) / n;
        const float var = std::max(0.0f, sum_sq.at<float>(v, u) / n - mean * mean);
        const float threshold = std::max(static_cast<float>(settings.edge_floor), mean + static_cast<float>(settings.edge_k) * std::sqrt(var));
        if (m > threshold) k |= kDiscontinuityFeature;
      }
      // The normals `span` pixels to either side, along the rows and the columns: the two rounds of
      // smoothing spread a crease over a few pixels, so adjacent pixels alone would miss it.
      const int h = settings.normal_span;
      if (u >= h && v >= h && u + h < W && v + h < H && has_normal.at<float>(v, u) > 0.0f) {
        // Only concave creases (the normals turn towards each other): where an object meets the
        // terrain (rock paper Sec. 2). A rock's own convex curvature is no boundary.
        float lowest = 1.0f;
        const auto crease = [&](int ua, int va, int ub, int vb) {
          if (!(has_normal.at<float>(va, ua) > 0.0f && has_normal.at<float>(vb, ub) > 0.0f)) return;
          const Eigen::Vector3f na = normalAt(ua, va), nb = normalAt(ub, vb);
          const Eigen::Vector3f pa(Xs.at<float>(va, ua), Ys.at<float>(va, ua), Zs.at<float>(va, ua));
          const Eigen::Vector3f pb(Xs.at<float>(vb, ub), Ys.at<float>(vb, ub), Zs.at<float>(vb, ub));
          if ((nb - na).dot(pb - pa) < 0.0f) lowest = std::min(lowest, na.dot(nb));
        };
        crease(u - h, v, u + h, v);
        crease(u, v - h, u, v + h);
        if (lowest < min_dot) k |= kNormalFeature;
      }
      features.at<std::uint8_t>(v, u) = k;
    }

  // Connected regions (8-connected) of feature pixels; small ones dropped.
  cv::Mat labels;
  const int n_labels = cv::connectedComponents(features > 0, labels, 8, CV_32S);
  std::vector<FeatureRegion> regions(static_cast<size_t>(std::max(0, n_labels - 1)));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const int l = labels.at<int>(v, u);
      if (l <= 0) continue;
      regions[static_cast<size_t>(l - 1)].pixels.push_back(v * W + u);
      regions[static_cast<size_t>(l - 1)].kinds |= features.at<std::uint8_t>(v, u);
    }
  out.kinds = Image<std::uint8_t>(W, H, 0);
  out.region = Image<int>(W, H, -1);
  for (FeatureRegion& r : regions) {
    if (r.pixels.size() < static_cast<size_t>(settings.min_region_pixels)) continue;
    const int index = static_cast<int>(out.regions.size());
    for (const int i : r.pixels) {
      out.region.data[static_cast<size_t>(i)] = index;
      out.kinds.data[static_cast<size_t>(i)] = features.at<std::uint8_t>(i / W, i % W);
    }
    out.regions.push_back(std::move(r));
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace tactex::perception
