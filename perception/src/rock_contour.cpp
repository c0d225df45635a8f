// rock paper Sec. 3.1, Eq. (1)-(4), with the attraction functions of notebooks_docs/rocks.md.

#include <tactex/perception/rock_contour.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tactex::perception {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// s(x; x0, x1) = 3t^2 - 2t^3, t = clamp((x - x0) / (x1 - x0), 0, 1) (rocks.md, Fig. 7).
double smoothStep(double x, double x0, double x1) {
  const double t = std::clamp((x - x0) / (x1 - x0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

/// Best-fit ellipse of the contour points (OpenCV's least-squares fit); a circle for fewer than 5.
Ellipse2 fitEllipse(const std::vector<cv::Point>& points) {
  Ellipse2 e;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const cv::Point& p : points) c += Eigen::Vector2d(p.x, p.y);
  c /= static_cast<double>(std::max<size_t>(1, points.size()));
  double radius = 1.0;
  if (points.size() >= 5) {
    const cv::RotatedRect r = cv::fitEllipse(points);
    const double a = std::max(0.5, 0.5 * r.size.width), b = std::max(0.5, 0.5 * r.size.height);
    if (std::isfinite(a) && std::isfinite(b) && a < 1e4 && b < 1e4) {
      const double t = r.angle * kPi / 180.0;
      Eigen::Matrix2d R;
      R << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
      e.center = Eigen::Vector2d(r.center.x, r.center.y);
      e.A = R * Eigen::Vector2d(1.0 / (a * a), 1.0 / (b * b)).asDiagonal() * R.transpose();
      e.mean_radius = 0.5 * (a + b);
      return e;
    }
  }
  for (const cv::Point& p : points) radius = std::max(radius, (Eigen::Vector2d(p.x, p.y) - c).norm());
  e.center = c;
  e.A = Eigen::Matrix2d::Identity() / (radius * radius);
  e.mean_radius = radius;
  return e;
}

}  // namespace

std::string ContourSettings::validate() const {
  if (!(max_radius > 0.0)) return "max_radius must be positive";
  if (directions < 1) return "directions must be at least 1";
  if (!(K > 0.0)) return "K must be positive";
  if (!(center_onset >= 0.0 && center_onset < 1.0)) return "center_onset must be in [0, 1)";
  if (initial_radius < 1) return "initial_radius must be at least 1";
  if (max_iterations < 1) return "max_iterations must be at least 1";
  return "";
}

const char* toString(ContourStatus status) {
  switch (status) {
    case ContourStatus::kOk: return "ok";
    case ContourStatus::kNotConverged: return "not_converged";
    case ContourStatus::kNoRange: return "no_range";
  }
  return "?";
}

double ellipseDistance(const Ellipse2& ellipse, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = p - ellipse.center;
  const Eigen::Vector2d g = ellipse.A * d;
  const double n = g.norm();
  if (!(n > 0.0)) return 1.0 / std::sqrt(std::max(ellipse.A.trace() / 2.0, 1e-12));  // at the centre: ~ the radius
  return std::abs(d.dot(g) - 1.0) / (2.0 * n);  // rock paper Eq. (3)
}

ContourResult growContour(const RangeImage& image, const RockFeatures& features, const RangeSensorGeometry& sensor,
                          const StartPoint& start, const ContourSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("ContourSettings: " + problem);
  const int W = image.width(), H = image.height();
  if (!features.kinds.sameSize(W, H)) throw std::invalid_argument("growContour: features and image differ in size");
  if (!image.status.contains(start.u, start.v)) throw std::invalid_argument("growContour: start outside the image");
  const auto t0 = std::chrono::steady_clock::now();
  ContourResult out;
  out.region = Image<std::uint8_t>(W, H, 0);
  if (!image.valid(start.u, start.v)) {
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }
  // R_max in pixels at the start's depth.
  const Isometry3 T_camera_world = sensor.camera.T_world_camera.inverse();
  const Vec3 S_world = image.point(start.u, start.v).cast<double>();
  const Vec3 S_camera = T_camera_world * S_world;
  const double r_max = std::max(4.0, settings.max_radius * sensor.camera.K.fx / S_camera.z());
  // The light's direction in the image at S (away from the projector): shadows of this object lie
  // along it (the ordering constraint).
  Eigen::Vector2d light = Eigen::Vector2d::Zero();
  {
    Vec3 l = S_world - sensor.projector;
    l.z() = 0.0;
    if (l.norm() > 1e-9) {
      const Vec3 ahead = S_world + 0.01 * l.normalized();
      light = sensor.camera.project(T_camera_world * ahead) - sensor.camera.project(S_camera);
      if (light.norm() > 1e-9) light.normalize();
    }
  }
  const Eigen::Vector2d p0(start.u, start.v);
  const auto isFeature = [&](int u, int v) {
    const std::uint8_t k = features.kinds(u, v);
    if (!k) return false;
    if (settings.ordering_constraint && k == kShadowFeature && (Eigen::Vector2d(u, v) - p0).dot(light) < 0.0) return false;
    return true;
  };

  cv::Mat region(H, W, CV_8U, cv::Scalar(0));
  cv::circle(region, cv::Point(start.u, start.v), settings.initial_radius, cv::Scalar(1), cv::FILLED);
  // Only measured, non-feature pixels of this side can hold the starting region.
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      if (region.at<std::uint8_t>(v, u) && (!image.valid(u, v) || isFeature(u, v)) && !(u == start.u && v == start.v))
        region.at<std::uint8_t>(v, u) = 0;
  std::vector<cv::Point> contour;
  const auto outline = [&] {
    std::vector<std::vector<cv::Point>> found;
    cv::findContours(region.clone(), found, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    contour.clear();
    size_t best = 0;
    for (const auto& c : found)
      if (c.size() > best) best = c.size(), contour = c;
  };
  out.status = ContourStatus::kNotConverged;
  const double half_angle = 0.5 * kPi;
  for (out.iterations = 0; out.iterations < settings.max_iterations; ++out.iterations) {
    outline();  // the resampled contour: one point per boundary pixel
    out.ellipse = fitEllipse(contour);
    const size_t n = contour.size();
    if (n == 0) break;
    // Orientation: OpenCV's outer contours run one way; the outward normal is the tangent turned
    // by 90 degrees to the side away from the region's centroid.
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const cv::Point& p : contour) centroid += Eigen::Vector2d(p.x, p.y);
    centroid /= static_cast<double>(n);
    std::vector<cv::Point> grow;
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d p(contour[i].x, contour[i].y);
      const cv::Point& a = contour[(i + n - 2) % n];
      const cv::Point& b = contour[(i + 2) % n];
      Eigen::Vector2d normal(b.y - a.y, -(b.x - a.x));
      if (!(normal.norm() > 0.0)) normal = p - centroid;
      if (!(normal.norm() > 0.0)) normal = Eigen::Vector2d(1.0, 0.0);
      normal.normalize();
      if (normal.dot(p - centroid) < 0.0 && (p - centroid).norm() > 0.5) normal = -normal;
      // Eq. (1): the nearest feature along the directions about the normal, within R_max.
      double nearest = std::numeric_limits<double>::infinity(), facing = 0.0;
      Eigen::Vector2d towards = normal;
      for (int k = 0; k < settings.directions; ++k) {
        const double angle = settings.directions == 1 ? 0.0 : -half_angle + 2.0 * half_angle * k / (settings.directions - 1);
        const Eigen::Vector2d d(std::cos(angle) * normal.x() - std::sin(angle) * normal.y(),
                                std::sin(angle) * normal.x() + std::cos(angle) * normal.y());
        for (double s = 1.0; s <= std::min(r_max, nearest); s += 1.0) {
          const int u = static_cast<int>(std::lround(p.x() + s * d.x())), v = static_cast<int>(std::lround(p.y() + s * d.y()));
          if (u < 0 || v < 0 || u >= W || v >= H) break;
          if (isFeature(u, v)) {
            if (s < nearest) nearest = s, towards = d, facing = std::cos(angle);
            break;
          }
        }
      }
      // A point already beside a feature stays: the feature holds it.
      if (nearest <= 1.0) continue;
      // Eq. (1), weighted by how squarely the feature lies ahead (rocks.md): a feature off to the
      // side, seen through a gap between feature pixels, does not draw the contour out through it.
      const double f_feature = std::isfinite(nearest) ? facing * (1.0 - smoothStep(nearest / r_max, 0.0, 1.0)) : 0.0;
      const double f_center = -smoothStep((p - p0).norm() / r_max, settings.center_onset, 1.0);             // Eq. (2)
      const Eigen::Vector2d d = p - out.ellipse.center;
      const double side = d.dot(out.ellipse.A * d) < 1.0 ? 1.0 : -1.0;
      // The contour's pixels sit up to a pixel off any ellipse: that much is no deviation.
      const double u_e = std::max(0.0, ellipseDistance(out.ellipse, p) - 1.0) / (settings.K * std::max(1.0, out.ellipse.mean_radius));
      const double f_internal = side * smoothStep(u_e, 0.0, 1.0);                                             // Eq. (4)
      if (f_feature + f_center + f_internal <= 0.0) continue;
      // One pixel towards the feature; where that pixel is already inside (a feature off to the
      // side), along the normal: the contour only grows outward.
      for (const Eigen::Vector2d& step : {std::isfinite(nearest) ? towards : normal, normal}) {
        const int u = static_cast<int>(std::lround(p.x() + step.x())), v = static_cast<int>(std::lround(p.y() + step.y()));
        if (u < 0 || v < 0 || u >= W || v >= H || region.at<std::uint8_t>(v, u)) continue;
        if (image.valid(u, v) && !isFeature(u, v)) grow.emplace_back(u, v);
        break;
      }
    }
    if (grow.empty()) {
      out.status = ContourStatus::kOk;
      break;
    }
    for (const cv::Point& g : grow) region.at<std::uint8_t>(g.y, g.x) = 1;
  }
  outline();
  // The enclosed region (holes closed), measured pixels only.
  cv::Mat filled(H, W, CV_8U, cv::Scalar(0));
  if (!contour.empty()) cv::drawContours(filled, std::vector<std::vector<cv::Point>>{contour}, 0, cv::Scalar(1), cv::FILLED);
  for (const cv::Point& p : contour) out.contour.emplace_back(p.x, p.y);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      if (filled.at<std::uint8_t>(v, u) && image.valid(u, v)) {
        out.region(u, v) = 1;
        out.points.push_back(image.point(u, v).cast<double>());
      }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

TerrainCut cutAtTerrain(const RangeImage& image, const ContourResult& contour, int ring, double min_height,
                        const Image<std::uint8_t>* band_within) {
  const int W = image.width(), H = image.height();
  if (!contour.region.sameSize(W, H)) throw std::invalid_argument("cutAtTerrain: region and image differ in size");
  if (band_within && !band_within->sameSize(W, H)) throw std::invalid_argument("cutAtTerrain: band_within and image differ in size");
  TerrainCut cut;
  cv::Mat region(H, W, CV_8U), band;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) region.at<std::uint8_t>(v, u) = contour.region(u, v);
  cv::dilate(region, band, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * ring + 1, 2 * ring + 1)));
  std::vector<Eigen::Vector3d> ground;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      if (band.at<std::uint8_t>(v, u) && !region.at<std::uint8_t>(v, u) && image.valid(u, v) && (!band_within || (*band_within)(u, v)))
        ground.push_back(image.point(u, v).cast<double>());
  if (ground.size() < 10) {
    cut.above = contour.points;
    return cut;
  }
  // z = c0 x + c1 y + c2, least squares, then again without the outliers (other rocks in the band).
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  std::vector<char> keep(ground.size(), 1);
  for (int round = 0; round < 2; ++round) {
    Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < ground.size(); ++i) {
      if (!keep[i]) continue;
      const Eigen::Vector3d a(ground[i].x(), ground[i].y(), 1.0);
      AtA += a * a.transpose();
      Atb += a * ground[i].z();
    }
    c = AtA.ldlt().solve(Atb);
    std::vector<double> r;
    for (const Eigen::Vector3d& p : ground) r.push_back(std::abs(p.z() - (c[0] * p.x() + c[1] * p.y() + c[2])));
    std::vector<double> sorted = r;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    const double mad = std::max(1e-4, sorted[sorted.size() / 2]);
    for (size_t i = 0; i < ground.size(); ++i) keep[i] = r[i] <= 3.0 * 1.4826 * mad;
  }
  const Eigen::Vector3d n = Eigen::Vector3d(-c[0], -c[1], 1.0).normalized();
  cut.plane = c;
  cut.has_plane = true;
  for (const Eigen::Vector3d& p : contour.points) {
    const double dz = p.z() - (c[0] * p.x() + c[1] * p.y() + c[2]);
    if (dz * n.z() <= min_height) continue;
    cut.above.push_back(p);
    cut.footprint.emplace_back(p.x(), p.y(), p.z() - dz);
  }
  return cut;
}

Image<std::uint8_t> objectInRegion(const RangeImage& image, const ContourResult& contour, const TerrainCut& cut,
                                   const StartPoint& start, int margin, double min_height,
                                   const std::optional<HeightBasinSettings>& split) {
  if (!cut.has_plane) return contour.region;
  const int W = image.width(), H = image.height();
  const Eigen::Vector3d& c = cut.plane;
  const double nz = Eigen::Vector3d(-c[0], -c[1], 1.0).normalized().z();
  Image<float> height(W, H, 0.0f);  // m over the terrain plane, along its normal
  Image<std::uint8_t> above(W, H, 0);
  cv::Mat region(H, W, CV_8U, cv::Scalar(0));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (!contour.region(u, v)) continue;
      region.at<std::uint8_t>(v, u) = 1;
      const Eigen::Vector3d p = image.point(u, v).cast<double>();
      height(u, v) = static_cast<float>((p.z() - (c[0] * p.x() + c[1] * p.y() + c[2])) * nz);
      if (height(u, v) > min_height) above(u, v) = 1;
    }
  // The pieces: 8-connected components of `above`, or its basins between prominent peaks.
  Image<std::int32_t> labels(W, H, 0);
  int n = 0;
  if (split) {
    HeightBasins basins = splitAtSaddles(height, above, *split);
    labels = std::move(basins.labels);
    n = basins.count;
  } else {
    cv::Mat above_cv(H, W, CV_8U, above.data.data()), labels_cv;
    n = cv::connectedComponents(above_cv, labels_cv, 8, CV_32S) - 1;
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) labels(u, v) = labels_cv.at<int>(v, u);
  }
  int keep = image.status.contains(start.u, start.v) ? labels(start.u, start.v) : 0;
  if (keep <= 0) {  // the start is on no piece: the largest
    std::vector<int> area(static_cast<size_t>(n) + 1, 0);
    for (const std::int32_t l : labels.data) ++area[static_cast<size_t>(l)];
    for (int l = 1; l <= n; ++l)
      if (keep <= 0 || area[static_cast<size_t>(l)] > area[static_cast<size_t>(keep)]) keep = l;
  }
  Image<std::uint8_t> out(W, H, 0);
  if (keep <= 0) return out;
  cv::Mat object(H, W, CV_8U, cv::Scalar(0)), grown;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) object.at<std::uint8_t>(v, u) = labels(u, v) == keep ? 255 : 0;
  cv::dilate(object, grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * margin + 1, 2 * margin + 1)));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) out(u, v) = grown.at<std::uint8_t>(v, u) && region.at<std::uint8_t>(v, u) ? 1 : 0;
  return out;
}

}  // namespace tactex::perception
