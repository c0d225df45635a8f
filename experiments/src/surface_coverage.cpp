#include <tactex/experiments/surface_coverage.hpp>

#include <tactex/solvers/correspondence.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

namespace tactex::experiments {

std::vector<Eigen::Vector3f> surfaceSamples(const TriangleMesh& mesh, const Isometry3& T_world_object, double spacing,
                                            bool skip_resting) {
  std::mt19937_64 rng(0);
  const auto exposed = [](const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n) {
    return !(n.z() < -0.9 * n.norm() && std::max({a.z(), b.z(), c.z()}) < 0.005);
  };
  std::vector<Eigen::Vector3f> out;
  for (const Vec3& p : sampleSurface(mesh, T_world_object, spacing, rng,
                                     skip_resting ? std::function<bool(const Vec3&, const Vec3&, const Vec3&, const Vec3&)>(exposed) : nullptr))
    out.push_back(p.cast<float>());
  return out;
}

SurfaceCoverage::SurfaceCoverage(const TriangleMesh& mesh, const Isometry3& T_world_object)
    : exposed_(surfaceSamples(mesh, T_world_object, kSpacing, true)) {}

double SurfaceCoverage::share(std::vector<Eigen::Vector3f> points_world) const {
  if (exposed_.empty()) return NAN;
  if (points_world.empty()) return 0.0;
  const solvers::NearestNeighborTarget near(std::move(points_world), {}, static_cast<float>(kDistance));
  size_t covered = 0;
  solvers::TargetPoint hit;
  for (const Eigen::Vector3f& p : exposed_) covered += near.find(p, static_cast<float>(kDistance), hit);
  return static_cast<double>(covered) / static_cast<double>(exposed_.size());
}

}  // namespace tactex::experiments
