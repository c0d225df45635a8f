#pragma once
// Surface normals of unorganized clouds (for point-to-plane ICP on real scans such as the bunny) and
// voxel-grid downsampling.

#include <Eigen/Core>
#include <vector>

namespace tactex::solvers {

/// Normal of each point from the PCA of its neighbours within `radius` (m), at most `max_neighbors`
/// nearest of them: the eigenvector of the smallest eigenvalue of their covariance, turned towards
/// `viewpoint`. NaN where fewer than 3 neighbours (the point included) are found.
std::vector<Eigen::Vector3f> estimateNormals(const std::vector<Eigen::Vector3f>& points, float radius,
                                             int max_neighbors = 30,
                                             const Eigen::Vector3f& viewpoint = Eigen::Vector3f::Zero());

/// One point per occupied voxel of edge `voxel` (m): the centroid of its points; non-finite points
/// dropped; output in order of first occurrence (deterministic). Throws std::invalid_argument when
/// voxel is not positive (or a coordinate is beyond 4e18 voxels).
std::vector<Eigen::Vector3f> voxelDownsample(const std::vector<Eigen::Vector3f>& points, float voxel);

}  // namespace tactex::solvers
