#pragma once
// Model accuracy against a true mesh (exploration issue): samples of its surface, and completeness,
// the share of its surface, less the faces resting on the table, within 5 mm of a point set.

#include <tactex/models/mesh.hpp>
#include <tactex/models/pose.hpp>

#include <Eigen/Core>

#include <vector>

namespace tactex::experiments {

/// Samples of a posed mesh's surface about `spacing` (m) apart (seeded: deterministic); faces resting
/// on the table (facing down, within 5 mm of z = 0) are left out with `skip_resting`.
std::vector<Eigen::Vector3f> surfaceSamples(const TriangleMesh& mesh, const Isometry3& T_world_object, double spacing,
                                            bool skip_resting);

/// Completeness of point sets against one posed true mesh: the share of its exposed samples (2 mm
/// apart, the resting faces left out: a denominator no exploration can shrink) within kDistance of
/// the nearest point.
class SurfaceCoverage {
 public:
  static constexpr double kDistance = 0.005;  // m: a sample this close to a point is covered
  static constexpr double kSpacing = 0.002;   // m between samples

  SurfaceCoverage(const TriangleMesh& mesh, const Isometry3& T_world_object);
  /// Share of the samples covered by `points_world` (world frame); NaN without samples.
  double share(std::vector<Eigen::Vector3f> points_world) const;
  size_t samples() const { return exposed_.size(); }

 private:
  std::vector<Eigen::Vector3f> exposed_;
};

}  // namespace tactex::experiments
