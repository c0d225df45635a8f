// Push actions as gripper waypoints, and their checks against a scene (thesis Sec. 4.3).

#include <tactex/models/push_action.hpp>

#include <tactex/models/footprint.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace tactex {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = 1e-9;         // m: a station this close to the end is the end
constexpr double kMaxDistance = 1.0;  // m
constexpr double kMinRadius = 0.01;   // m
constexpr double kMaxHeight = 0.5;    // m

const std::pair<const char*, PushStatus> kStatusNames[] = {
    {"ok", PushStatus::kOk},           {"blocked", PushStatus::kBlocked},
    {"tipped", PushStatus::kTipped},   {"off_table", PushStatus::kOffTable},
    {"touched_static", PushStatus::kTouchedStatic}};
const std::pair<const char*, PushAction::Type> kTypeNames[] = {{"translate", PushAction::Type::kTranslate},
                                                               {"rotate", PushAction::Type::kRotate},
                                                               {"waypoints", PushAction::Type::kWaypoints}};

double wrapAngle(double a) { return std::remainder(a, 2 * kPi); }  // [-pi, pi]

/// 0, step, 2 step, ... below `length`, then `length` itself.
std::vector<double> stations(double length, double step) {
  std::vector<double> out;
  for (size_t k = 0; static_cast<double>(k) * step < length - kEps; ++k) out.push_back(static_cast<double>(k) * step);
  out.push_back(length);
  return out;
}

std::vector<GripperWaypoint> translatePath(const PushAction& a, double finger_radius, double step) {
  const double norm = a.direction.norm();
  if (!(norm > 0)) throw std::invalid_argument("gripperWaypoints: zero push direction");
  const Vec2 d = a.direction / norm;
  const Vec2 start = a.contact - finger_radius * d;
  const double yaw = std::atan2(d.y(), d.x());
  std::vector<GripperWaypoint> out;
  for (double s : stations(a.distance, step)) {
    const Vec2 p = start + s * d;
    out.push_back({p.x(), p.y(), yaw});
  }
  return out;
}

/// The arc starts finger_radius (of arc length) before the contact and ends `angle` past it.
std::vector<GripperWaypoint> rotatePath(const PushAction& a, double finger_radius, double step) {
  const Vec2 v = a.contact - a.center;
  const double r = v.norm();
  if (!(r > 0) || a.angle == 0) throw std::invalid_argument("gripperWaypoints: zero rotate radius or angle");
  const double sign = a.angle > 0 ? 1.0 : -1.0;
  const double phi_start = std::atan2(v.y(), v.x()) - sign * finger_radius / r;
  const double arc = (std::abs(a.angle) + finger_radius / r) * r;  // m
  std::vector<GripperWaypoint> out;
  for (double s : stations(arc, step)) {
    const double phi = phi_start + sign * s / r;
    const Vec2 tangent = sign * Vec2(-std::sin(phi), std::cos(phi));
    out.push_back({a.center.x() + r * std::cos(phi), a.center.y() + r * std::sin(phi),
                   std::atan2(tangent.y(), tangent.x())});
  }
  return out;
}

/// The given waypoints with evenly spaced points between them, at most `step` apart in xy.
std::vector<GripperWaypoint> densify(const std::vector<GripperWaypoint>& given, double step) {
  if (given.empty()) throw std::invalid_argument("gripperWaypoints: no waypoints");
  std::vector<GripperWaypoint> out{given.front()};
  for (size_t i = 1; i < given.size(); ++i) {
    const GripperWaypoint& a = given[i - 1];
    const GripperWaypoint& b = given[i];
    const double length = std::hypot(b.x - a.x, b.y - a.y);
    const int n = std::max(1, static_cast<int>(std::ceil(length / step - kEps)));
    const double turn = wrapAngle(b.yaw - a.yaw);
    for (int k = 1; k < n; ++k) {
      const double t = static_cast<double>(k) / n;
      out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), wrapAngle(a.yaw + t * turn)});
    }
    out.push_back(b);
  }
  return out;
}

bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }
bool finite(const GripperWaypoint& w) { return std::isfinite(w.x) && std::isfinite(w.y) && std::isfinite(w.yaw); }

std::string str(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

std::string point(const Vec2& p) {
  std::ostringstream s;
  s << "[" << p.x() << ", " << p.y() << "]";
  return s.str();
}

/// "" when p is on the table top, else "`what` [x, y] is off the table (W x H m centred at the origin)".
std::string onTable(const Vec2& p, const Scene& scene, const std::string& what) {
  const Vec2 half = scene.table.size / 2;
  if (pointInRectangle(p, -half, half)) return "";
  std::ostringstream s;
  s << what << " " << point(p) << " is off the table (" << scene.table.size.x() << " x " << scene.table.size.y()
    << " m centred at the origin)";
  return s.str();
}

}  // namespace

const char* toString(PushStatus status) {
  for (const auto& [name, value] : kStatusNames)
    if (value == status) return name;
  return "?";
}

std::optional<PushStatus> parsePushStatus(const std::string& name) {
  for (const auto& [option, value] : kStatusNames)
    if (name == option) return value;
  return std::nullopt;
}

const char* toString(PushAction::Type type) {
  for (const auto& [name, value] : kTypeNames)
    if (value == type) return name;
  return "?";
}

std::optional<PushAction::Type> parsePushType(const std::string& name) {
  for (const auto& [option, value] : kTypeNames)
    if (name == option) return value;
  return std::nullopt;
}

std::vector<GripperWaypoint> gripperWaypoints(const PushAction& action, double finger_radius, double step) {
  if (!(step > 0) || !std::isfinite(step)) throw std::invalid_argument("gripperWaypoints: step must be positive");
  if (!(finger_radius >= 0)) throw std::invalid_argument("gripperWaypoints: negative finger radius");
  switch (action.type) {
    case PushAction::Type::kTranslate: return translatePath(action, finger_radius, step);
    case PushAction::Type::kRotate: return rotatePath(action, finger_radius, step);
    case PushAction::Type::kWaypoints: break;
  }
  return densify(action.waypoints, step);
}

std::string checkAction(const PushAction& a, const Scene& scene) {
  using Type = PushAction::Type;
  const bool numbers_finite = finite(a.contact) && finite(a.direction) && finite(a.center) &&
                              std::isfinite(a.distance) && std::isfinite(a.angle) && std::isfinite(a.height) &&
                              std::all_of(a.waypoints.begin(), a.waypoints.end(),
                                          [](const GripperWaypoint& w) { return finite(w); });
  if (!numbers_finite) return "numbers must be finite";
  if (!a.target.empty() && !scene.find(a.target)) return "target '" + a.target + "' is not an object of the scene";
  if (!(a.height > 0 && a.height <= kMaxHeight))
    return "height must be in (0, 0.5] m (got " + str(a.height) + ")";
  switch (a.type) {
    case Type::kTranslate:
      if (std::string problem = onTable(a.contact, scene, "contact"); !problem.empty()) return problem;
      if (a.direction.norm() == 0) return "direction must not be zero length";
      if (!(a.distance > 0 && a.distance <= kMaxDistance))
        return "distance must be in (0, 1] m (got " + str(a.distance) + ")";
      return "";
    case Type::kRotate: {
      if (std::string problem = onTable(a.center, scene, "center"); !problem.empty()) return problem;
      if (std::string problem = onTable(a.contact, scene, "contact"); !problem.empty()) return problem;
      if (a.angle == 0 || std::abs(a.angle) > kPi + 1e-12)
        return "angle must be non-zero and within +-180 deg (got " + str(a.angle * 180 / kPi) + " deg)";
      const double r = (a.contact - a.center).norm();
      if (r < kMinRadius)
        return "contact must be at least 0.01 m from center (radius " + str(r) + " m)";
      return "";
    }
    case Type::kWaypoints:
      if (a.waypoints.size() < 2)
        return "needs at least 2 waypoints (got " + std::to_string(a.waypoints.size()) + ")";
      for (size_t i = 0; i < a.waypoints.size(); ++i) {
        const GripperWaypoint& w = a.waypoints[i];
        if (std::string problem = onTable({w.x, w.y}, scene, "waypoints[" + std::to_string(i) + "]");
            !problem.empty())
          return problem;
      }
      return "";
  }
  return "";
}

}  // namespace tactex
