// rock paper Sec. 5, Fig. 12 (notebooks_docs/rocks.md, "Automatic object selection").

#include <tactex/perception/rock_selection.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tactex::perception {

std::string ObjectSelectionSettings::validate() const {
  if (!(nominal_distance > 0.0)) return "nominal_distance must be positive";
  if (!(height_to_radius > 0.0)) return "height_to_radius must be positive";
  if (!(min_height >= 0.0 && max_height > min_height)) return "need 0 <= min_height < max_height";
  if (!(min_width >= 0.0 && max_width > min_width)) return "need 0 <= min_width < max_width";
  if (min_shadow_pixels < 1) return "min_shadow_pixels must be at least 1";
  if (!(merge_distance >= 0.0)) return "merge_distance must be >= 0";
  if (start_samples < 1 || !(min_start_height >= 0.0)) return "start_samples must be >= 1 and min_start_height >= 0";
  if (!(min_jump > 0.0) || min_edge_pixels < 1) return "min_jump must be positive and min_edge_pixels at least 1";
  if (peak_window < 3 || peak_window % 2 == 0 || peak_floor_window < 3 || peak_floor_window % 2 == 0)
    return "peak_window and peak_floor_window must be odd numbers of pixels >= 3";
  if (!(peak_mask_height > 0.0 && min_peak_height >= peak_mask_height)) return "need 0 < peak_mask_height <= min_peak_height";
  if (min_peak_pixels < 1 || peak_ring < 1) return "min_peak_pixels and peak_ring must be at least 1";
  if (!(min_peak_slope >= 0.0)) return "min_peak_slope must be >= 0";
  if (const std::string p = peak_basins.validate(); !p.empty()) return "peak_basins: " + p;
  return "";
}

const char* toString(ShadowVerdict verdict) {
  switch (verdict) {
    case ShadowVerdict::kKept: return "kept";
    case ShadowVerdict::kTooFewPixels: return "too_few_pixels";
    case ShadowVerdict::kNoLitBoundary: return "no_lit_boundary";
    case ShadowVerdict::kTooSmall: return "too_small";
    case ShadowVerdict::kTooLarge: return "too_large";
    case ShadowVerdict::kMerged: return "merged";
    case ShadowVerdict::kNoPixelForStart: return "no_pixel_for_start";
  }
  return "?";
}

const char* toString(StartSource source) {
  switch (source) {
    case StartSource::kShadow: return "shadow";
    case StartSource::kOccludingEdge: return "occluding_edge";
    case StartSource::kHeightPeak: return "height_peak";
  }
  return "?";
}

namespace {

/// Starts from the camera's occluding edges. An edge pixel is a measured pixel with a 4-neighbour
/// farther from C by min_jump or more. For each 8-connected group of them, the occluder lies on
/// the near side: S is taken D from the group's mean, away from the far side (in the image), where
/// the measured point stands min_start_height above the far side's points, as for shadows.
void addEdgeStarts(const RangeImage& image, const RangeSensorGeometry& sensor, const ObjectSelectionSettings& settings,
                   ObjectSelection& out) {
  const int W = image.width(), H = image.height();
  const Eigen::Vector3f C = sensor.camera.T_world_camera.translation().cast<float>();
  const float jump = static_cast<float>(settings.min_jump);
  cv::Mat edge(H, W, CV_8U, cv::Scalar(0));
  std::vector<Eigen::Vector2f> away(static_cast<size_t>(W) * static_cast<size_t>(H), Eigen::Vector2f::Zero());
  std::vector<float> far_z(away.size(), 0.0f);
  const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (!image.valid(u, v)) continue;
      const Eigen::Vector3f p = image.point(u, v);
      const float r = (p - C).norm();
      for (int k = 0; k < 4; ++k) {
        const int uu = u + du[k], vv = v + dv[k];
        if (uu < 0 || vv < 0 || uu >= W || vv >= H || !image.valid(uu, vv)) continue;
        const Eigen::Vector3f q = image.point(uu, vv);
        if ((q - C).norm() - r < jump) continue;
        edge.at<std::uint8_t>(v, u) = 255;
        const size_t i = static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u);
        away[i] += Eigen::Vector2f(static_cast<float>(du[k]), static_cast<float>(dv[k]));
        far_z[i] = q.z();
      }
    }
  cv::Mat labels;
  const int n = cv::connectedComponents(edge, labels, 8, CV_32S);
  struct Group {
    Eigen::Vector2d pixel_sum = Eigen::Vector2d::Zero(), away = Eigen::Vector2d::Zero();
    double near_z = 0.0, far_z = 0.0;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;  // m, world xy
    int count = 0;
  };
  std::vector<Group> groups(static_cast<size_t>(std::max(0, n - 1)));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      if (const int l = labels.at<int>(v, u); l > 0) {
        Group& g = groups[static_cast<size_t>(l - 1)];
        const size_t i = static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u);
        g.pixel_sum += Eigen::Vector2d(u, v);
        g.away += away[i].cast<double>();
        const Eigen::Vector3d p = image.point(u, v).cast<double>();
        g.near_z += p.z();
        g.lo = g.lo.cwiseMin(p.head<2>()), g.hi = g.hi.cwiseMax(p.head<2>());
        g.far_z += far_z[i];
        ++g.count;
      }
  const double fx = sensor.camera.K.fx;
  const Isometry3 T_camera_world = sensor.camera.T_world_camera.inverse();
  for (const Group& g : groups) {
    if (g.count < settings.min_edge_pixels || !(g.away.norm() > 0.0)) continue;
    ++out.edge_regions;
    const double height = (g.near_z - g.far_z) / g.count;  // the occluder above what it hides
    const double width = (g.hi - g.lo).maxCoeff();  // the edge's extent: the occluder's width, as for shadows
    if (height < settings.min_height || height > settings.max_height || width < settings.min_width || width > settings.max_width)
      continue;
    const Eigen::Vector2d mean = g.pixel_sum / g.count, into = -g.away.normalized();
    // D as for shadows, in pixels at the edge's depth.
    const int mu = static_cast<int>(std::lround(mean.x())), mv = static_cast<int>(std::lround(mean.y()));
    if (!image.status.contains(mu, mv)) continue;
    const Eigen::Vector3f at = image.valid(mu, mv) ? image.point(mu, mv) : Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    const double depth = at.allFinite() ? (T_camera_world * at.cast<double>()).z() : 1.0;
    const double D = std::min(settings.nominal_distance, settings.height_to_radius * height) * fx / depth;
    const double far = g.far_z / g.count;
    int best_u = -1, best_v = -1;
    for (int k = settings.start_samples; k >= 1 && best_u < 0; --k) {
      const Eigen::Vector2d p = mean + (D * k / settings.start_samples) * into;
      const int u = static_cast<int>(std::lround(p.x())), v = static_cast<int>(std::lround(p.y()));
      if (!image.status.contains(u, v) || !image.valid(u, v)) continue;
      if (static_cast<double>(image.point(u, v).z()) - far >= settings.min_start_height) best_u = u, best_v = v;
    }
    if (best_u < 0) continue;
    StartPoint s;
    s.u = best_u, s.v = best_v;
    s.point = image.point(best_u, best_v).cast<double>();
    const bool near = std::any_of(out.starts.begin(), out.starts.end(), [&](const StartPoint& o) {
      return (o.point - s.point).head<2>().norm() < settings.merge_distance;
    });
    if (near) continue;
    s.source = StartSource::kOccludingEdge;
    out.starts.push_back(s);
    ++out.edge_starts;
  }
}

/// Starts at height peaks. The terrain is the grey opening (erosion, then dilation) of the measured
/// z image by a peak_window square, unmeasured pixels left out of both; the pixels more than
/// peak_mask_height above it are split at their saddles (splitAtSaddles). A piece whose peak rises
/// min_peak_height above the median z of the measured pixels within peak_ring pixels around it,
/// at least min_peak_slope times the horizontal half-extent of its core (its pixels at least half
/// as high as its peak; the sand's broad crests rise gently),
/// no higher than max_height over the lowest sand within peak_floor_window pixels,
/// with min_peak_pixels, a core's extent within the width bounds, clear of the image's edge,
/// gives S at its peak, unless an earlier start lies on the piece.
void addPeakStarts(const RangeImage& image, const ObjectSelectionSettings& settings, ObjectSelection& out) {
  const int W = image.width(), H = image.height();
  constexpr float kFar = 1e6f;
  cv::Mat z(H, W, CV_32F), eroded, opened;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) z.at<float>(v, u) = image.valid(u, v) ? image.point(u, v).z() : kFar;
  const cv::Mat square = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(settings.peak_window, settings.peak_window));
  cv::erode(z, eroded, square, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  eroded.setTo(-kFar, eroded > kFar / 2);  // windows with no measured pixel: left out of the dilation
  cv::dilate(eroded, opened, square, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  // The lowest sand around, for the height bound: a piece can be the cap of an object wider than
  // the opening's square (a boulder), whose shadow is too large.
  cv::Mat floor;
  cv::erode(z, floor, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(settings.peak_floor_window, settings.peak_floor_window)),
            cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  Image<float> height(W, H, 0.0f);
  Image<std::uint8_t> mask(W, H, 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (!image.valid(u, v) || !(opened.at<float>(v, u) > -kFar / 2)) continue;
      height(u, v) = z.at<float>(v, u) - opened.at<float>(v, u);
      mask(u, v) = height(u, v) > settings.peak_mask_height ? 1 : 0;
    }
  const HeightBasins basins = splitAtSaddles(height, mask, settings.peak_basins);
  struct Piece {
    int pixels = 0, peak_u = -1, peak_v = -1;
    float peak = 0.0f;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;  // m, world xy of the core
    bool has_start = false, on_border = false;  // on_border: its terrain and opening are cut by the image's edge
    std::vector<float> ring;  // m, z of the unmasked measured pixels around the piece
  };
  std::vector<Piece> pieces(static_cast<size_t>(basins.count));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const int l = basins.labels(u, v);
      if (l <= 0) continue;
      Piece& p = pieces[static_cast<size_t>(l - 1)];
      ++p.pixels;
      p.on_border = p.on_border || u == 0 || v == 0 || u == W - 1 || v == H - 1;
      if (p.peak_u < 0 || height(u, v) > p.peak) p.peak = height(u, v), p.peak_u = u, p.peak_v = v;
    }
  // The piece's core, its pixels at least half as high as its peak: a rock on a crest is its core.
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const int l = basins.labels(u, v);
      if (l <= 0 || height(u, v) < 0.5f * pieces[static_cast<size_t>(l - 1)].peak) continue;
      Piece& p = pieces[static_cast<size_t>(l - 1)];
      const Eigen::Vector2d xy = image.point(u, v).head<2>().cast<double>();
      p.lo = p.lo.cwiseMin(xy), p.hi = p.hi.cwiseMax(xy);
    }
  // The terrain right around each piece: a sand crest's piece stands on sand as high as its own edge,
  // a rock's on the sand at its foot.
  const int r = settings.peak_ring;
  std::vector<int> seen;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (!image.valid(u, v) || mask(u, v)) continue;
      seen.clear();
      for (int dv = -r; dv <= r; ++dv)
        for (int du = -r; du <= r; ++du) {
          if (!basins.labels.contains(u + du, v + dv)) continue;
          const int l = basins.labels(u + du, v + dv);
          if (l > 0 && std::find(seen.begin(), seen.end(), l) == seen.end()) seen.push_back(l);
        }
      for (const int l : seen) pieces[static_cast<size_t>(l - 1)].ring.push_back(image.point(u, v).z());
    }
  for (const StartPoint& s : out.starts)
    if (const int l = basins.labels(s.u, s.v); l > 0) pieces[static_cast<size_t>(l - 1)].has_start = true;
  for (Piece& p : pieces) {
    if (p.pixels < settings.min_peak_pixels || p.ring.empty()) continue;
    std::nth_element(p.ring.begin(), p.ring.begin() + static_cast<long>(p.ring.size() / 2), p.ring.end());
    const double relief = static_cast<double>(image.point(p.peak_u, p.peak_v).z() - p.ring[p.ring.size() / 2]);
    if (relief < settings.min_peak_height) continue;
    if (static_cast<double>(image.point(p.peak_u, p.peak_v).z() - floor.at<float>(p.peak_v, p.peak_u)) > settings.max_height) continue;
    const double width = (p.hi - p.lo).maxCoeff();
    if (width < settings.min_width || width > settings.max_width || p.on_border) continue;
    if (relief < settings.min_peak_slope * 0.5 * width) continue;  // a broad sand crest, not a rock
    ++out.peak_regions;
    if (p.has_start) continue;
    StartPoint s;
    s.u = p.peak_u, s.v = p.peak_v;
    s.point = image.point(s.u, s.v).cast<double>();
    s.source = StartSource::kHeightPeak;
    out.starts.push_back(s);
    ++out.peak_starts;
  }
}

}  // namespace

ObjectSelection selectObjects(const RangeImage& image, const RangeSensorGeometry& sensor,
                              const ObjectSelectionSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("ObjectSelectionSettings: " + problem);
  if (const std::string problem = image.validate(); !problem.empty())
    throw std::invalid_argument("selectObjects: " + problem);
  const auto t0 = std::chrono::steady_clock::now();
  const int W = image.width(), H = image.height();
  cv::Mat shadow(H, W, CV_8U, cv::Scalar(0));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) shadow.at<std::uint8_t>(v, u) = image.shadow(u, v) ? 255 : 0;
  cv::Mat labels;
  const int n = cv::connectedComponents(shadow, labels, 8, CV_32S);
  ObjectSelection out;
  out.shadows.resize(static_cast<size_t>(std::max(0, n - 1)));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      if (const int l = labels.at<int>(v, u); l > 0) out.shadows[static_cast<size_t>(l - 1)].pixels.push_back(v * W + u);

  const Vec3& P = sensor.projector;
  struct Candidate {
    StartPoint start;
    size_t size;
  };
  std::vector<Candidate> candidates;
  for (size_t s = 0; s < out.shadows.size(); ++s) {
    ShadowRegion& region = out.shadows[s];
    if (region.pixels.size() < static_cast<size_t>(settings.min_shadow_pixels)) {
      region.verdict = ShadowVerdict::kTooFewPixels;
      continue;
    }
    // The lit, measured pixels bordering the shadow (8-neighbours): their mean gives the light's
    // horizontal direction l there (Fig. 12's L seen from above) and its direction in the image.
    Vec3 mean = Vec3::Zero();
    size_t count = 0;
    for (const int i : region.pixels) {
      const int u = i % W, v = i / W;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if ((du || dv) && uu >= 0 && vv >= 0 && uu < W && vv < H && image.valid(uu, vv)) {
            mean += image.point(uu, vv).cast<double>();
            ++count;
          }
        }
    }
    Eigen::Vector2d l = count ? Eigen::Vector2d((mean / static_cast<double>(count) - P).head<2>()) : Eigen::Vector2d::Zero();
    if (count < 2 || !(l.norm() > 1e-9)) {
      region.verdict = ShadowVerdict::kNoLitBoundary;
      continue;
    }
    mean /= static_cast<double>(count);
    l.normalize();
    region.light = l;
    const Isometry3 T_camera_world = sensor.camera.T_world_camera.inverse();
    const Vec3 towards = mean - 0.01 * Vec3(l.x(), l.y(), 0.0);
    Eigen::Vector2d step = sensor.camera.project(T_camera_world * towards) - sensor.camera.project(T_camera_world * mean);
    if (!(step.norm() > 1e-9)) {
      region.verdict = ShadowVerdict::kNoLitBoundary;
      continue;
    }
    step.normalize();  // one pixel towards the projector, in the image
    // The 1-D geometry of Fig. 12 along every image line through the shadow parallel to the light:
    // from each shadow pixel, the first lit pixel towards the projector is the occluder's side (A),
    // the first away from it the far end (B).
    std::vector<Vec3> near, far;
    const int reach = W + H;
    for (const int i : region.pixels) {
      for (const double sign : {1.0, -1.0}) {
        double u = i % W, v = i / W;
        for (int k = 0; k < reach; ++k) {
          u += sign * step.x(), v += sign * step.y();
          const int ui = static_cast<int>(std::lround(u)), vi = static_cast<int>(std::lround(v));
          if (ui < 0 || vi < 0 || ui >= W || vi >= H) break;
          if (labels.at<int>(vi, ui) == static_cast<int>(s) + 1) continue;
          if (image.valid(ui, vi)) (sign > 0 ? near : far).push_back(image.point(ui, vi).cast<double>());
          break;
        }
      }
    }
    if (near.empty() || far.empty()) {
      region.verdict = ShadowVerdict::kNoLitBoundary;
      continue;
    }
    const auto average = [](const std::vector<Vec3>& points) {
      Vec3 m = Vec3::Zero();
      for (const Vec3& p : points) m += p;
      return Vec3(m / static_cast<double>(points.size()));
    };
    region.A = average(near);
    region.B = average(far);
    const Eigen::Vector2d across(-l.y(), l.x());
    double t_min = std::numeric_limits<double>::infinity(), t_max = -t_min;
    for (const std::vector<Vec3>* side : {&near, &far})
      for (const Vec3& p : *side) t_min = std::min(t_min, p.head<2>().dot(across)), t_max = std::max(t_max, p.head<2>().dot(across));
    region.width = t_max - t_min;
    const double s_min = region.A.head<2>().dot(l), s_max = region.B.head<2>().dot(l);
    // The occluder's height from the shadow's length and the grazing ray's elevation at B.
    const double run = (P - region.B).head<2>().norm();
    const double tan_elevation = run > 0.0 ? (P.z() - region.B.z()) / run : 0.0;
    region.implied_height = (s_max - s_min) * tan_elevation;
    if (region.implied_height < settings.min_height || region.width < settings.min_width) {
      region.verdict = ShadowVerdict::kTooSmall;
      continue;
    }
    if (region.implied_height > settings.max_height || region.width > settings.max_width) {
      region.verdict = ShadowVerdict::kTooLarge;
      continue;
    }
    // S: D from A towards the projector, at A's height, moved to the nearest measured pixel.
    // D is the nominal radius, but no more than height_to_radius times the occluder's implied
    // height: a small rock's shadow is short, and S must stay inside it (rocks.md).
    const double D = std::min(settings.nominal_distance, settings.height_to_radius * region.implied_height);
    const auto nearestMeasured = [&](const Vec3& X, int& best_u, int& best_v) {
      const Vec3 X_camera = T_camera_world * X;
      if (!(X_camera.z() > 0.0)) return false;
      const Vec2 uv = sensor.camera.project(X_camera);
      const int u0 = static_cast<int>(std::lround(uv.x())), v0 = static_cast<int>(std::lround(uv.y()));
      double best = std::numeric_limits<double>::infinity();
      for (int dv = -4; dv <= 4; ++dv)
        for (int du = -4; du <= 4; ++du) {
          const int u = u0 + du, v = v0 + dv;
          if (u < 0 || v < 0 || u >= W || v >= H || !image.valid(u, v)) continue;
          const double d = du * du + dv * dv;
          if (d < best) best = d, best_u = u, best_v = v;
        }
      return std::isfinite(best);
    };
    // S must lie in R, on the occluder: of the points from A to A - D l, the farthest whose measured
    // point stands min_start_height above the terrain at the shadow's far end B (rocks.md).
    int best_u = -1, best_v = -1;
    for (int k = settings.start_samples; k >= 1; --k) {
      Vec3 S = region.A;
      S.head<2>() -= (D * k / settings.start_samples) * l;
      int u = -1, v = -1;
      if (!nearestMeasured(S, u, v)) continue;
      if (best_u < 0) best_u = u, best_v = v;  // the plain rule's pixel, if none stands high enough
      if (static_cast<double>(image.point(u, v).z()) - region.B.z() >= settings.min_start_height) {
        best_u = u, best_v = v;
        break;
      }
    }
    if (best_u < 0) {
      region.verdict = ShadowVerdict::kNoPixelForStart;
      continue;
    }
    Candidate c;
    c.start.u = best_u, c.start.v = best_v;
    c.start.point = image.point(best_u, best_v).cast<double>();
    c.start.shadow = static_cast<int>(s);
    c.size = region.pixels.size();
    candidates.push_back(c);
  }
  // One start per object: of starts closer than merge_distance, the one of the larger shadow.
  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) { return a.size > b.size; });
  for (const Candidate& c : candidates) {
    const bool near = std::any_of(out.starts.begin(), out.starts.end(), [&](const StartPoint& s) {
      return (s.point - c.start.point).head<2>().norm() < settings.merge_distance;
    });
    if (near) {
      out.shadows[static_cast<size_t>(c.start.shadow)].verdict = ShadowVerdict::kMerged;
      continue;
    }
    out.starts.push_back(c.start);
  }
  if (settings.occluding_edges) addEdgeStarts(image, sensor, settings, out);
  if (settings.height_peaks) addPeakStarts(image, settings, out);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace tactex::perception
