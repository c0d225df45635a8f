#include "scripted_pushes.hpp"

#include <tactex/models/footprint.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace tactex {

std::string ScriptedPushSettings::validate() const {
  if (directions < 4) return "directions must be >= 4";
  if (!(distance_factor > 0.0 && min_distance > 0.0 && max_distance >= min_distance)) return "bad push distances";
  if (!(min_clearance >= 0.0 && height_fraction > 0.0 && height_fraction < 1.0)) return "bad clearance or height";
  return "";
}

namespace {

Polygon2 moved(const Polygon2& p, const Vec2& by) {
  Polygon2 out = p;
  for (Vec2& v : out) v += by;
  return out;
}

/// Where the ray from `from` along `dir` leaves the convex polygon (from is inside).
Vec2 exitPoint(const Polygon2& polygon, const Vec2& from, const Vec2& dir) {
  double best = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec2 a = polygon[i], b = polygon[(i + 1) % polygon.size()];
    const Vec2 e = b - a;
    const double den = dir.x() * e.y() - dir.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Vec2 w = a - from;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;  // along dir
    const double s = (w.x() * dir.y() - w.y() * dir.x()) / den;  // along the edge
    if (t > best && s >= -1e-9 && s <= 1.0 + 1e-9) best = t;
  }
  return from + best * dir;
}

}  // namespace

std::optional<PushAction> scriptedPush(const Scene& scene, const std::vector<Isometry3>& T_world_objects, size_t target,
                                       int k, const std::vector<Eigen::Vector2d>& previous,
                                       const ScriptedPushSettings& s, const std::vector<Eigen::Vector2d>& excluded) {
  const SceneObject& object = scene.objects.at(target);
  const Polygon2 foot = footprint(object.mesh, T_world_objects.at(target));
  Vec2 c = Vec2::Zero();
  for (const Vec2& v : foot) c += v;
  c /= static_cast<double>(foot.size());
  double top = 0.0;
  for (const Eigen::Vector3f& v : object.mesh.vertices) top = std::max(top, (T_world_objects[target] * v.cast<double>()).z());
  std::vector<Polygon2> others;
  for (size_t i = 0; i < scene.objects.size(); ++i)
    if (i != target) others.push_back(footprint(scene.objects[i].mesh, T_world_objects[i]));
  const Vec2 half = 0.5 * scene.table.size;
  auto edgeClearance = [&](const Polygon2& p) {
    double m = std::numeric_limits<double>::infinity();
    for (const Vec2& v : p) m = std::min({m, half.x() - std::abs(v.x()), half.y() - std::abs(v.y())});
    return m;
  };
  auto clearance = [&](const Polygon2& p) {
    double m = edgeClearance(p);
    for (const Polygon2& o : others) m = std::min(m, polygonDistance(p, o));
    return m;
  };

  std::optional<PushAction> best;
  double best_score = -std::numeric_limits<double>::infinity();
  for (int j = 0; j < s.directions; ++j) {
    const double angle = 2.0 * M_PI * j / s.directions;
    const Vec2 d(std::cos(angle), std::sin(angle)), perp(-d.y(), d.x());
    if (std::any_of(excluded.begin(), excluded.end(), [&](const Vec2& e) { return e.dot(d) > std::cos(M_PI / 180.0); }))
      continue;
    double lo = 0.0, hi = 0.0, side = 0.0;
    for (const Vec2& v : foot) {
      lo = std::min(lo, (v - c).dot(d));
      hi = std::max(hi, (v - c).dot(d));
      side = std::max(side, std::abs((v - c).dot(perp)));
    }
    // A slender object pushed across its thin side tips over: only push where it is deep enough.
    if (hi - lo < s.min_depth_per_height * top) continue;
    const double distance = std::clamp(s.distance_factor * (hi - lo), s.min_distance, s.max_distance);
    const Polygon2 there = moved(foot, distance * d);
    const double after = std::min(clearance(there), edgeClearance(there) - 0.25 * top);  // tall ones fall far
    // The gripper comes from behind: its fingers (finger_gap apart) must fit there too.
    const Vec2 behind = c + (lo - scene.robot.gripper.finger_radius - 0.02) * d;
    const Polygon2 gripper = {behind - 0.5 * scene.robot.gripper.finger_gap * perp - 0.01 * d,
                              behind + 0.5 * scene.robot.gripper.finger_gap * perp - 0.01 * d,
                              behind + 0.5 * scene.robot.gripper.finger_gap * perp + 0.01 * d,
                              behind - 0.5 * scene.robot.gripper.finger_gap * perp + 0.01 * d};
    const double room = clearance(gripper);
    if (after < s.min_clearance || room < 0.0) continue;
    double novelty = 1.0;  // 1 - the largest cosine to an earlier direction, in [0, 2]
    for (const Vec2& p : previous) novelty = std::min(novelty, 1.0 - p.dot(d));
    const double score = std::min(after, 0.08) + 0.05 * novelty;
    if (score <= best_score) continue;
    best_score = score;
    const double offset = ((k % 2) ? 1.0 : -1.0) * s.lateral_offset * side;
    PushAction a;
    a.type = PushAction::Type::kTranslate;
    a.direction = d;
    a.contact = exitPoint(foot, c + offset * perp, -d);
    a.distance = distance;
    a.height = std::clamp(s.height_fraction * top, 0.015, 0.05);
    a.target = object.id;
    best = a;
  }
  return best;
}

}  // namespace tactex
