#include <tactex/perception/support_columns.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <unordered_map>

namespace tactex::perception {

namespace {

struct Cell {
  float height = std::numeric_limits<float>::infinity();  // of the lowest point, above the plane
  Eigen::Vector3f lowest = Eigen::Vector3f::Zero();
  std::int64_t i = 0, j = 0;  // grid index
};

std::int64_t key(std::int64_t i, std::int64_t j) { return (i << 32) ^ (j & 0xffffffffLL); }

}  // namespace

Plane planeInFrame(const Plane& plane_a, const Eigen::Isometry3d& T_a_b) {
  // n . (R p_b + t) + d = (R^T n) . p_b + (n . t + d)
  Plane b;
  b.normal = T_a_b.linear().transpose() * plane_a.normal;
  b.d = plane_a.normal.dot(T_a_b.translation()) + plane_a.d;
  return b;
}

std::vector<Eigen::Vector3f> supportColumns(const std::vector<Eigen::Vector3f>& points_obj, const Plane& plane_obj,
                                            double step) {
  if (!(std::isfinite(step) && step > 0.0)) throw std::invalid_argument("supportColumns: step must be positive");
  if (!(std::abs(plane_obj.normal.norm() - 1.0) < 1e-6))
    throw std::invalid_argument("supportColumns: the plane's normal must be a unit vector");
  const Eigen::Vector3d n = plane_obj.normal;
  // Two in-plane axes: the footprint's grid.
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  std::unordered_map<std::int64_t, Cell> cells;
  cells.reserve(points_obj.size());
  for (const Eigen::Vector3f& p : points_obj) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3d q = p.cast<double>();
    const double h = n.dot(q) + plane_obj.d;
    if (!(h > 0.0)) continue;
    const auto i = static_cast<std::int64_t>(std::floor(e1.dot(q) / step));
    const auto j = static_cast<std::int64_t>(std::floor(e2.dot(q) / step));
    Cell& c = cells[key(i, j)];
    if (h < c.height) c.height = static_cast<float>(h), c.lowest = p, c.i = i, c.j = j;
  }
  // The rim is found on cells twice as wide: at equal spacing, samples and cells alias, and cells of
  // one step leave rows of holes inside the footprint.
  const auto coarse = [](std::int64_t i) { return i >= 0 ? i / 2 : -((1 - i) / 2); };  // floor(i / 2)
  std::unordered_map<std::int64_t, float> wide;  // the lowest height in each wide cell
  for (const auto& [k, c] : cells) {
    const auto [it, added] = wide.emplace(key(coarse(c.i), coarse(c.j)), c.height);
    if (!added) it->second = std::min(it->second, c.height);
  }
  const auto occupied = [&](std::int64_t i, std::int64_t j) { return wide.count(key(i, j)) > 0; };
  // Outside the footprint: an empty wide cell with fewer than 5 of its 8 neighbours occupied (a hole
  // among sparse points is not).
  const auto outside = [&](std::int64_t i, std::int64_t j) {
    if (occupied(i, j)) return false;
    int around = 0;
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj) around += (di || dj) && occupied(i + di, j + dj);
    return around < 5;
  };
  const auto onRim = [&](std::int64_t i, std::int64_t j) {
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj)
        if ((di || dj) && outside(i + di, j + dj)) return true;
    return false;
  };
  std::vector<Eigen::Vector3f> out;
  const Eigen::Vector3f down = -n.cast<float>();
  for (const auto& [k, c] : cells) {
    // From the lowest point of the wide cell: what lies above it, within a wide cell, the model holds.
    const float from = wide.at(key(coarse(c.i), coarse(c.j)));
    if (!(from > step) || !onRim(coarse(c.i), coarse(c.j))) continue;
    const Eigen::Vector3f top = c.lowest + down * (c.height - from);
    // Down to the plane: the last point within one step of it.
    const int n_steps = static_cast<int>(std::floor(from / step));
    for (int s = 1; s <= n_steps; ++s) out.push_back(top + down * static_cast<float>(s * step));
  }
  return out;
}

}  // namespace tactex::perception
