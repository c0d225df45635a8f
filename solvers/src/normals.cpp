#include <tactex/solvers/normals.hpp>

#include "kd_tree.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace tactex::solvers {

std::vector<Eigen::Vector3f> estimateNormals(const std::vector<Eigen::Vector3f>& points, float radius,
                                             int max_neighbors, const Eigen::Vector3f& viewpoint) {
  if (!(radius > 0.0f) || !std::isfinite(radius))
    throw std::invalid_argument("estimateNormals: radius must be positive and finite");
  if (max_neighbors < 3) throw std::invalid_argument("estimateNormals: max_neighbors must be at least 3");
  if (!viewpoint.allFinite()) throw std::invalid_argument("estimateNormals: viewpoint must be finite");
  const Eigen::Vector3f nan = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::vector<Eigen::Vector3f> normals(points.size(), nan);
  const detail::KdTree tree(points);
  std::vector<detail::KdTree::Neighbor> neighbors;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    if (!p.allFinite()) continue;
    tree.nearestK(p, max_neighbors, radius * radius, neighbors);
    if (neighbors.size() < 3) continue;
    // Covariance about the neighbourhood's mean, relative to p for precision (double sums).
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sum_outer = Eigen::Matrix3d::Zero();
    for (const auto& n : neighbors) {
      const Eigen::Vector3d d = (points[static_cast<size_t>(n.index)] - p).cast<double>();
      sum += d;
      sum_outer += d * d.transpose();
    }
    const double count = static_cast<double>(neighbors.size());
    const Eigen::Vector3d mean = sum / count;
    const Eigen::Matrix3d covariance = sum_outer / count - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
    if (eigen.info() != Eigen::Success) continue;
    Eigen::Vector3f normal = eigen.eigenvectors().col(0).cast<float>().normalized();  // smallest eigenvalue
    if (normal.dot(viewpoint - p) < 0.0f) normal = -normal;
    normals[i] = normal;
  }
  return normals;
}

}  // namespace tactex::solvers
