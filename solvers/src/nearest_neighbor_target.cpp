#include <tactex/solvers/correspondence.hpp>

#include "kd_tree.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace tactex::solvers {

struct NearestNeighborTarget::Index {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  float max_radius;
  detail::KdTree tree;

  Index(std::vector<Eigen::Vector3f> p, std::vector<Eigen::Vector3f> n, float r)
      : points(std::move(p)), normals(std::move(n)), max_radius(r), tree(points) {}
};

NearestNeighborTarget::NearestNeighborTarget(std::vector<Eigen::Vector3f> points,
                                             std::vector<Eigen::Vector3f> normals, float max_radius) {
  if (!normals.empty() && normals.size() != points.size())
    throw std::invalid_argument("NearestNeighborTarget: " + std::to_string(normals.size()) + " normals for " +
                                std::to_string(points.size()) + " points");
  if (!(max_radius > 0.0f) || !std::isfinite(max_radius))
    throw std::invalid_argument("NearestNeighborTarget: max_radius must be positive and finite");
  index_ = std::make_unique<Index>(std::move(points), std::move(normals), max_radius);
}

NearestNeighborTarget::~NearestNeighborTarget() = default;

namespace {

void checkDistance(float max_distance, float max_radius) {
  if (!(max_distance >= 0.0f) || max_distance > max_radius)
    throw std::invalid_argument("NearestNeighborTarget::find: max_distance " + std::to_string(max_distance) +
                                " outside [0, max_radius " + std::to_string(max_radius) + "]");
}

}  // namespace

bool NearestNeighborTarget::find(const Eigen::Vector3f& query, float max_distance, TargetPoint& out) const {
  return findNear(query, max_distance, -1, 0.0f, out);
}

bool NearestNeighborTarget::findNear(const Eigen::Vector3f& query, float max_distance, std::int32_t hint,
                                     float stable_cap, TargetPoint& out) const {
  const Index& index = *index_;
  checkDistance(max_distance, index.max_radius);
  float squared = 0.0f;
  float stable = 0.0f;
  const int i = stable_cap > 0.0f
                    ? index.tree.nearestStable(query, max_distance * max_distance, hint, stable_cap, squared, stable)
                    : index.tree.nearest(query, max_distance * max_distance, squared, hint);
  if (i < 0) return false;
  const auto slot = static_cast<size_t>(i);
  out.point = index.points[slot];
  out.normal = index.normals.empty() ? Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN())
                                     : index.normals[slot];
  out.squared_distance = squared;
  out.index = i;
  out.stable_distance = stable;
  return true;
}

bool NearestNeighborTarget::hasNormals() const { return !index_->normals.empty(); }

size_t NearestNeighborTarget::size() const { return index_->tree.size(); }

}  // namespace tactex::solvers
