#include <tactex/perception/candidates.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace tactex::perception {

std::string CandidateSettings::validate() const {
  if (!(min_height >= 0.0 && max_height > min_height)) return "need 0 <= min_height < max_height";
  if (!(neighbour_distance > 0.0)) return "neighbour_distance must be positive";
  if (min_points < 1) return "min_points must be >= 1";
  return "";
}

Isometry3 planeFrame(const Plane& plane) {
  const Vec3 z = plane.normal.normalized();
  const Vec3 helper = std::abs(z.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 x = (helper - helper.dot(z) * z).normalized();
  Isometry3 T = Isometry3::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = -plane.d * z;  // the foot of the origin: n . p + d = 0
  return T;
}

namespace {

/// True when p lies inside (or on) the counter-clockwise convex polygon.
bool insideConvex(const Polygon2& polygon, const Vec2& p) {
  if (polygon.size() < 3) return false;
  for (size_t k = 0; k < polygon.size(); ++k) {
    const Vec2 a = polygon[k], b = polygon[(k + 1) % polygon.size()];
    const Vec2 e = b - a, q = p - a;
    if (e.x() * q.y() - e.y() * q.x() < 0.0) return false;
  }
  return true;
}

}  // namespace

CandidateResult findCandidates(const OrganizedCloud& cloud, const Plane& plane, const CandidateSettings& settings,
                               const std::vector<std::uint8_t>* use, const std::vector<std::uint8_t>* inliers) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("CandidateSettings: " + problem);
  if ((use && use->size() != cloud.points.size()) || (inliers && inliers->size() != cloud.points.size()))
    throw std::invalid_argument("findCandidates: mask size differs");
  const auto t0 = std::chrono::steady_clock::now();
  CandidateResult result;
  result.T_cloud_plane = planeFrame(plane);
  const size_t n = cloud.points.size();
  result.labels.assign(n, -1);

  const Isometry3 T_plane_cloud = result.T_cloud_plane.inverse();
  const bool clip = settings.within_support && inliers != nullptr;
  if (clip) {  // the support's outline from every 4th inlier pixel in u and v is plenty for a hull
    std::vector<Vec2> support;
    for (int v = 0; v < cloud.height; v += 4)
      for (int u = 0; u < cloud.width; u += 4) {
        const size_t i = static_cast<size_t>(v) * cloud.width + u;
        // The inliers may be another view's (the scene tracker's first one): where this cloud has no
        // point, there is nothing to outline (a NaN would make the hull, and every candidate, void).
        if ((*inliers)[i] && cloud.points[i].allFinite())
          support.push_back((T_plane_cloud * cloud.points[i].cast<double>()).head<2>());
      }
    result.support = convexHull(std::move(support));
  }

  // Points standing on the plane: above min_height, below max_height (the normal points to the camera,
  // so "above" is the camera's side).
  std::vector<std::uint8_t> above(n, 0);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite() || (use && !(*use)[i])) continue;
    const double h = plane.signedDistance(p.cast<double>());
    above[i] = h > settings.min_height && h < settings.max_height;
  }

  // Connected components over 4-neighbours that are close in 3D (a depth jump separates objects).
  const float max_gap2 = static_cast<float>(settings.neighbour_distance * settings.neighbour_distance);
  std::vector<int> component(n, -1);
  std::vector<std::vector<size_t>> clusters;
  std::vector<size_t> stack;
  for (size_t seed = 0; seed < n; ++seed) {
    if (!above[seed] || component[seed] >= 0) continue;
    const int id = static_cast<int>(clusters.size());
    clusters.emplace_back();
    component[seed] = id;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const size_t i = stack.back();
      stack.pop_back();
      clusters.back().push_back(i);
      const int u = static_cast<int>(i % static_cast<size_t>(cloud.width)), v = static_cast<int>(i / static_cast<size_t>(cloud.width));
      const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int un = u + du[k], vn = v + dv[k];
        if (un < 0 || vn < 0 || un >= cloud.width || vn >= cloud.height) continue;
        const size_t j = static_cast<size_t>(vn) * cloud.width + un;
        if (!above[j] || component[j] >= 0 || (cloud.points[j] - cloud.points[i]).squaredNorm() > max_gap2) continue;
        component[j] = id;
        stack.push_back(j);
      }
    }
  }

  // Keep clusters big enough and, with within_support, standing over the support: the centroid's
  // foot inside the hull of the plane's inliers (a wall behind a table stands beyond it).
  auto overSupport = [&](const std::vector<size_t>& c) {
    if (!clip) return true;
    Vec3 mean = Vec3::Zero();
    for (size_t i : c) mean += cloud.points[i].cast<double>();
    return insideConvex(result.support, (T_plane_cloud * (mean / static_cast<double>(c.size()))).head<2>());
  };
  std::vector<std::vector<size_t>*> kept;
  for (auto& c : clusters)
    if (static_cast<int>(c.size()) >= settings.min_points && overSupport(c)) kept.push_back(&c);
  std::stable_sort(kept.begin(), kept.end(), [](const auto* a, const auto* b) { return a->size() > b->size(); });

  for (size_t k = 0; k < kept.size(); ++k) {
    Candidate c;
    c.id = "c" + std::to_string(k);
    c.pixels = *kept[k];
    std::vector<Vec2> projected;
    for (size_t i : c.pixels) {
      const Vec3 p = cloud.points[i].cast<double>();
      c.centroid += p;
      c.height = std::max(c.height, plane.signedDistance(p));
      projected.push_back((T_plane_cloud * p).head<2>());
      result.labels[i] = static_cast<int>(k);
    }
    c.centroid /= static_cast<double>(c.pixels.size());
    c.footprint = convexHull(std::move(projected));
    result.candidates.push_back(std::move(c));
  }
  result.status = result.candidates.empty() ? CandidateStatus::kNoCandidates : CandidateStatus::kOk;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

void markReachable(CandidateResult& result, const Isometry3& T_world_cloud, const RobotSpec& robot) {
  for (Candidate& c : result.candidates) {
    const Vec3 p = T_world_cloud * c.centroid;
    const double r = std::hypot(p.x() - robot.base.x(), p.y() - robot.base.y());
    c.reachable = r >= robot.reach_min && r <= robot.reach_max;
  }
}

}  // namespace tactex::perception
