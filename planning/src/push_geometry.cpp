// Push geometry (thesis Sec. 4.3; see push_geometry.hpp).

#include <tactex/planning/push_geometry.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace tactex::planning {

std::string PushGeometrySettings::validate() const {
  if (!(finger_radius >= 0.0 && finger_gap > 0.0)) return "finger_radius must be >= 0 and finger_gap > 0";
  if (!(max_slide >= 0.0 && touch_tolerance >= 0.0 && end_margin >= 0.0 && hull_simplify >= 0.0 && descent_clearance >= 0.0 &&
        touch_overlap >= 0.0))
    return "max_slide, touch_tolerance, end_margin, hull_simplify, descent_clearance and touch_overlap must be >= 0";
  if (!(touch_overlap < finger_radius || finger_radius == 0.0)) return "touch_overlap must be below finger_radius";
  if (!(min_translation >= 0.0 && min_rotation_deg >= 0.0)) return "min_translation and min_rotation_deg must be >= 0";
  if (!(height > 0.0)) return "height must be positive";
  if (support != Support::kRim && support != Support::kArea) return "unknown support";
  return "";
}

namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Parameters t along the line p + t d where it crosses the polygon's border.
std::vector<double> crossings(const std::vector<Vec2>& polygon, const Vec2& p, const Vec2& d) {
  std::vector<double> out;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec2 a = polygon[i], b = polygon[(i + 1) % polygon.size()];
    const Vec2 e = b - a;
    const double den = cross(d, e);
    if (std::abs(den) < 1e-15) continue;
    const double t = cross(a - p, e) / den;   // along d
    const double s = cross(a - p, d) / den;   // along the edge
    if (s >= 0.0 && s < 1.0) out.push_back(t);
  }
  return out;
}

/// The polygon's outline sampled every millimetre.
std::vector<Vec2> outline(const std::vector<Vec2>& polygon) {
  std::vector<Vec2> out;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec2 a = polygon[i], b = polygon[(i + 1) % polygon.size()];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.001)));
    for (int k = 0; k < n; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  return out;
}

/// Where a finger (a disc of radius r; r = 0: a point) whose centre moves along d on the line
/// through q first touches the outline: the smallest centre parameter t at which some outline
/// point lies on the disc, or nothing when the disc's sweep misses the outline. Only outline points
/// at least `overlap` inside the disc's sides count: a sweep that grazes the outline by less is a
/// miss.
std::optional<double> firstTouch(const std::vector<Vec2>& samples, const Vec2& q, const Vec2& d, double r,
                                 double overlap = 0.0) {
  const Vec2 across(-d.y(), d.x());
  const double reach = std::max(r - overlap, 0.0006);  // a point finger still meets the 1 mm samples
  std::optional<double> best;
  for (const Vec2& p : samples) {
    const double lateral = (p - q).dot(across);
    if (std::abs(lateral) > reach) continue;
    const double t = (p - q).dot(d) - std::sqrt(std::max(0.0, r * r - lateral * lateral));
    if (!best || t < *best) best = t;
  }
  return best;
}

/// Mean distance of the polygon's area from `centre` (sampled on a 2 mm grid): the friction radius of
/// a uniformly pressing support.
double areaRadius(const std::vector<Vec2>& polygon, const Vec2& centre) {
  Vec2 lo = polygon.front(), hi = lo;
  for (const Vec2& p : polygon) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  double sum = 0.0;
  long n = 0;
  for (double x = lo.x() + 0.001; x < hi.x(); x += 0.002)
    for (double y = lo.y() + 0.001; y < hi.y(); y += 0.002)
      if (pointInPolygon(polygon, {x, y})) {
        sum += (Vec2(x, y) - centre).norm();
        ++n;
      }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

/// Mean distance of the polygon's outline from `centre`: the friction radius of a support pressing
/// along the rim.
double rimRadius(const std::vector<Vec2>& polygon, const Vec2& centre) {
  double sum = 0.0, length = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec2 a = polygon[i], b = polygon[(i + 1) % polygon.size()];
    const double l = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(l / 0.002)));
    for (int k = 0; k < n; ++k) sum += (a + (b - a) * ((k + 0.5) / n) - centre).norm() * (l / n);
    length += l;
  }
  return length > 0.0 ? sum / length : 0.0;
}

void check(const Footprint& footprint, const PushGeometrySettings& settings) {
  if (const std::string p = settings.validate(); !p.empty()) throw std::invalid_argument("PushGeometrySettings: " + p);
  if (footprint.status != FootprintStatus::kOk) throw std::invalid_argument("push geometry: the footprint is not ok");
}

}  // namespace

TranslationalPush translationalPush(const Footprint& footprint, const Vec2& displacement,
                                    const PushGeometrySettings& settings, double one_finger_side) {
  check(footprint, settings);
  TranslationalPush out;
  const double distance = displacement.norm();
  if (!(distance >= settings.min_translation)) {
    out.why = "the planned translation is shorter than min_translation";
    return out;
  }
  const Vec2 d = displacement / distance;
  const Vec2 across(-d.y(), d.x());
  const std::vector<Vec2> hull = simplifyPolygon(footprint.hull, settings.hull_simplify);
  const Vec2& c = footprint.centre;
  // Step 3: the ray from the centre against the push; the farthest crossing (concave shapes may
  // cross it several times, the inner ones are hard to reach).
  double farthest = -1.0;
  for (const double t : crossings(hull, c, -d)) farthest = std::max(farthest, t);
  if (!(farthest > 0.0)) {
    out.why = "the ray from the centre against the push does not leave the hull";
    return out;
  }
  out.ray_point = c - farthest * d;
  // Step 4: slide across the push (bounded) to where both fingers touch at once; the nearest such
  // offset wins, none keeps the ray point. Offsets are tried every millimetre, outwards from 0.
  // The fingers are discs (finger_radius) whose centres sit w either side of the gripper's midpoint.
  const double w = 0.5 * settings.finger_gap + settings.finger_radius;
  const std::vector<Vec2> samples = outline(hull);
  const auto fingers = [&](double u, std::optional<double>& left, std::optional<double>& right) {
    const Vec2 mid = c + u * across;
    left = firstTouch(samples, mid + w * across, d, settings.finger_radius, settings.touch_overlap);
    right = firstTouch(samples, mid - w * across, d, settings.finger_radius, settings.touch_overlap);
  };
  double chosen = 0.0;
  bool both = false;
  const int steps = static_cast<int>(std::floor(settings.max_slide / 0.001 + 1e-9));
  for (int k = 0; k <= steps && !both; ++k)
    for (const double sign : {1.0, -1.0}) {
      if (k == 0 && sign < 0.0) continue;
      const double u = sign * 0.001 * k;
      std::optional<double> left, right;
      fingers(u, left, right);
      if (left && right && std::abs(*left - *right) <= settings.touch_tolerance) {
        chosen = u;
        both = true;
        break;
      }
    }
  std::optional<double> left, right;
  fingers(chosen, left, right);
  // Neither finger meets the hull: the footprint is narrower across the push than the opening
  // between the fingers, and the gripper would pass it by. Then one finger pushes the push point
  // itself (step 3: the force acts towards the centre), the gripper offset so that finger's
  // centre runs along the ray; `one_finger_side` says which finger (+1: the right one).
  bool one_finger = false;
  if (!both && !left && !right && settings.one_finger_when_narrow) {
    const double side = one_finger_side >= 0.0 ? 1.0 : -1.0;
    std::optional<double> l, r;
    fingers(side * w, l, r);
    const std::optional<double>& on_ray = side > 0.0 ? r : l;
    const std::optional<double>& outside = side > 0.0 ? l : r;
    if (on_ray && (!outside || *outside > *on_ray + settings.touch_tolerance)) {
      chosen = side * w;
      left = l;
      right = r;
      one_finger = true;
    }
  }
  const Vec2 mid = c + chosen * across;
  // The gripper's midpoint when its first finger touches (parameters behind the centre are
  // negative: the fingers come from behind); the action's contact is a finger radius ahead of it
  // (gripperWaypoints sets the gripper back by that). If neither finger meets the hull, the ray's point.
  const double inf = std::numeric_limits<double>::infinity();
  const double r = settings.finger_radius;
  const double first = (left || right) ? std::min(left.value_or(inf), right.value_or(inf)) : -farthest - r;
  out.finger_contacts = {mid + w * across + (left.value_or(first) + r) * d, mid - w * across + (right.value_or(first) + r) * d};
  out.slide = chosen;
  out.both_fingers = both;
  out.one_finger = one_finger;
  out.action.type = PushAction::Type::kTranslate;
  out.action.contact = mid + (first + r) * d;
  out.action.direction = d;
  out.action.distance = distance;
  out.action.height = settings.height;
  out.ok = true;
  return out;
}

RotationalPush rotationalPush(const Footprint& footprint, double angle, const PushGeometrySettings& settings) {
  check(footprint, settings);
  RotationalPush out;
  if (footprint.near_circular) {
    out.why = "the footprint is near-circular: a push cannot turn it (thesis Sec. 5.2.3)";
    return out;
  }
  if (!(std::abs(angle) * 180.0 / M_PI >= settings.min_rotation_deg)) {
    out.why = "the planned turn is smaller than min_rotation_deg";
    return out;
  }
  const std::vector<Vec2> hull = simplifyPolygon(footprint.hull, settings.hull_simplify);
  const Vec2& c = footprint.centre;
  const double sign = angle > 0.0 ? 1.0 : -1.0;
  // Both fingers on the contact's face where a face is long enough (their span plus a radius
  // from its ends), else one finger (the other held out along the face's normal).
  const double two_fingers = std::max(settings.end_margin, 0.5 * settings.finger_gap + 2.0 * settings.finger_radius);
  const double one_finger = std::max(settings.end_margin, 2.0 * settings.finger_radius);
  double best = std::numeric_limits<double>::infinity();
  Vec2 best_normal = Vec2::Zero();
  for (const double margin : {two_fingers, one_finger}) {
    double best_radius = 0.0;
    for (size_t i = 0; i < hull.size(); ++i) {
      const Vec2 a = hull[i], b = hull[(i + 1) % hull.size()];
      const double length = (b - a).norm();
      if (!(length > 2.0 * margin)) continue;  // too short to keep off its ends
      const Vec2 e = (b - a) / length;
      const Vec2 normal(e.y(), -e.x());  // outward (counter-clockwise hull)
      for (double s = margin; s <= length - margin + 1e-12; s += 0.002) {
        const Vec2 p = a + s * e;
        const Vec2 radial = p - c;
        const double r = radial.norm();
        if (!(r > 1e-3)) continue;
        // Step 4: the push direction is the arc's tangent, perpendicular to (c - s); the contact is
        // where the hull's normal is most opposed to it (the largest angle between them).
        const Vec2 tangent = sign * Vec2(-radial.y(), radial.x()) / r;
        const double dot = normal.dot(tangent);
        if (dot < best - 1e-9 || (std::abs(dot - best) <= 1e-9 && r > best_radius)) {
          best = dot;
          best_radius = r;
          out.action.contact = p;
          out.end_distance = std::min(s, length - s);
          best_normal = normal;
        }
      }
    }
    out.both_fingers = margin == two_fingers;
    if (std::isfinite(best) && best < 0.0) break;  // two fingers where they find a contact
    best = std::numeric_limits<double>::infinity();
  }
  if (!std::isfinite(best)) {
    out.why = "no contact faces against the turn away from the hull's corners";
    return out;
  }
  out.normal_dot = best;
  out.action.type = PushAction::Type::kWaypoints;
  out.action.center = c;
  out.action.angle = angle;
  out.action.height = settings.height;
  // The centre the arc turns about: the geometric centre, or the quasi-static centre of rotation
  // q = c - (rho^2 / d) u, u the unit vector from the centre to its foot on the line of force.
  const Vec2 force = -best_normal;
  const Vec2 foot = out.action.contact + (c - out.action.contact).dot(force) * force;
  out.lever = (foot - c).norm();
  out.friction_radius = settings.support == PushGeometrySettings::Support::kRim ? rimRadius(hull, c) : areaRadius(hull, c);
  out.rotation_centre = c;
  if (settings.quasi_static_rotation && out.lever > 1e-3)
    out.rotation_centre = c - (out.friction_radius * out.friction_radius / out.lever) * (foot - c) / out.lever;
  // The gripper a finger radius off the face, facing it (both fingers on the face) or turned a
  // quarter so its fingers line up along the normal (one finger on the face, the other outside);
  // carried about that centre.
  const Vec2 q = out.rotation_centre;
  const double w = 0.5 * settings.finger_gap + settings.finger_radius;
  const Vec2 finger = out.action.contact + settings.finger_radius * best_normal;
  const Vec2 start = out.both_fingers ? finger : Vec2(finger + w * best_normal);
  const double yaw0 = out.both_fingers ? std::atan2(force.y(), force.x())
                                       : std::atan2(best_normal.y(), best_normal.x()) - 0.5 * M_PI;
  // One finger comes down beside the face (the arm's set-back runs along the face, not off it):
  // descent_clearance further out, then straight in to the face before the arc. Footprints lie up
  // to a few millimetres inside the true outline, and a finger placed a bare radius off the face
  // lands on the object's edge.
  if (!out.both_fingers && settings.descent_clearance > 0.0) {
    const Vec2 p = start + settings.descent_clearance * best_normal;
    out.action.waypoints.push_back({p.x(), p.y(), std::remainder(yaw0, 2.0 * M_PI)});
  }
  const int steps = std::max(2, static_cast<int>(std::ceil(std::abs(angle) / (2.0 * M_PI / 180.0))));
  for (int k = 0; k <= steps; ++k) {
    const double phi = angle * static_cast<double>(k) / steps;
    const Vec2 p = q + Eigen::Rotation2Dd(phi) * (start - q);
    out.action.waypoints.push_back({p.x(), p.y(), std::remainder(yaw0 + phi, 2.0 * M_PI)});
  }
  out.ok = true;
  return out;
}

double gripperClearance(const PushAction& action, const PushGeometrySettings& settings, const SceneCollision& collision) {
  const double w = 0.5 * settings.finger_gap + settings.finger_radius;
  const double half = std::max(settings.finger_radius, 1e-3);
  double smallest = std::numeric_limits<double>::infinity();
  for (const GripperWaypoint& g : gripperWaypoints(action, settings.finger_radius, 0.005)) {
    const Vec2 across(-std::sin(g.yaw), std::cos(g.yaw));
    for (const double side : {1.0, -1.0}) {
      const Vec2 f = Vec2(g.x, g.y) + side * w * across;
      const std::vector<Vec2> square = {f + Vec2(-half, -half), f + Vec2(half, -half), f + Vec2(half, half), f + Vec2(-half, half)};
      smallest = std::min(smallest, collision.polygonDistance(square));
    }
  }
  return smallest;
}

BoundedTurn boundedRotationalPush(const Footprint& footprint, double angle, const PushGeometrySettings& settings,
                                  double max_shift, double shift_slack, const SceneCollision& collision) {
  if (!(max_shift > 0.0) || !(shift_slack >= 1.0))
    throw std::invalid_argument("boundedRotationalPush: need max_shift > 0 and shift_slack >= 1");
  const Vec2 c = footprint.centre;
  const auto turn = [&](double a) {
    BoundedTurn t;
    t.push = rotationalPush(footprint, a, settings);
    const double lever = (t.push.rotation_centre - c).norm();
    if (t.push.ok && 2.0 * lever * std::abs(std::sin(0.5 * a)) > max_shift) {
      a = std::copysign(2.0 * std::asin(std::min(1.0, max_shift / (2.0 * lever))), a);
      t.push = rotationalPush(footprint, a, settings);
    }
    t.angle = a;
    const Vec2 q = t.push.rotation_centre;
    t.shift = (q + Eigen::Rotation2Dd(a) * (c - q)) - c;
    return t;
  };
  const auto staysInReach = [&](const BoundedTurn& t) {
    const Vec2 end = c + shift_slack * t.shift;
    return collision.inReach({end.x(), end.y(), 0.0});
  };
  BoundedTurn asked = turn(angle);
  if (!asked.push.ok || staysInReach(asked)) return asked;
  BoundedTurn other = turn(-angle);
  if (other.push.ok && staysInReach(other)) return other;
  asked.push.ok = false;
  asked.push.why = "either turn would take it out of the robot's reach";
  return asked;
}

}  // namespace tactex::planning
