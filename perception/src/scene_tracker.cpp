#include <tactex/perception/scene_tracker.hpp>
#include <tactex/perception/free_space.hpp>
#include <tactex/perception/support_columns.hpp>
#include <tactex/models/footprint.hpp>
#include <tactex/solvers/correspondence.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace tactex::perception {

std::string SceneTrackerSettings::validate() const {
  if (std::string p = observation.validate(); !p.empty()) return "observation: " + p;
  if (std::string p = plane.validate(); !p.empty()) return "plane: " + p;
  if (std::string p = candidates.validate(); !p.empty()) return "candidates: " + p;
  if (std::string p = change_sets.validate(); !p.empty()) return "change_sets: " + p;
  if (std::string p = tracking.validate(); !p.empty()) return "tracking: " + p;
  if (std::string p = model.validate(); !p.empty()) return "model: " + p;
  if (std::string p = projection.validate(); !p.empty()) return "projection: " + p;
  if (std::string p = color_border.validate(); !p.empty()) return "color_border: " + p;
  if (std::string p = hole_fill.validate(); !p.empty()) return "hole_fill: " + p;
  if (!(support_margin >= 0.0)) return "support_margin must be >= 0";
  if (min_moved_pixels < 1) return "min_moved_pixels must be >= 1";
  if (enlarge_below < 0 || enlarge_states < 1) return "enlarge_below must be >= 0 and enlarge_states >= 1";
  if (!(max_motion > 0.0)) return "max_motion must be positive";
  if (!(max_tilt_deg > 0.0 && max_tilt_deg <= 180.0)) return "max_tilt_deg must be in (0, 180]";
  if (min_component_pixels < 1) return "min_component_pixels must be >= 1";
  if (!(max_free_space > 0.0) || !(free_space_margin >= 0.0) || !(free_space_lateral >= 0.0) || free_space_min_points < 1)
    return "max_free_space must be positive, free_space_margin >= 0 and free_space_min_points >= 1";
  if (!(free_space_grazing_deg >= 0.0 && free_space_grazing_deg < 90.0)) return "free_space_grazing_deg must be in [0, 90)";
  if (!(relocalize_max_free_space >= 0.0) || !(relocalize_tie >= 0.0) || !(relocalize_turn_cost >= 0.0))
    return "relocalize_max_free_space, relocalize_tie and relocalize_turn_cost must be >= 0";
  if (!(relocalize_min_fitness >= 0.0 && relocalize_min_fitness <= 1.0)) return "relocalize_min_fitness must be in [0, 1]";
  if (!(relocalize_placed_max_distance >= 0.0)) return "relocalize_placed_max_distance must be >= 0";
  if (!(model_support_margin >= 0.0)) return "model_support_margin must be >= 0";
  if (!(split_distance > 0.0)) return "split_distance must be positive";
  if (!(split_min_explained >= 0.0 && split_min_explained <= 1.0 && split_min_gain >= 0.0))
    return "split_min_explained must be in [0, 1] and split_min_gain >= 0";
  return "";
}

const char* toString(StepOutcome outcome) {
  switch (outcome) {
    case StepOutcome::kMoved: return "moved";
    case StepOutcome::kNothingMoved: return "nothing_moved";
  }
  return "?";
}

SceneTracker::SceneTracker(const PinholeCamera& camera, const SceneTrackerSettings& settings)
    : camera_(camera), settings_(settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("SceneTrackerSettings: " + problem);
}

namespace {

/// Pixels of `mask`'s components (8-connected) with their sizes, largest first.
struct Component {
  std::vector<std::uint32_t> pixels;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

// Per-pixel flags of the change-set workspace (SceneTracker::change_flags_).
constexpr std::uint8_t kInMinus = 1, kInPlus = 2, kSeen = 4, kKept = 8;

/// The connected regions (8-neighbours) of the changed pixels minus u plus (each sorted, as change
/// sets are), largest first, ties in pixel order; each with the 3D centroid of its points (a C- pixel's
/// from P, a C+ pixel's from Q). Only the changed pixels and their neighbours are visited: `flags` (one
/// per pixel) is all zero on entry and holds kInMinus / kInPlus / kSeen on the changed pixels on return.
std::vector<Component> changeComponents(const std::vector<std::uint32_t>& minus, const std::vector<std::uint32_t>& plus,
                                        const OrganizedCloud& P, const OrganizedCloud& Q, int W, int H,
                                        std::vector<std::uint8_t>& flags) {
  for (const std::uint32_t i : minus) flags[i] |= kInMinus;
  for (const std::uint32_t i : plus) flags[i] |= kInPlus;
  std::vector<Component> out;
  std::vector<std::uint32_t> stack;
  // Starts in increasing pixel order (a merge of the two sorted sets): the regions come out in the
  // order a scan of the whole image would find them.
  auto m = minus.begin(), p = plus.begin();
  while (m != minus.end() || p != plus.end()) {
    const std::uint32_t start = p == plus.end() || (m != minus.end() && *m <= *p) ? *m : *p;
    if (m != minus.end() && *m == start) ++m;
    if (p != plus.end() && *p == start) ++p;
    if (flags[start] & kSeen) continue;
    Component c;
    stack.assign(1, start);
    flags[start] |= kSeen;
    while (!stack.empty()) {
      const std::uint32_t i = stack.back();
      stack.pop_back();
      c.pixels.push_back(i);
      const int u = static_cast<int>(i % static_cast<std::uint32_t>(W)), v = static_cast<int>(i / static_cast<std::uint32_t>(W));
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
          const size_t j = static_cast<size_t>(vv) * static_cast<size_t>(W) + static_cast<size_t>(uu);
          if ((flags[j] & (kInMinus | kInPlus)) && !(flags[j] & kSeen)) {
            flags[j] |= kSeen;
            stack.push_back(static_cast<std::uint32_t>(j));
          }
        }
    }
    size_t n = 0;  // the 3D centroid from the view each pixel's change came from
    for (const std::uint32_t i : c.pixels) {
      const Eigen::Vector3f* point = nullptr;
      if ((flags[i] & kInMinus) && P.points[i].allFinite()) point = &P.points[i];
      else if ((flags[i] & kInPlus) && Q.points[i].allFinite()) point = &Q.points[i];
      if (!point) continue;
      c.centroid += point->cast<double>();
      ++n;
    }
    if (n > 0) c.centroid /= static_cast<double>(n);
    out.push_back(std::move(c));
  }
  std::stable_sort(out.begin(), out.end(), [](const Component& a, const Component& b) { return a.pixels.size() > b.pixels.size(); });
  return out;
}

/// Removes from `pixels` those set in `mask` (the complement of keepIn, in place).
void eraseOn(std::vector<std::uint32_t>& pixels, const Image<std::uint8_t>& mask) {
  pixels.erase(std::remove_if(pixels.begin(), pixels.end(), [&](std::uint32_t i) { return mask.data[i] != 0; }), pixels.end());
}

std::vector<std::uint32_t> unite(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
  std::vector<std::uint32_t> out;
  out.reserve(a.size() + b.size());
  std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

size_t reliableCount(const Observation& view) {
  size_t count = 0;
  for (size_t i = 0; i < view.frame.status.size(); ++i) count += view.reliable(i);
  return count;
}

/// Per pixel of `view`: 1 where the pixel's ray misses the support, that is never meets its plane
/// or meets it outside the convex hull of the plane's inliers in `view` (grown by 1 cm). A pixel
/// measured nothing there because nothing was in range (the dark beyond the table); one that
/// meets the support measured nothing because of a range shadow or a dropout. All 0 without a plane.
std::vector<std::uint8_t> beyondSupport(const Observation& view, const PlaneFitResult& plane) {
  std::vector<std::uint8_t> out(view.cloud.points.size(), 0);
  if (plane.status != PlaneFitStatus::kOk || plane.inliers.size() != out.size()) return out;
  const Eigen::Vector3d n = plane.plane.normal.normalized();
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  std::vector<Vec2> on_plane;
  for (size_t i = 0; i < out.size(); ++i)
    if (plane.inliers[i] && view.cloud.points[i].allFinite()) {
      const Eigen::Vector3d p = view.cloud.points[i].cast<double>();
      on_plane.emplace_back(e1.dot(p), e2.dot(p));
    }
  const Polygon2 hull = convexHull(std::move(on_plane));
  if (hull.size() < 3) return out;
  const double grow = 0.01;  // m
  const auto inside = [&](const Vec2& q) {
    for (size_t k = 0; k < hull.size(); ++k) {
      const Vec2 a = hull[k], edge = hull[(k + 1) % hull.size()] - a;
      if (edge.x() * (q - a).y() - edge.y() * (q - a).x() < -grow * edge.norm()) return false;  // right of a CCW edge
    }
    return true;
  };
  const Intrinsics& K = view.intrinsics;
  const int W = view.width();
  for (size_t i = 0; i < out.size(); ++i) {
    const int u = static_cast<int>(i % static_cast<size_t>(W)), v = static_cast<int>(i / static_cast<size_t>(W));
    const Eigen::Vector3d ray((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
    const double along = plane.plane.normal.dot(ray);  // the camera (origin) is on the normal's side: d > 0
    if (along >= 0.0) {
      out[i] = 1;
      continue;
    }
    const Eigen::Vector3d hit = (-plane.plane.d / along) * ray;
    out[i] = !inside({e1.dot(hit), e2.dot(hit)});
  }
  return out;
}

template <typename T>
std::vector<T> pick(const std::vector<T>& values, const std::vector<std::uint32_t>& pixels) {
  std::vector<T> out;
  out.reserve(pixels.size());
  for (const std::uint32_t i : pixels) out.push_back(values[i]);
  return out;
}

/// Eq. (3.2) for `model`: the transition n -> n + 1 with its change-set pixels, points, normals
/// and colours taken from the two views.
void addChangeSets(ObjectModel& model, const Observation& P, const Observation& Q, int n, const TrackingResult& tracking, bool tracked,
                   bool relocalized, std::vector<std::uint32_t> minus, std::vector<std::uint32_t> plus) {
  ModelTransition transition;
  transition.from_state = n;
  transition.T_motion = tracking.T_motion;
  transition.tracked = tracked;
  transition.relocalized = relocalized;
  transition.information = tracking.forward.information;
  transition.minus = pick(P.cloud.points, minus);
  transition.plus = pick(Q.cloud.points, plus);
  const std::vector<Eigen::Vector3f> minus_normals = pick(P.normals, minus), plus_normals = pick(Q.normals, plus);
  const std::vector<Rgb8> minus_colors = P.cloud.colors.empty() ? std::vector<Rgb8>{} : pick(P.cloud.colors, minus);
  const std::vector<Rgb8> plus_colors = Q.cloud.colors.empty() ? std::vector<Rgb8>{} : pick(Q.cloud.colors, plus);
  transition.minus_pixels = std::move(minus);
  transition.plus_pixels = std::move(plus);
  model.addTransition(std::move(transition), minus_normals, plus_normals, minus_colors, plus_colors);
}

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

std::vector<std::uint8_t> SceneTracker::foregroundOf(const Observation& o) const {
  std::vector<std::uint8_t> fg(o.cloud.points.size(), 0);
  const bool plane_ok = plane_.status == PlaneFitStatus::kOk;
  const Eigen::Vector3f normal = plane_.plane.normal.cast<float>();
  const float d = static_cast<float>(plane_.plane.d), margin = static_cast<float>(settings_.support_margin);
  for (size_t i = 0; i < fg.size(); ++i) {
    const Eigen::Vector3f& p = o.cloud.points[i];
    if (!p.allFinite()) continue;
    fg[i] = !plane_ok || normal.dot(p) + d > margin;  // above the plane, by the margin
  }
  return fg;
}

const PlaneFitResult& SceneTracker::start(Observation first) {
  if (!observations_.empty()) throw std::logic_error("SceneTracker::start called twice");
  plane_ = fitSupportPlane(first.cloud, settings_.plane);
  if (plane_.status == PlaneFitStatus::kOk)
    candidates_ = findCandidates(first.cloud, plane_.plane, settings_.candidates, nullptr, &plane_.inliers);
  else
    candidates_.status = CandidateStatus::kNoCandidates;
  beyond_support_ = beyondSupport(first, plane_);
  foreground_.push_back(foregroundOf(first));
  measured_.push_back(reliableCount(first));
  observations_.push_back(std::move(first));
  return plane_;
}

ProjectedMask SceneTracker::projectedMask(const ObjectModel& model, int state) const {
  const Observation& view = observations_.at(static_cast<size_t>(state));
  const std::vector<Eigen::Vector3f>& points = model.pointsAt(state);
  const Isometry3 T_camera_obj = model.T_camera_obj(state);
  ProjectedMask out = projectAt(points, T_camera_obj, view);
  if (settings_.fill_to_support) fillToSupport(out, points, T_camera_obj, view);
  if (settings_.hole_fill.enabled) fillEnclosedHoles(out, view, foreground_.at(static_cast<size_t>(state)), settings_.hole_fill);
  if (settings_.color_border.enabled && view.frame.color.sameSize(view.width(), view.height()))
    settleBorderByColor(out, view.frame.color, view.frame.depth, settings_.color_border);
  return out;
}

ProjectedMask SceneTracker::heldMask(const ObjectModel& model, int state) const {
  return projectAt(model.pointsAt(state), model.T_camera_obj(state), observations_.at(static_cast<size_t>(state)));
}

ProjectedMask SceneTracker::projectAt(const std::vector<Eigen::Vector3f>& points_obj, const Isometry3& T_camera_obj,
                                      const Observation& view) const {
  ProjectionSettings projection = settings_.projection;  // splats no smaller than the model's spacing
  projection.splat_size = std::max(projection.splat_size, settings_.model.voxel);
  return projectPoints(points_obj, T_camera_obj, camera_.K, projection, &view.frame.depth);
}

void SceneTracker::fillToSupport(ProjectedMask& out, const std::vector<Eigen::Vector3f>& points_obj,
                                 const Isometry3& T_camera_obj, const Observation& view) const {
  if (plane_.status != PlaneFitStatus::kOk || points_obj.empty()) return;
  const double step = std::max(settings_.projection.splat_size, settings_.model.voxel);
  const std::vector<Eigen::Vector3f> columns = supportColumns(points_obj, planeInFrame(plane_.plane, T_camera_obj), step);
  if (columns.empty()) return;
  ProjectionSettings thin = settings_.projection;  // one-pixel splats: the columns do not widen the silhouette
  thin.splat_size = 1e-6;
  SupportFillSettings fill;
  fill.support_margin = settings_.support_margin;
  fill.depth_tolerance = std::max(settings_.projection.occlusion_tolerance, 0.0);
  fill.by_color = settings_.fill_by_color;
  perception::fillToSupport(out, projectPoints(columns, T_camera_obj, camera_.K, thin, &view.frame.depth), view, plane_.plane, fill);
}

Image<std::uint8_t> SceneTracker::surfaceMask(const ObjectModel& model, int state, double depth_tolerance) const {
  const ProjectedMask projected = heldMask(model, state);
  const Observation& view = observations_.at(static_cast<size_t>(state));
  const std::vector<std::uint8_t>& fore = foreground_.at(static_cast<size_t>(state));
  const int W = view.width(), H = view.height(), r = 2;  // px: splats leave holes between model points
  Image<std::uint8_t> mask(W, H, 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const size_t i = static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u);
      if (!fore[i] || !view.reliable(i)) continue;
      const float z = view.frame.depth.data[i];
      bool near = false;  // some model depth within r px agrees with the view's
      for (int dv = -r; dv <= r && !near; ++dv)
        for (int du = -r; du <= r && !near; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
          const size_t j = static_cast<size_t>(vv) * static_cast<size_t>(W) + static_cast<size_t>(uu);
          near = projected.mask.data[j] && std::abs(z - projected.depth.data[j]) <= depth_tolerance;
        }
      mask.data[i] = near;
    }
  return mask;
}

Image<std::uint8_t> SceneTracker::partialMask(const ObjectModel& model, int state) const {
  const Observation& view = observations_.at(static_cast<size_t>(state));
  Image<std::uint8_t> mask(view.width(), view.height(), 0);
  for (const ModelTransition& t : model.transitions()) {
    if (t.from_state == state - 1)
      for (const std::uint32_t i : t.plus_pixels) mask.data[i] = 1;
    if (t.from_state == state)
      for (const std::uint32_t i : t.minus_pixels) mask.data[i] = 1;
  }
  return mask;
}

/// The pixels of the change sets that belong to one object: the changed regions around the largest
/// one (or the one on the object's old mask), within max_motion of it. Changes farther away are
/// other objects' flicker, not this motion.
void SceneTracker::keepObjectChanges(ChangeSets& c, const Observation& P, const Observation& Q,
                                     const Image<std::uint8_t>* old_mask) {
  const int W = P.width(), H = P.height();
  for (const std::vector<std::uint32_t>* set : {&c.minus, &c.plus})
    if (!set->empty() && *std::max_element(set->begin(), set->end()) >= static_cast<std::uint32_t>(P.cloud.points.size()))
      throw std::invalid_argument("keepObjectChanges: pixel index outside the image");
  change_flags_.resize(P.cloud.points.size(), 0);  // all zero between calls
  std::vector<Component> parts = changeComponents(c.minus, c.plus, P.cloud, Q.cloud, W, H, change_flags_);
  parts.erase(std::remove_if(parts.begin(), parts.end(),
                             [&](const Component& p) { return p.pixels.size() < static_cast<size_t>(settings_.min_component_pixels); }),
              parts.end());
  if (!parts.empty()) {
    size_t seed = 0;
    if (old_mask) {  // the region most on the object's old mask
      size_t best = 0;
      for (size_t k = 0; k < parts.size(); ++k) {
        size_t on = 0;
        for (const std::uint32_t i : parts[k].pixels) on += old_mask->data[i] != 0;
        if (on > best) best = on, seed = k;
      }
    }
    for (const Component& p : parts)
      if ((p.centroid - parts[seed].centroid).norm() <= settings_.max_motion)
        for (const std::uint32_t i : p.pixels) change_flags_[i] |= kKept;
  }
  const auto kept = [&](const std::vector<std::uint32_t>& set) {
    std::vector<std::uint32_t> out;
    for (const std::uint32_t i : set)
      if (change_flags_[i] & kKept) out.push_back(i);
    return out;
  };
  std::vector<std::uint32_t> minus = kept(c.minus), plus = kept(c.plus);  // (a pixel may be in both)
  for (const std::vector<std::uint32_t>* set : {&c.minus, &c.plus})
    for (const std::uint32_t i : *set) change_flags_[i] = 0;  // the workspace back to all zero
  c.minus = std::move(minus);
  c.plus = std::move(plus);
}

StepReport SceneTracker::step(Observation next, const std::optional<Eigen::Vector3d>& pushed_camera) {
  if (observations_.empty()) throw std::logic_error("SceneTracker::step before start");
  const auto t0 = std::chrono::steady_clock::now();
  const int n = static_cast<int>(observations_.size()) - 1;
  // Refused before anything is kept: a view of another size must not become the next step's P.
  if (next.width() != observations_.back().width() || next.height() != observations_.back().height())
    throw std::invalid_argument("SceneTracker::step: the view differs in size");
  next.state = n + 1;
  foreground_.push_back(foregroundOf(next));
  measured_.push_back(reliableCount(next));
  observations_.push_back(std::move(next));
  const Observation& P = observations_[static_cast<size_t>(n)];
  const Observation& Q = observations_.back();

  StepReport report;
  report.from_state = n;

  // 1. Change sets without any object knowledge, and which model they fall on (its mask in P).
  auto t = std::chrono::steady_clock::now();
  ChangeSets all = computeChangeSets(P, Q, settings_.change_sets);
  // Our addition to thesis Sec. 3.1: where one view measured nothing (no frame did: nothing in range,
  // such as the dark beyond the table), the other view's point is the closer one. A tall box pushed
  // away from the camera rises in the image against that dark: the far part of its top appears
  // only there, and the depth-only rules had left it out of C+ (and its footprint a few centimetres
  // short). Only where the pixel's ray passes beyond the support (a range shadow on the table or on a
  // neighbour is no void) and only points above the plane count.
  // And not when one view measured under half as many pixels as the other: that is a sensor dropout,
  // not a motion of everything the other view sees.
  const size_t measured_P = measured_[static_cast<size_t>(n)], measured_Q = measured_.back();
  if (settings_.unmeasured_is_far && 2 * measured_P >= measured_Q && 2 * measured_Q >= measured_P) {
    const std::vector<std::uint8_t>& above_P = foreground_[static_cast<size_t>(n)];
    const std::vector<std::uint8_t>& above_Q = foreground_.back();
    std::vector<std::uint32_t> plus, minus;
    for (const std::uint32_t i : all.appeared)
      if (above_Q[i] && beyond_support_[i]) plus.push_back(i);
    for (const std::uint32_t i : all.vanished)
      if (above_P[i] && beyond_support_[i]) minus.push_back(i);
    all.plus = unite(all.plus, plus);
    all.minus = unite(all.minus, minus);
  }
  ChangeSets raw = all;
  keepObjectChanges(raw, P, Q, nullptr);
  int moved = -1;
  std::vector<Image<std::uint8_t>> old_masks(models_.size()), near_masks(models_.size());
  if (raw.minus.size() + raw.plus.size() >= static_cast<size_t>(settings_.min_moved_pixels)) {
    size_t best = 0;
    for (size_t m = 0; m < models_.size(); ++m) {
      if (models_[m].size() == 0) continue;
      old_masks[m] = heldMask(models_[m], n).mask;
      // Where it was last seen appearing counts too: a wrong pose estimate must not lose the object.
      Image<std::uint8_t> near = partialMask(models_[m], n);
      for (size_t i = 0; i < near.size(); ++i) near.data[i] |= old_masks[m].data[i];
      near = dilateMask(near, 3);
      near_masks[m] = near;
      size_t on = 0;
      for (const std::uint32_t i : raw.minus) on += near.data[i] != 0;
      for (const std::uint32_t i : raw.plus) on += near.data[i] != 0;
      if (on > best) best = on, moved = static_cast<int>(m);
    }
    if (best < std::max<size_t>(20, (raw.minus.size() + raw.plus.size()) / 10)) moved = -1;
  } else {
    report.change_sets = raw;
    report.seconds_change_sets = seconds(t);
    report.outcome = StepOutcome::kNothingMoved;
    for (ObjectModel& m : models_) m.addStillState();
    moved_model_.push_back(-1);
    if (pushed_camera) markNotMovable(*pushed_camera, n, report);
    report.seconds_total = seconds(t0);
    return report;
  }

  // 2. With a known model, the closer rule also takes the old points on its mask (thesis Fig. 3.2).
  ChangeSets c = raw;
  if (moved >= 0) {
    // Without a mask, C+ is every closer pixel; with it, C- also takes those of them on the mask. The
    // same as computeChangeSets(P, Q, settings, &mask), without a second pass over the image.
    const Image<std::uint8_t>& mask = old_masks[static_cast<size_t>(moved)];
    c = all;
    std::vector<std::uint32_t> on_mask;
    for (const std::uint32_t i : all.plus)
      if (mask.data[i] && P.reliable(i)) on_mask.push_back(i);  // (not where P measured nothing)
    c.minus = unite(all.minus, on_mask);
    keepObjectChanges(c, P, Q, &mask);
  } else {
    ObjectModel model("o" + std::to_string(next_id_++), 0, settings_.model);
    for (int s = 0; s < n; ++s) model.addStillState();  // it stood still until now
    models_.push_back(std::move(model));
    moved = static_cast<int>(models_.size()) - 1;
    report.new_model = true;
  }
  // 2b. Other known models the same push moved (shoved by the pushed object, or moving with it):
  // where such a model stood, at least min_moved_pixels of its mask turned farther (it left them; a
  // model the pushed one now only hides turns closer), and at most a fifth of its mask lies on the
  // pushed model's. Its pixels (near its mask, off the pushed model's) leave this motion's change
  // sets, and it is registered to the new view apart (2c).
  std::vector<size_t> others;
  std::vector<std::vector<std::uint32_t>> others_minus;
  // (Only beside a known model: when no model explained the changes, one of the models may be the
  // pushed object at a wrong place, and its changes are the new model's.)
  if (settings_.other_motions && !report.new_model) {
    const size_t me = static_cast<size_t>(moved);
    const Image<std::uint8_t>* mine = me < near_masks.size() && !near_masks[me].empty() ? &near_masks[me] : nullptr;
    for (size_t m = 0; m < old_masks.size(); ++m) {
      if (m == me || old_masks[m].empty()) continue;
      // A model whose mask lies largely on the pushed one's is a second model of the same object
      // (one restarted after an untracked push), not a second object.
      size_t on_mask = 0, shared = 0;
      for (size_t i = 0; i < old_masks[m].size(); ++i)
        if (old_masks[m].data[i]) ++on_mask, shared += mine && mine->data[i];
      if (5 * shared > on_mask) continue;
      std::vector<std::uint32_t> left;
      for (const std::uint32_t i : all.minus)
        if (old_masks[m].data[i] && !(mine && mine->data[i])) left.push_back(i);
      if (left.size() < static_cast<size_t>(settings_.min_moved_pixels)) continue;
      others.push_back(m);
      others_minus.push_back(std::move(left));
    }
    if (!others.empty()) {
      Image<std::uint8_t> theirs(P.width(), P.height(), 0);
      for (const size_t m : others)
        for (size_t i = 0; i < theirs.size(); ++i) theirs.data[i] |= near_masks[m].data[i] && !(mine && mine->data[i]);
      eraseOn(c.minus, theirs);
      eraseOn(c.plus, theirs);
    }
  }
  ObjectModel& model = models_[static_cast<size_t>(moved)];
  report.model = model.id();
  report.change_sets = c;

  // 3. Enlarged change sets (end of thesis Sec. 3.2): compare with the views of earlier states in which
  // only this object had moved since.
  std::vector<std::uint32_t> minus = c.minus, plus = c.plus;
  // (Not when another model moved too: the earlier views' differences would hold its motion.)
  if (settings_.enlarge_change_sets && others.empty() && (minus.size() < static_cast<size_t>(settings_.enlarge_below) ||
                                        plus.size() < static_cast<size_t>(settings_.enlarge_below))) {
    // Only around this motion's changes: the object stood and stands within max_motion of them.
    const int W = P.width(), H = P.height();
    PixelBox box{W, H, 0, 0};
    for (const std::vector<std::uint32_t>* set : {&c.minus, &c.plus})
      for (const std::uint32_t i : *set) {
        const int u = static_cast<int>(i % static_cast<std::uint32_t>(W)), v = static_cast<int>(i / static_cast<std::uint32_t>(W));
        box.u0 = std::min(box.u0, u), box.v0 = std::min(box.v0, v), box.u1 = std::max(box.u1, u + 1), box.v1 = std::max(box.v1, v + 1);
      }
    double z_min = std::numeric_limits<double>::infinity();  // the nearest change: the widest margin in pixels
    for (const std::uint32_t i : c.plus) z_min = std::min(z_min, static_cast<double>(Q.frame.depth.data[i]));
    for (const std::uint32_t i : c.minus) z_min = std::min(z_min, static_cast<double>(P.frame.depth.data[i]));
    const int margin = std::isfinite(z_min) ? static_cast<int>(std::ceil(camera_.K.fx * settings_.max_motion / z_min)) : W;
    box.u0 -= margin, box.v0 -= margin, box.u1 += margin, box.v1 += margin;
    // The view that adds the most, by raw counts; only its changes are then cleaned of flicker.
    size_t best = 0;
    ChangeSets enlarged;
    for (int j = n - 1; j >= std::max(0, n - settings_.enlarge_states) &&
                        (moved_model_[static_cast<size_t>(j)] == moved || moved_model_[static_cast<size_t>(j)] == -1);
         --j) {
      const Observation& V = observations_[static_cast<size_t>(j)];
      ChangeSets e;
      e.minus = closerPixels(P, V, box, settings_.change_sets);  // where the object stood in P, not in V
      e.plus = closerPixels(Q, V, box, settings_.change_sets);   // where it stands in Q, not in V
      const size_t gain = e.minus.size() + e.plus.size();
      if (gain > best) {
        best = gain;
        report.enlarged_with = j;
        enlarged = std::move(e);
      }
    }
    if (report.enlarged_with >= 0) {
      const size_t m = static_cast<size_t>(moved);
      keepObjectChanges(enlarged, P, Q, m < old_masks.size() && !old_masks[m].empty() ? &old_masks[m] : nullptr);
      minus = unite(c.minus, enlarged.minus);
      plus = unite(c.plus, enlarged.plus);
    }
  }
  // 2c. Each other moved model (2b) registered to the new view from where it stood (relocalize, from
  // identity). Where it now stands (its projection at the registered pose) leaves the pushed model's
  // C+ and is its own. No registration passing the free-space test: its motion is unknown, and its
  // model restarts from what appeared there (ObjectModel::addTransition, untracked).
  std::vector<Relocalization> others_found;
  std::vector<std::vector<std::uint32_t>> others_plus(others.size());
  for (size_t k = 0; k < others.size(); ++k) {
    const ObjectModel& other = models_[others[k]];
    others_found.push_back(relocalize(other, n, Q, foreground_.back(), {}, Isometry3::Identity()));
    if (!others_found.back().ok) continue;
    const Image<std::uint8_t> now =
        dilateMask(projectAt(other.pointsAt(n), others_found.back().registration.T_target_source * other.T_camera_obj(n), Q).mask, 2);
    for (const std::uint32_t i : all.plus)
      if (now.data[i]) others_plus[k].push_back(i);
    eraseOn(plus, now);
  }
  report.minus = minus.size();
  report.plus = plus.size();
  report.seconds_change_sets = seconds(t);

  // 4. Tracking: C- against Q, C+ against P (thesis Sec. 3.2), from the previous motion or identity.
  t = std::chrono::steady_clock::now();
  const std::vector<std::uint8_t>& use_P = foreground_[static_cast<size_t>(n)];
  const std::vector<std::uint8_t>& use_Q = foreground_.back();
  const ModelTransition* previous = nullptr;
  for (const ModelTransition& tr : model.transitions())
    if (tr.tracked) previous = &tr;
  const Eigen::Vector3d support_normal =
      plane_.status == PlaneFitStatus::kOk ? plane_.plane.normal : Eigen::Vector3d::Zero();
  if (settings_.initial_from_previous && previous)
    report.tracking =
        trackMotion(P, Q, minus, plus, previous->T_motion, use_P, use_Q, settings_.tracking, support_normal);
  if (!(settings_.initial_from_previous && previous) || report.tracking.status != TrackingStatus::kOk) {
    TrackingResult from_identity =
        trackMotion(P, Q, minus, plus, Isometry3::Identity(), use_P, use_Q, settings_.tracking, support_normal);
    if (!(settings_.initial_from_previous && previous) || from_identity.status == TrackingStatus::kOk) {
      from_identity.seconds += report.tracking.seconds;
      report.tracking = std::move(from_identity);
    }
  }
  if (plane_.status == PlaneFitStatus::kOk) {  // pushed objects slide and turn on their support
    const Eigen::Vector3d up = plane_.plane.normal;
    report.tilt_deg = std::acos(std::clamp((report.tracking.T_motion.linear() * up).dot(up), -1.0, 1.0)) * 180.0 / M_PI;
    if (report.tracking.status == TrackingStatus::kOk && report.tilt_deg > settings_.max_tilt_deg)
      report.tracking.status = TrackingStatus::kInconsistent;
  }
  report.free_space = -1.0;
  if (report.tracking.status == TrackingStatus::kOk && settings_.max_free_space < 1.0 &&
      model.pointsAt(n).size() >= static_cast<size_t>(settings_.free_space_min_points)) {
    const Eigen::Isometry3f T = (report.tracking.T_motion * model.T_camera_obj(n)).cast<float>();
    std::vector<Eigen::Vector3f> moved_points, moved_normals;
    moved_points.reserve(model.pointsAt(n).size());
    for (const Eigen::Vector3f& p : model.pointsAt(n)) moved_points.push_back(T * p);
    const bool current = model.segmentStart() <= n;  // pointsAt(n) are points(), whose normals are known
    if (current)
      for (const Eigen::Vector3f& normal : model.normals()) moved_normals.push_back(T.linear() * normal);
    report.free_space = freeSpaceFraction(moved_points, Q, camera_.K, settings_.change_sets, settings_.free_space_margin,
                                          settings_.free_space_lateral, current ? &moved_normals : nullptr,
                                          settings_.free_space_grazing_deg);
    if (report.free_space > settings_.max_free_space) report.tracking.status = TrackingStatus::kInconsistent;
  }
  // 4d. Part of the model moved (two touching objects in one model, one of them pushed): the
  // change-set motion is seen through on part of the model only, and that part the view still finds
  // where it stood. Points the motion contradicts and identity confirms are the still part, points
  // the motion confirms and identity contradicts the moved one, the others go with the nearer
  // labelled point; when both parts are large enough and each agrees with the view (free space at
  // most max_free_space, moved and still), the still part becomes a model of its own.
  // Enlarged change sets hold every part of the model that moved since that view, so when they failed
  // the motion tried is that of this transition's own change sets.
  std::optional<ObjectModel> parted;
  std::optional<TrackingResult> own;
  const bool may_part = settings_.split_parts && !report.new_model && model.segmentStart() <= n;
  const bool seen_through = report.tracking.status == TrackingStatus::kInconsistent && report.free_space > settings_.max_free_space;
  if (may_part && !seen_through && report.tracking.status != TrackingStatus::kOk && report.enlarged_with >= 0) {
    own = trackMotion(P, Q, c.minus, c.plus, Isometry3::Identity(), use_P, use_Q, settings_.tracking, support_normal);
    if (own->status != TrackingStatus::kOk) own.reset();
  }
  if (may_part && (seen_through || own)) {
    const Eigen::Isometry3f T_n = model.T_camera_obj(n).cast<float>();
    const Eigen::Isometry3f T = (own ? own->T_motion : report.tracking.T_motion).cast<float>();
    std::vector<Eigen::Vector3f> at_n, moved_points, at_n_normals, moved_normals;
    for (const Eigen::Vector3f& p : model.points()) at_n.push_back(T_n * p), moved_points.push_back(T * (T_n * p));
    for (const Eigen::Vector3f& normal : model.normals())
      at_n_normals.push_back(T_n.linear() * normal), moved_normals.push_back(T.linear() * (T_n.linear() * normal));
    const double grazing = settings_.free_space_grazing_deg;
    const std::vector<std::int8_t> if_moved = seenThrough(moved_points, Q, camera_.K, settings_.change_sets, settings_.free_space_margin,
                                                          settings_.free_space_lateral, &moved_normals, grazing);
    const std::vector<std::int8_t> if_still = seenThrough(at_n, Q, camera_.K, settings_.change_sets, settings_.free_space_margin,
                                                          settings_.free_space_lateral, &at_n_normals, grazing);
    std::vector<Eigen::Vector3f> labelled;
    std::vector<bool> labelled_still;
    for (size_t i = 0; i < at_n.size(); ++i) {
      if (if_moved[i] == 1 && if_still[i] == 0) labelled.push_back(model.points()[i]), labelled_still.push_back(true);
      if (if_moved[i] == 0 && if_still[i] == 1) labelled.push_back(model.points()[i]), labelled_still.push_back(false);
    }
    size_t still_count = 0;
    for (const bool b : labelled_still) still_count += b;
    const auto enough = static_cast<size_t>(settings_.free_space_min_points);
    if (still_count >= enough && labelled.size() - still_count >= enough) {
      const float reach = 0.05f;  // m: farther from every labelled point, a point stays with the moved part
      const solvers::NearestNeighborTarget index(labelled, {}, reach);
      std::vector<bool> still(at_n.size(), false);
      std::vector<Eigen::Vector3f> moving_part, still_part, moving_normals, still_normals;
      for (size_t i = 0; i < at_n.size(); ++i) {
        solvers::TargetPoint hit;
        still[i] = index.find(model.points()[i], reach, hit) && labelled_still[static_cast<size_t>(hit.index)];
        (still[i] ? still_part : moving_part).push_back(still[i] ? at_n[i] : moved_points[i]);
        (still[i] ? still_normals : moving_normals).push_back(still[i] ? at_n_normals[i] : moved_normals[i]);
      }
      const auto fraction = [&](const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals) {
        return freeSpaceFraction(points, Q, camera_.K, settings_.change_sets, settings_.free_space_margin, settings_.free_space_lateral,
                                 &normals, grazing);
      };
      const double moving_free = fraction(moving_part, moving_normals), still_free = fraction(still_part, still_normals);
      if (still_part.size() >= enough && moving_part.size() >= enough && moving_free <= settings_.max_free_space &&
          still_free <= settings_.max_free_space) {
        parted = model.splitOff(still, "o" + std::to_string(next_id_++));
        report.split_model = parted->id();
        report.split_tracking.status = TrackingStatus::kOk;  // it stood still
        if (own) {
          own->seconds += report.tracking.seconds;
          report.tracking = std::move(*own);
          minus = c.minus, plus = c.plus;
          report.minus = minus.size(), report.plus = plus.size();
          report.enlarged_with = -1;
        }
        report.tracking.status = TrackingStatus::kOk;
        report.free_space = moving_free;
        // Enlarged change sets may hold where the parted object moved before: not this motion's.
        const Image<std::uint8_t> there = dilateMask(projectAt(parted->points(), parted->T_camera_obj(n), P).mask, 2);
        eraseOn(minus, there);
        eraseOn(plus, there);
      }
    }
  }
  // Recovery: the whole model registered to the new view (relocalize).
  const bool failed = report.tracking.status == TrackingStatus::kInconsistent || report.tracking.status == TrackingStatus::kNotConverged;
  if (failed && settings_.relocalize) {
    Relocalization r = relocalize(model, n, Q, use_Q, plus, report.tracking.T_motion);
    if (r.ok) {
      report.tracking.T_motion = r.registration.T_target_source;
      report.tracking.status = TrackingStatus::kOk;
      report.tracking.fitness = r.registration.fitness;
      report.tracking.inlier_rmse = r.registration.inlier_rmse;
      report.tracking.forward.information = r.registration.information;  // of the whole model's registration
      report.free_space = r.free_space;
      report.tilt_deg = r.tilt_deg;
      report.relocalized = true;
    }
  }
  // 4b. Two objects moved at once (touching objects, one candidate, pushed apart): no single motion
  // explains the change sets. The change-set points the forward estimate carries onto the other
  // view are one object, the rest another; when each part tracks on its own (status ok) and the
  // two motions differ, they become two models. Only for a new model (the push that first moved
  // a candidate): an existing model would keep points of both.
  std::vector<std::uint32_t> other_minus, other_plus;
  TrackingResult other_tracking;
  if (settings_.split_motions && report.new_model && report.tracking.status != TrackingStatus::kOk &&
      minus.size() >= 2 * static_cast<size_t>(settings_.tracking.min_points)) {
    const solvers::ProjectiveTarget in_Q(Q.intrinsics, Q.cloud.points, Q.normals, use_Q, 2);
    const solvers::ProjectiveTarget in_P(P.intrinsics, P.cloud.points, P.normals, use_P, 2);
    const Eigen::Isometry3f T = report.tracking.T_motion.cast<float>(), T_inverse = T.inverse();
    const float d = static_cast<float>(settings_.split_distance);
    std::vector<std::uint32_t> a_minus, a_plus, b_minus, b_plus;
    solvers::TargetPoint hit;
    // A point follows the motion when it lands on the other view's surface: near a point there, within
    // split_distance / 3 along that point's normal, the normals agreeing within 25 degrees.
    const auto follows = [&](const Eigen::Vector3f& p, const Eigen::Vector3f& normal, const Eigen::Isometry3f& M,
                             const solvers::ProjectiveTarget& target) {
      if (!p.allFinite() || !target.find(M * p, d, hit)) return false;
      if (!hit.normal.allFinite() || !normal.allFinite()) return true;
      return std::abs(hit.normal.dot(M * p - hit.point)) < d / 3.0f && hit.normal.dot(M.linear() * normal) > 0.9f;
    };
    for (const std::uint32_t i : minus) (follows(P.cloud.points[i], P.normals[i], T, in_Q) ? a_minus : b_minus).push_back(i);
    for (const std::uint32_t i : plus) (follows(Q.cloud.points[i], Q.normals[i], T_inverse, in_P) ? a_plus : b_plus).push_back(i);
    const size_t enough = static_cast<size_t>(settings_.tracking.min_points);
    if (a_minus.size() >= enough && b_minus.size() >= enough) {
      TrackingResult a = trackMotion(P, Q, a_minus, a_plus, Isometry3::Identity(), use_P, use_Q, settings_.tracking, support_normal);
      TrackingResult b = trackMotion(P, Q, b_minus, b_plus, Isometry3::Identity(), use_P, use_Q, settings_.tracking, support_normal);
      // Two rounds of reassignment: each point to the motion that carries it closer to the other
      // view's surface (point to plane), then both tracked again from their estimates.
      const auto residual = [&](const Eigen::Vector3f& p, const Eigen::Isometry3f& M, const solvers::ProjectiveTarget& target) {
        if (!p.allFinite() || !target.find(M * p, 4.0f * d, hit)) return std::numeric_limits<float>::infinity();
        return hit.normal.allFinite() ? std::abs(hit.normal.dot(M * p - hit.point)) : (M * p - hit.point).norm();
      };
      for (int round = 0; round < 2 && a.status == TrackingStatus::kOk && b.status == TrackingStatus::kOk; ++round) {
        const Eigen::Isometry3f Ta = a.T_motion.cast<float>(), Tb = b.T_motion.cast<float>();
        const Eigen::Isometry3f Ta_inverse = Ta.inverse(), Tb_inverse = Tb.inverse();
        std::vector<std::uint32_t> am, ap, bm, bp;
        for (const std::uint32_t i : minus)
          (residual(P.cloud.points[i], Ta, in_Q) <= residual(P.cloud.points[i], Tb, in_Q) ? am : bm).push_back(i);
        for (const std::uint32_t i : plus)
          (residual(Q.cloud.points[i], Ta_inverse, in_P) <= residual(Q.cloud.points[i], Tb_inverse, in_P) ? ap : bp).push_back(i);
        if (am.size() < enough || bm.size() < enough) break;
        TrackingResult a2 = trackMotion(P, Q, am, ap, a.T_motion, use_P, use_Q, settings_.tracking, support_normal);
        TrackingResult b2 = trackMotion(P, Q, bm, bp, b.T_motion, use_P, use_Q, settings_.tracking, support_normal);
        if (a2.status != TrackingStatus::kOk || b2.status != TrackingStatus::kOk) break;
        a = std::move(a2), b = std::move(b2);
        a_minus = std::move(am), a_plus = std::move(ap), b_minus = std::move(bm), b_plus = std::move(bp);
      }
      const Isometry3 between = a.T_motion.inverse() * b.T_motion;
      const bool differ = between.translation().norm() > 0.005 || Eigen::AngleAxisd(between.linear()).angle() > 2.0 * M_PI / 180.0;
      // Two motions must explain the change sets clearly better than the one: the share of C- (and
      // C+) points either carries onto the other view's surface against the single estimate's.
      const auto explained = [&](const std::vector<Eigen::Isometry3f>& motions) {
        size_t good = 0, total = 0;
        for (const std::uint32_t i : minus) {
          float best = std::numeric_limits<float>::infinity();
          for (const Eigen::Isometry3f& M : motions) best = std::min(best, residual(P.cloud.points[i], M, in_Q));
          good += best < 0.5f * d, ++total;
        }
        for (const std::uint32_t i : plus) {
          float best = std::numeric_limits<float>::infinity();
          for (const Eigen::Isometry3f& M : motions) best = std::min(best, residual(Q.cloud.points[i], M.inverse(), in_P));
          good += best < 0.5f * d, ++total;
        }
        return total ? static_cast<double>(good) / static_cast<double>(total) : 0.0;
      };
      const double one = explained({T}), two = explained({a.T_motion.cast<float>(), b.T_motion.cast<float>()});
      report.split_explained = {one, two};
      const bool better = two >= settings_.split_min_explained && two >= one + settings_.split_min_gain;
      if (a.status == TrackingStatus::kOk && b.status == TrackingStatus::kOk && differ && better) {
        if (b_minus.size() > a_minus.size()) std::swap(a, b), std::swap(a_minus, b_minus), std::swap(a_plus, b_plus);
        report.tracking = std::move(a);
        minus = std::move(a_minus), plus = std::move(a_plus);
        other_minus = std::move(b_minus), other_plus = std::move(b_plus);
        other_tracking = std::move(b);
      }
    }
  }
  report.seconds_tracking = seconds(t);

  // 5. The model (thesis Eq. 3.2); every other model stood still. Change-set points on the support
  // (within model_support_margin: mixed pixels and noise at the object's foot) are the table.
  t = std::chrono::steady_clock::now();
  if (settings_.model_support_margin > 0.0 && plane_.status == PlaneFitStatus::kOk) {
    const Eigen::Vector3f normal = plane_.plane.normal.cast<float>();
    const float d = static_cast<float>(plane_.plane.d), margin = static_cast<float>(settings_.model_support_margin);
    const auto above = [&](std::vector<std::uint32_t>& pixels, const Observation& view) {
      pixels.erase(std::remove_if(pixels.begin(), pixels.end(),
                                  [&](std::uint32_t i) { return !(normal.dot(view.cloud.points[i]) + d > margin); }),
                   pixels.end());
    };
    above(minus, P);
    above(plus, Q);
    above(other_minus, P);
    above(other_plus, Q);
    for (std::vector<std::uint32_t>& pixels : others_minus) above(pixels, P);
    for (std::vector<std::uint32_t>& pixels : others_plus) above(pixels, Q);
  }
  addChangeSets(model, P, Q, n, report.tracking, report.tracking.status == TrackingStatus::kOk, report.relocalized, std::move(minus),
                std::move(plus));
  model.movable = true;
  for (size_t k = 0; k < others.size(); ++k) {  // 2b-2c: moved too, tracked apart (or restarted)
    ObjectModel& other = models_[others[k]];
    const Relocalization& found = others_found[k];
    TrackingResult tracking;
    tracking.status = found.ok ? TrackingStatus::kOk : TrackingStatus::kNotConverged;
    if (found.ok) {
      tracking.T_motion = found.registration.T_target_source;
      tracking.fitness = found.registration.fitness;
      tracking.inlier_rmse = found.registration.inlier_rmse;
      tracking.forward.information = found.registration.information;
    }
    StepReport::OtherMotion reported;
    reported.model = other.id();
    reported.minus = others_minus[k].size();
    reported.tracked = found.ok;
    reported.T_motion = tracking.T_motion;
    reported.free_space = found.free_space;
    report.also_moved.push_back(reported);
    addChangeSets(other, P, Q, n, tracking, found.ok, found.ok, std::move(others_minus[k]), std::move(others_plus[k]));
  }
  for (size_t m = 0; m < models_.size(); ++m)
    if (static_cast<int>(m) != moved && std::find(others.begin(), others.end(), m) == others.end()) models_[m].addStillState();
  moved_model_.push_back(others.empty() ? moved : -2);  // -2: several moved (no enlargement across it)
  if (parted) {  // 4d: the part that stood still
    parted->addStillState();
    models_.push_back(std::move(*parted));
  }
  if (!other_minus.empty()) {  // the second object of a split (4b), a model of its own
    ObjectModel second("o" + std::to_string(next_id_++), 0, settings_.model);
    for (int st = 0; st < n; ++st) second.addStillState();  // it stood still until now
    addChangeSets(second, P, Q, n, other_tracking, true, false, std::move(other_minus), std::move(other_plus));
    report.split_model = second.id();
    report.split_tracking = std::move(other_tracking);
    models_.push_back(std::move(second));
  }
  report.outcome = StepOutcome::kMoved;
  report.seconds_model = seconds(t);
  report.seconds_total = seconds(t0);
  return report;
}

/// The whole model (as it stood in state n) registered to the view Q, from `estimate`, identity and
/// the estimate turned by a quarter and a half about the support's normal (a box's symmetric flips
/// match its change sets), and, when `plus` (pixels of Q where something appeared) is not empty,
/// every 30 degrees about the normal moved onto their centroid. Of the hypotheses that pass the
/// free-space test (relocalize_max_free_space) and the tilt test, those whose fitness less free space
/// (less relocalize_turn_cost per half turn) is within relocalize_tie of the best are alike to the
/// view; the smallest turn among them is kept (pickRelocalization).
SceneTracker::Relocalization SceneTracker::relocalize(const ObjectModel& model, int n, const Observation& Q,
                                                      const std::vector<std::uint8_t>& use_Q,
                                                      const std::vector<std::uint32_t>& plus,
                                                      const Isometry3& estimate) const {
  Relocalization out;
  if (model.segmentStart() > n || model.size() < static_cast<size_t>(settings_.free_space_min_points)) return out;
  const Eigen::Vector3d support_normal =
      plane_.status == PlaneFitStatus::kOk ? plane_.plane.normal : Eigen::Vector3d::Zero();
  const Eigen::Isometry3f T_n = model.T_camera_obj(n).cast<float>();
  std::vector<Eigen::Vector3f> points, normals;
  for (size_t i = 0; i < model.size(); ++i) {
    points.push_back(T_n * model.points()[i]);
    normals.push_back(T_n.linear() * model.normals()[i]);
  }
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : points) centroid += p.cast<double>();
  centroid /= static_cast<double>(points.size());
  const Eigen::Vector3d up = plane_.status == PlaneFitStatus::kOk ? plane_.plane.normal : Eigen::Vector3d::UnitZ();
  // Where the object now shows itself: the centroid of C+ (plus the model's height above it).
  Eigen::Vector3d appeared = Eigen::Vector3d::Zero();
  size_t count = 0;
  for (const std::uint32_t i : plus)
    if (Q.cloud.points[i].allFinite()) appeared += Q.cloud.points[i].cast<double>(), ++count;
  std::vector<Isometry3> hypotheses;
  const auto turned = [&](const Isometry3& T, double angle, const Eigen::Vector3d& to) {
    Isometry3 turn = Isometry3::Identity();  // about the support normal through the moved centroid, then shifted
    const Eigen::Vector3d at = T * centroid;
    turn.linear() = Eigen::AngleAxisd(angle, up).toRotationMatrix();
    turn.translation() = at - turn.linear() * at + (to - at) - (to - at).dot(up) * up;
    return turn * T;
  };
  hypotheses.push_back(estimate);
  hypotheses.push_back(Isometry3::Identity());
  for (const double quarter : {0.5, -0.5, 1.0}) hypotheses.push_back(turned(estimate, quarter * M_PI, estimate * centroid));
  const size_t first_placed = hypotheses.size();
  if (count > 0) {  // every 30 degrees about the support's normal, moved onto C+
    appeared /= static_cast<double>(count);
    for (int k = 0; k < 12; ++k) hypotheses.push_back(turned(Isometry3::Identity(), k * M_PI / 6.0, appeared));
  }
  // Every hypothesis the view accepts, then the best explained less contradicted; of those it cannot
  // tell from that one, the smallest turn (a symmetric body matches at any angle: the motion that explains the view
  // with the least rotation is the likeliest push).
  std::vector<Relocalization> accepted;
  const TrackingSettings placed = settings_.relocalize_placed_max_distance > 0.0  // for hypotheses placed on C+
                                      ? withCoarseStagesUpTo(settings_.tracking, settings_.relocalize_placed_max_distance)
                                      : settings_.tracking;
  const auto test = [&](const Isometry3& h, bool near) {  // accepted gets the registration when the view accepts it
    bool ok = false;
    const solvers::IcpResult r = alignToView(points, normals, Q, use_Q, h, near ? placed : settings_.tracking, support_normal, ok);
    if (!ok || r.fitness < settings_.relocalize_min_fitness) return;
    std::vector<Eigen::Vector3f> candidate_points, candidate_normals;
    const Eigen::Isometry3f T = r.T_target_source.cast<float>();
    for (const Eigen::Vector3f& p : points) candidate_points.push_back(T * p);
    for (const Eigen::Vector3f& normal : normals) candidate_normals.push_back(T.linear() * normal);
    const double fs = freeSpaceFraction(candidate_points, Q, camera_.K, settings_.change_sets, settings_.free_space_margin,
                                        settings_.free_space_lateral, &candidate_normals, settings_.free_space_grazing_deg);
    const double tilt = std::acos(std::clamp((r.T_target_source.linear() * up).dot(up), -1.0, 1.0)) * 180.0 / M_PI;
    if (fs <= settings_.relocalize_max_free_space && tilt <= settings_.max_tilt_deg) accepted.push_back({true, r, fs, tilt});
  };
  for (size_t k = 0; k < hypotheses.size(); ++k) test(hypotheses[k], k >= first_placed);
  // Each accepted registration's half turn about the support normal, registered again: a box matches
  // itself turned by half a turn, and when the view shows too little to pin it down (one narrow face
  // at grazing light), the registration from near the true pose may slide off while its twin fits.
  // The twin then ties with it and the smaller turn below wins.
  const size_t first_pass = accepted.size();
  for (size_t k = 0; k < first_pass; ++k) {
    const Isometry3 T = accepted[k].registration.T_target_source;
    test(turned(T, M_PI, T * centroid), true);
  }
  std::vector<RelocalizationHypothesis> alike;
  for (const Relocalization& a : accepted)
    alike.push_back({a.free_space, Eigen::AngleAxisd(a.registration.T_target_source.linear()).angle(), a.registration.fitness});
  if (const int k = pickRelocalization(alike, settings_.relocalize_tie, settings_.relocalize_turn_cost); k >= 0)
    out = accepted[static_cast<size_t>(k)];
  return out;
}

int pickRelocalization(const std::vector<RelocalizationHypothesis>& accepted, double tie, double turn_cost) {
  if (accepted.empty()) return -1;
  const auto score = [&](const RelocalizationHypothesis& h) {
    return h.fitness - h.free_space - turn_cost * std::abs(h.turn) / M_PI;
  };
  double best_score = score(accepted.front());
  for (const RelocalizationHypothesis& h : accepted) best_score = std::max(best_score, score(h));
  int best = -1;
  for (size_t k = 0; k < accepted.size(); ++k)
    if (score(accepted[k]) >= best_score - tie && (best < 0 || accepted[k].turn < accepted[static_cast<size_t>(best)].turn))
      best = static_cast<int>(k);
  return best;
}

/// Nothing moved although the robot pushed at `pushed`: the object there is not movable (thesis
/// Ch. 4 intro: blocked, too heavy or part of the environment).
void SceneTracker::markNotMovable(const Eigen::Vector3d& pushed, int state, StepReport& report) {
  // The object nearest the push, among the models (where they stand in `state`) and the candidates
  // of that state's view; a candidate on a model's mask is that model.
  const Eigen::Vector3f at = pushed.cast<float>();
  double best = settings_.max_push_distance;
  int best_model = -1, best_candidate = -1;
  for (size_t m = 0; m < models_.size(); ++m) {
    const Eigen::Isometry3f T = models_[m].T_camera_obj(state).cast<float>();
    for (const Eigen::Vector3f& p : models_[m].points()) {
      const double d = (T * p - at).norm();
      if (d < best) best = d, best_model = static_cast<int>(m);
    }
  }
  const Observation& view = observations_[static_cast<size_t>(state)];
  CandidateResult found;
  if (plane_.status == PlaneFitStatus::kOk) {
    found = findCandidates(view.cloud, plane_.plane, settings_.candidates, nullptr, &plane_.inliers);
    for (size_t k = 0; k < found.candidates.size(); ++k)
      for (const size_t i : found.candidates[k].pixels) {
        const double d = (view.cloud.points[i] - at).norm();
        if (d < best) best = d, best_candidate = static_cast<int>(k), best_model = -1;
      }
  }
  if (best_candidate >= 0) {
    const std::vector<size_t>& pixels = found.candidates[static_cast<size_t>(best_candidate)].pixels;
    for (size_t m = 0; m < models_.size() && best_model < 0; ++m) {
      if (models_[m].size() == 0) continue;
      const Image<std::uint8_t> mask = heldMask(models_[m], state).mask;
      size_t on = 0;
      for (const size_t i : pixels) on += mask.data[i] != 0;
      if (2 * on > pixels.size()) best_model = static_cast<int>(m);
    }
    if (best_model < 0) {  // no motion segmented it: its model is the candidate as seen, marked not movable
      ObjectModel model("o" + std::to_string(next_id_++), 0, settings_.model);
      for (int s = 0; s <= state; ++s) model.addStillState();
      std::vector<Eigen::Vector3f> points, normals;
      std::vector<Rgb8> colors;
      for (const size_t i : pixels) {
        points.push_back(view.cloud.points[i]);
        normals.push_back(view.normals[i]);
        if (!view.cloud.colors.empty()) colors.push_back(view.cloud.colors[i]);
      }
      model.insert(state, points, normals, colors);
      models_.push_back(std::move(model));
      best_model = static_cast<int>(models_.size()) - 1;
      report.new_model = true;
    }
  }
  if (best_model < 0) return;
  models_[static_cast<size_t>(best_model)].movable = false;
  report.model = models_[static_cast<size_t>(best_model)].id();
}

ModelRefinementResult SceneTracker::refineModel(const std::string& id, const ModelRefinementSettings& settings) {
  for (ObjectModel& model : models_) {
    if (model.id() != id) continue;
    std::vector<Image<std::uint8_t>> masks;
    if (settings.whole_views && model.size() > 0) {  // only the states views are taken in (empty: none)
      masks.resize(static_cast<size_t>(model.lastState() + 1));
      masks[static_cast<size_t>(model.firstState())] = surfaceMask(model, model.firstState(), settings.mask_depth_tolerance);
      for (const ModelTransition& t : model.transitions())
        masks[static_cast<size_t>(t.from_state + 1)] = surfaceMask(model, t.from_state + 1, settings.mask_depth_tolerance);
    }
    const Eigen::Vector3d up = plane_.status == PlaneFitStatus::kOk ? plane_.plane.normal : Eigen::Vector3d::Zero();
    ModelRefinementResult result = refineModelPoses(model, observations_, settings, masks.empty() ? nullptr : &masks, up);
    if (result.status == ModelRefinementStatus::kOk || result.status == ModelRefinementStatus::kDisconnected)
      model = rebuildModel(model, result.T_camera_obj_refined, observations_);
    return result;
  }
  throw std::out_of_range("SceneTracker::refineModel: no model " + id);
}

}  // namespace tactex::perception
