#include <tactex/experiments/rock_perception.hpp>
#include <tactex/models/statistics.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

namespace tactex::experiments {

namespace {

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}


/// The rock's surface above the sand (its exposed part): the posed mesh vertices over the sand.
std::vector<Vec3> exposedPart(const Rock& rock, const Heightfield& sand) {
  std::vector<Vec3> out;
  for (const Eigen::Vector3f& v : rock.mesh.vertices) {
    const Vec3 p = rock.T_world_rock * v.cast<double>();
    if (p.z() > sand.height(p.x(), p.y())) out.push_back(p);
  }
  return out;
}

/// The region's pixel nearest its centroid; nullopt for an empty region.
std::optional<Eigen::Vector2i> centrePixel(const Image<std::uint8_t>& region) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int count = 0;
  for (int v = 0; v < region.height; ++v)
    for (int u = 0; u < region.width; ++u)
      if (region(u, v)) sum += Eigen::Vector2d(u, v), ++count;
  if (count == 0) return std::nullopt;
  const Eigen::Vector2d mean = sum / count;
  std::optional<Eigen::Vector2i> best;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int v = 0; v < region.height; ++v)
    for (int u = 0; u < region.width; ++u)
      if (const double d2 = (Eigen::Vector2d(u, v) - mean).squaredNorm(); region(u, v) && d2 < best_d2) best_d2 = d2, best = Eigen::Vector2i(u, v);
  return best;
}

/// The measured points of a region and of a `ring`-pixel band of terrain around it.
std::vector<Vec3> surfacePoints(const RangeImage& image, const Image<std::uint8_t>& region, int ring) {
  std::vector<Vec3> out;
  const int W = image.width(), H = image.height();
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (!image.valid(u, v)) continue;
      bool near = false;
      for (int dv = -ring; dv <= ring && !near; ++dv)
        for (int du = -ring; du <= ring && !near; ++du)
          near = region.contains(u + du, v + dv) && region(u + du, v + dv);
      if (near) out.push_back(image.point(u, v).cast<double>());
    }
  return out;
}

}  // namespace

perception::ContourResult objectInContour(const RangeImage& image, const perception::ContourResult& contour,
                                          const perception::StartPoint& start, const RockPerceptionSettings& settings) {
  perception::ContourResult object = contour;
  if (!settings.trim_to_object) return object;
  const auto split = settings.split_touching ? std::optional(settings.basins) : std::nullopt;
  for (int cut_round = 0; cut_round <= settings.terrain_refits; ++cut_round) {
    // Refits take their band within the contour's region only: the sand it took in. Outside it may
    // lie the rest of an object the contour cut short.
    const perception::TerrainCut cut = perception::cutAtTerrain(image, object, settings.terrain_ring, settings.min_height_above_terrain,
                                                                cut_round > 0 ? &contour.region : nullptr);
    if (!cut.has_plane && cut_round > 0) break;
    const Image<std::uint8_t> piece = perception::objectInRegion(image, object, cut, start, 1, settings.min_height_above_terrain, split);
    size_t pixels = 0;
    for (const std::uint8_t p : piece.data) pixels += p != 0;
    if (cut_round > 0 && (piece.data == object.region.data || pixels < static_cast<size_t>(settings.min_region_points))) break;
    object.region = piece;
    object.points.clear();
    for (int v = 0; v < image.height(); ++v)
      for (int u = 0; u < image.width(); ++u)
        if (object.region(u, v)) object.points.push_back(image.point(u, v).cast<double>());
  }
  return object;
}

RockPerceptionResult perceiveRocks(const RangeImage& image, const RangeSensorGeometry& sensor,
                                   const RockPerceptionSettings& settings) {
  RockPerceptionResult r;
  auto t = std::chrono::steady_clock::now();
  r.features = perception::extractRockFeatures(image, sensor, settings.features);
  r.seconds_features = since(t);
  t = std::chrono::steady_clock::now();
  r.selection = perception::selectObjects(image, sensor, settings.selection);
  r.seconds_selection = since(t);
  if (settings.surfaces) {
    t = std::chrono::steady_clock::now();
    r.skeleton = perception::skeletonizeFeatures(image, r.features, settings.skeleton);
    r.seconds_surfaces += since(t);
  }
  for (const perception::StartPoint& s : r.selection.starts) {
    RockDetection d;
    d.start = s;
    t = std::chrono::steady_clock::now();
    d.contour = perception::growContour(image, r.features, sensor, s, settings.contour);
    r.seconds_contours += since(t);
    if (d.contour.points.size() < static_cast<size_t>(settings.min_region_points)) continue;
    t = std::chrono::steady_clock::now();
    perception::ContourResult object = objectInContour(image, d.contour, s, settings);
    // Grown again from the object's centre (our addition): S lies D from the shadow's foot, off the
    // centre, and the centre force holds the contour within about R_max of S, short of a large rock's
    // far side. The second object is kept when it holds S and is larger.
    const std::optional<Eigen::Vector2i> centre = settings.recentre ? centrePixel(object.region) : std::nullopt;
    if (centre && std::hypot(centre->x() - s.u, centre->y() - s.v) >= settings.recentre_min_pixels) {
      perception::StartPoint c = s;
      c.u = centre->x(), c.v = centre->y();
      c.point = image.point(c.u, c.v).cast<double>();
      const auto t_regrow = std::chrono::steady_clock::now();
      perception::ContourResult regrown = perception::growContour(image, r.features, sensor, c, settings.contour);
      r.seconds_contours += since(t_regrow);
      if (regrown.points.size() >= static_cast<size_t>(settings.min_region_points)) {
        perception::ContourResult object_regrown = objectInContour(image, regrown, c, settings);
        if (object_regrown.region(s.u, s.v) && object_regrown.points.size() > object.points.size()) {
          d.contour = std::move(regrown);
          object = std::move(object_regrown);
          ++r.recentred;
        }
      }
    }
    d.region = object.region;
    // One object found twice: each start lies in the other's region, or the regions overlap by half
    // (IoU >= 0.5; two starts on one rock whose regions each miss the other's start). The earlier
    // (the stronger start: shadows first, larger first) is kept.
    const bool again = std::any_of(r.detections.begin(), r.detections.end(), [&](const RockDetection& o) {
      if (o.region(d.start.u, d.start.v) != 0 && d.region(o.start.u, o.start.v) != 0) return true;
      size_t both = 0, either = 0;
      for (size_t p = 0; p < d.region.data.size(); ++p) {
        both += d.region.data[p] && o.region.data[p];
        either += d.region.data[p] || o.region.data[p];
      }
      return either > 0 && 2 * both >= either;
    });
    if (again) {
      r.seconds_contours += since(t);
      ++r.duplicates;
      continue;
    }
    // The superquadric describes the object's exposed part: its measured points above the terrain,
    // closed below by their footprint on it (every footprint_stride-th one: the bottom is a plane).
    const perception::TerrainCut object_cut =
        perception::cutAtTerrain(image, object, settings.terrain_ring, settings.min_height_above_terrain);
    std::vector<Vec3> points = object_cut.above;
    if (settings.footprint_stride > 0)
      for (size_t i = 0; i < object_cut.footprint.size(); i += static_cast<size_t>(settings.footprint_stride))
        points.push_back(object_cut.footprint[i]);
    d.fit = solvers::fitSuperquadric(points, settings.fit);
    r.seconds_fits += since(t);
    if (settings.surfaces && d.fit.status != solvers::SuperquadricFitStatus::kTooFewPoints &&
        d.fit.status != solvers::SuperquadricFitStatus::kFailed) {
      t = std::chrono::steady_clock::now();
      d.surface = perception::fitDeformableSurface(surfacePoints(image, d.region, settings.surface_ring), r.skeleton.polylines,
                                                   d.fit.superquadric.T_world_sq.translation(), settings.surface);
      r.seconds_surfaces += since(t);
    }
    r.detections.push_back(std::move(d));
  }
  return r;
}

RegionOverlap overlapWithRocks(const Image<std::uint8_t>& region, const Image<std::uint16_t>& rock_ids, const TerrainScene& scene) {
  std::vector<int> index_of(65536, -1);
  for (size_t i = 0; i < scene.rocks.size(); ++i) index_of[scene.rocks[i].mask_value] = static_cast<int>(i);
  std::vector<int> overlap(scene.rocks.size(), 0);
  RegionOverlap o;
  for (size_t p = 0; p < region.data.size() && p < rock_ids.data.size(); ++p) {
    if (!region.data[p]) continue;
    ++o.area;
    const int i = index_of[rock_ids.data[p]];
    if (rock_ids.data[p] && i >= 0) ++overlap[static_cast<size_t>(i)];
  }
  const auto best = std::max_element(overlap.begin(), overlap.end());
  if (best != overlap.end() && *best > 0) {
    o.rock = static_cast<int>(best - overlap.begin());
    o.overlap = *best;
  }
  return o;
}

namespace {

/// Mean |2 a_i - extent_i| / extent_i over the fitted axes i, extents of `exposed` along them.
double sizeError(const solvers::Superquadric& q, const std::vector<Vec3>& exposed, Eigen::Vector3d* per_axis = nullptr) {
  double error = 0.0;
  for (int axis = 0; axis < 3; ++axis) {
    const Vec3 u = q.T_world_sq.linear().col(axis);
    double lo = 1e9, hi = -1e9;
    for (const Vec3& p : exposed) lo = std::min(lo, p.dot(u)), hi = std::max(hi, p.dot(u));
    const double e = (2.0 * q.a[axis] - (hi - lo)) / std::max(hi - lo, 1e-6);
    if (per_axis) (*per_axis)[axis] = e;
    error += std::abs(e) / 3.0;
  }
  return error;
}

}  // namespace

RockPerceptionScores scoreRockPerception(const RockPerceptionResult& result, const TerrainScene& scene,
                                         const Image<std::uint16_t>& rock_ids, const GraspableRule& rule,
                                         const solvers::SuperquadricFitSettings& fit) {
  RockPerceptionScores s;
  const size_t n_rocks = scene.rocks.size();
  std::vector<int> visible(n_rocks, 0);
  std::vector<int> index_of(65536, -1);
  for (size_t i = 0; i < n_rocks; ++i) index_of[scene.rocks[i].mask_value] = static_cast<int>(i);
  for (const std::uint16_t id : rock_ids.data)
    if (id && index_of[id] >= 0) ++visible[static_cast<size_t>(index_of[id])];
  for (size_t i = 0; i < n_rocks; ++i) {
    const Rock& r = scene.rocks[i];
    RockTruthScore t;
    t.rock = static_cast<int>(i);
    t.visible_pixels = visible[i];
    const double size = rockSize(r);
    t.graspable = size >= rule.min_size && size <= rule.max_size && r.burial <= rule.max_burial &&
                  visible[i] >= rule.min_visible_pixels;
    s.rocks.push_back(t);
  }
  std::vector<double> ious, size_errors, size_errors_full_view, center_errors, surface_distances;
  for (size_t k = 0; k < result.detections.size(); ++k) {
    const RockDetection& d = result.detections[k];
    const RegionOverlap o = overlapWithRocks(d.region, rock_ids, scene);
    DetectionScore ds;
    if (o.rock >= 0) {
      ds.rock = o.rock;
      ds.iou = static_cast<double>(o.overlap) / static_cast<double>(o.area + visible[static_cast<size_t>(ds.rock)] - o.overlap);
      ds.matched = ds.iou >= 0.5;
      ious.push_back(ds.iou);
    }
    if (ds.matched && d.fit.status != solvers::SuperquadricFitStatus::kTooFewPoints &&
        d.fit.status != solvers::SuperquadricFitStatus::kFailed) {
      const std::vector<Vec3> exposed = exposedPart(scene.rocks[static_cast<size_t>(ds.rock)], scene.heightfield);
      if (!exposed.empty()) {
        const solvers::Superquadric& q = d.fit.superquadric;
        Vec3 centroid = Vec3::Zero();
        for (const Vec3& p : exposed) centroid += p;
        centroid /= static_cast<double>(exposed.size());
        ds.size_error = sizeError(q, exposed, &ds.axis_errors);
        const solvers::SuperquadricFit ideal = solvers::fitSuperquadric(exposed, fit);
        if (ideal.status != solvers::SuperquadricFitStatus::kTooFewPoints && ideal.status != solvers::SuperquadricFitStatus::kFailed) {
          ds.size_error_full_view = sizeError(ideal.superquadric, exposed);
          size_errors_full_view.push_back(ds.size_error_full_view);
        }
        if (d.surface.status != perception::DeformableSurfaceStatus::kNoData) {
          const Rock& rock = scene.rocks[static_cast<size_t>(ds.rock)];
          TriangleMesh truth = rock.mesh;
          for (Eigen::Vector3f& v : truth.vertices) v = (rock.T_world_rock * v.cast<double>()).cast<float>();
          const Vec3 c = rock.T_world_rock.translation();
          ds.surface_distance = perception::meanVertexDistanceToMesh(d.surface.mesh, truth, scene.heightfield.height(c.x(), c.y()));
          if (std::isfinite(ds.surface_distance)) surface_distances.push_back(ds.surface_distance);
          else ds.surface_distance = -1.0;  // no vertex above the sand
        }
        ds.center_error = (q.T_world_sq.translation() - centroid).norm();
        size_errors.push_back(ds.size_error);
        center_errors.push_back(ds.center_error);
      }
    }
    s.detections.push_back(ds);
  }
  // A rock is detected by its best-overlapping matched detection.
  for (size_t k = 0; k < s.detections.size(); ++k) {
    const DetectionScore& ds = s.detections[k];
    if (!ds.matched) continue;
    ++s.detections_matched;
    RockTruthScore& t = s.rocks[static_cast<size_t>(ds.rock)];
    if (t.detection < 0 || s.detections[static_cast<size_t>(t.detection)].iou < ds.iou) t.detection = static_cast<int>(k);
  }
  for (const RockTruthScore& t : s.rocks) {
    s.graspable += t.graspable;
    s.graspable_detected += t.graspable && t.detection >= 0;
  }
  s.recall = s.graspable ? static_cast<double>(s.graspable_detected) / s.graspable : 0.0;
  s.precision = s.detections.empty() ? 0.0 : static_cast<double>(s.detections_matched) / static_cast<double>(s.detections.size());
  s.contour_iou_median = median(ious);
  s.size_error_median = median(size_errors);
  s.size_error_full_view_median = median(size_errors_full_view);
  s.center_error_median = median(center_errors);
  if (!surface_distances.empty()) s.surface_distance_median = median(surface_distances);
  return s;
}

}  // namespace tactex::experiments
