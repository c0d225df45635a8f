#include <tactex/perception/initial_push.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tactex::perception {

std::string RegionSettings::validate() const {
  if (!(eps_deg > 0.0 && eps_deg < 90.0)) return "eps_deg must be in (0, 90)";
  if (normal_radius < 1) return "normal_radius must be >= 1";
  if (min_points < 1) return "min_points must be >= 1";
  return "";
}

std::string InitialPushSettings::validate() const {
  if (const std::string r = regions.validate(); !r.empty()) return "regions: " + r;
  if (!(max_parallel_deg > 0.0 && max_parallel_deg < 90.0)) return "max_parallel_deg must be in (0, 90)";
  if (!(distance > 0.0)) return "distance must be positive";
  if (!(min_height >= 0.0)) return "min_height must be >= 0";
  if (!(height_fraction > 0.0 && height_fraction <= 1.0)) return "height_fraction must be in (0, 1]";
  if (!(tip_fraction > 0.0)) return "tip_fraction must be positive";
  return "";
}

const char* toString(InitialPushStatus status) {
  switch (status) {
    case InitialPushStatus::kOk: return "ok";
    case InitialPushStatus::kNoReachableCandidate: return "no_reachable_candidate";
    case InitialPushStatus::kNoSideFace: return "no_side_face";
  }
  return "?";
}

std::vector<Eigen::Vector3f> organizedNormals(const OrganizedCloud& cloud, int radius) {
  if (radius < 1) throw std::invalid_argument("organizedNormals: radius must be >= 1");
  const Eigen::Vector3f nan = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::vector<Eigen::Vector3f> normals(cloud.points.size(), nan);
  for (int v = radius; v + radius < cloud.height; ++v)
    for (int u = radius; u + radius < cloud.width; ++u) {
      const Eigen::Vector3f& p = cloud.at(u, v);
      const Eigen::Vector3f &l = cloud.at(u - radius, v), &r = cloud.at(u + radius, v);
      const Eigen::Vector3f &t = cloud.at(u, v - radius), &b = cloud.at(u, v + radius);
      if (!(p.allFinite() && l.allFinite() && r.allFinite() && t.allFinite() && b.allFinite())) continue;
      Eigen::Vector3f n = (r - l).cross(b - t);
      const float len = n.norm();
      if (len < 1e-12f) continue;
      n /= len;
      if (n.dot(p) > 0.0f) n = -n;  // towards the camera at the origin
      normals[static_cast<size_t>(v) * cloud.width + u] = n;
    }
  return normals;
}

std::vector<Region> growRegions(const OrganizedCloud& cloud, const std::vector<Eigen::Vector3f>& normals,
                                const std::vector<std::uint8_t>& allowed, const RegionSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("RegionSettings: " + problem);
  if (normals.size() != cloud.points.size() || allowed.size() != cloud.points.size())
    throw std::invalid_argument("growRegions: sizes differ");
  const float cos_eps = static_cast<float>(std::cos(settings.eps_deg * M_PI / 180.0));
  const size_t n = cloud.points.size();
  auto usable = [&](size_t i) { return allowed[i] && normals[i].allFinite(); };
  auto neighbours = [&](size_t i, size_t out[4]) {
    const int u = static_cast<int>(i % static_cast<size_t>(cloud.width)), v = static_cast<int>(i / static_cast<size_t>(cloud.width));
    int k = 0;
    if (u + 1 < cloud.width) out[k++] = i + 1;
    if (u > 0) out[k++] = i - 1;
    if (v + 1 < cloud.height) out[k++] = i + static_cast<size_t>(cloud.width);
    if (v > 0) out[k++] = i - static_cast<size_t>(cloud.width);
    return k;
  };

  std::vector<int> region_of(n, -1);
  std::vector<Region> regions;
  std::vector<size_t> stack;
  for (size_t seed = 0; seed < n; ++seed) {  // step 2: every not yet assigned point seeds a region
    if (!usable(seed) || region_of[seed] >= 0) continue;
    // Steps 3-4, Eq. (4.13): mu, the mean normal of the seed's neighbourhood (the seed included).
    size_t nb[4];
    int count = neighbours(seed, nb);
    Eigen::Vector3f mu = normals[seed];
    for (int k = 0; k < count; ++k)
      if (usable(nb[k])) mu += normals[nb[k]];
    mu.normalize();
    const int id = static_cast<int>(regions.size());
    regions.emplace_back();
    region_of[seed] = id;
    stack.assign(1, seed);
    while (!stack.empty()) {  // step 5: grow while neighbours' normals stay within eps of mu (Eq. 4.14)
      const size_t i = stack.back();
      stack.pop_back();
      regions.back().pixels.push_back(i);
      count = neighbours(i, nb);
      for (int k = 0; k < count; ++k) {
        const size_t j = nb[k];
        if (!usable(j) || region_of[j] >= 0 || mu.dot(normals[j]) < cos_eps) continue;
        region_of[j] = id;
        stack.push_back(j);
      }
    }
  }

  std::vector<Region> kept;
  for (Region& r : regions) {
    if (static_cast<int>(r.pixels.size()) < settings.min_points) continue;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero(), centre = Eigen::Vector3d::Zero();
    for (size_t i : r.pixels) {
      normal += normals[i].cast<double>();
      centre += cloud.points[i].cast<double>();
    }
    r.normal = normal.normalized();
    r.centre = centre / static_cast<double>(r.pixels.size());
    kept.push_back(std::move(r));
  }
  std::stable_sort(kept.begin(), kept.end(), [](const Region& a, const Region& b) { return a.pixels.size() > b.pixels.size(); });
  return kept;
}

namespace {

/// height_fraction of the candidate's height, no higher than tip_fraction of half its depth along
/// `along` (a unit vector in the plane), no lower than min_height.
double pushHeight(const OrganizedCloud& cloud, const Candidate& c, const Eigen::Vector3d& along,
                  const InitialPushSettings& settings) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const size_t i : c.pixels) {
    const double t = cloud.points[i].cast<double>().dot(along);
    lo = std::min(lo, t), hi = std::max(hi, t);
  }
  double h = settings.height_fraction * c.height;
  if (hi > lo) h = std::min(h, settings.tip_fraction * 0.5 * (hi - lo));
  return std::max(h, settings.min_height);
}

}  // namespace

InitialPushResult initialPush(const OrganizedCloud& cloud, const Plane& plane, const CandidateResult& candidates,
                              const Isometry3& T_world_cloud, const InitialPushSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("InitialPushSettings: " + problem);
  InitialPushResult result;
  std::vector<std::uint8_t> allowed(cloud.points.size(), 0);
  bool any = false;
  for (const Candidate& c : candidates.candidates) {
    if (!c.reachable) continue;
    any = true;
    for (size_t i : c.pixels) allowed[i] = 1;
  }
  if (!any) return result;  // kNoReachableCandidate

  const std::vector<Region> regions =
      growRegions(cloud, organizedNormals(cloud, settings.regions.normal_radius), allowed, settings.regions);
  result.regions_considered = regions.size();
  const double cos_parallel = std::cos(settings.max_parallel_deg * M_PI / 180.0);
  // Thesis Sec. 4.2: the largest region, neglecting those whose normal is parallel to the plane's.
  const auto side = std::find_if(regions.begin(), regions.end(), [&](const Region& r) {
    return std::abs(r.normal.dot(plane.normal)) < cos_parallel;
  });
  if (side == regions.end()) {
    if (settings.without_face == InitialPushSettings::WithoutFace::kNone) {
      result.status = InitialPushStatus::kNoSideFace;
      return result;
    }
    // No planar side (a stone, a heap): push the largest reachable candidate where the camera sees
    // it, at its near side, away from the camera across the plane.
    const Candidate* target = nullptr;
    for (const Candidate& c : candidates.candidates)
      if (c.reachable && (!target || c.pixels.size() > target->pixels.size())) target = &c;
    Eigen::Vector3d along = target->centroid - target->centroid.dot(plane.normal) * plane.normal;  // camera at the origin
    if (!(along.norm() > 1e-9)) along = plane.normal.unitOrthogonal();
    along.normalize();
    double nearest = 0.0;
    for (const size_t i : target->pixels)
      nearest = std::min(nearest, (cloud.points[i].cast<double>() - target->centroid).dot(along));
    const Eigen::Vector3d contact = target->centroid + nearest * along;
    PushAction& a = result.action;
    a.type = PushAction::Type::kTranslate;
    a.contact = (T_world_cloud * contact).head<2>();
    a.direction = (T_world_cloud.linear() * along).head<2>().normalized();
    a.distance = settings.distance;
    a.height = pushHeight(cloud, *target, along, settings);
    result.candidate = target->id;
    result.without_face = true;
    result.status = InitialPushStatus::kOk;
    return result;
  }
  result.face = *side;
  const int label = candidates.labels[side->pixels.front()];
  result.candidate = label >= 0 ? candidates.candidates[static_cast<size_t>(label)].id : "";

  // Push the face's centre against its normal, projected on the plane.
  const Eigen::Vector3d along = -(side->normal - side->normal.dot(plane.normal) * plane.normal).normalized();
  const Eigen::Vector3d contact_world = T_world_cloud * side->centre;
  const Eigen::Vector3d direction_world = T_world_cloud.linear() * along;
  PushAction& a = result.action;
  a.type = PushAction::Type::kTranslate;
  a.contact = contact_world.head<2>();
  a.direction = direction_world.head<2>().normalized();
  a.distance = settings.distance;
  if (label >= 0) {
    a.height = pushHeight(cloud, candidates.candidates[static_cast<size_t>(label)], along, settings);
  } else {
    a.height = std::max(settings.height_fraction * plane.signedDistance(side->centre) * 2.0, settings.min_height);
  }
  result.status = InitialPushStatus::kOk;
  return result;
}

}  // namespace tactex::perception
