#include <tactex/models/footprint.hpp>
#include <tactex/planning/scene_problem.hpp>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <set>
#include <utility>

namespace tactex::planning {

SceneObstacles sceneObstacles(const OrganizedCloud& cloud, const Isometry3& T_ref_plane, const std::vector<Vec2>& own,
                              const SceneObstacleSettings& settings) {
  constexpr double kCell = 0.005;  // m: the object's projection is rasterised on cells this wide
  std::set<std::pair<long, long>> own_cells;
  const int grow = static_cast<int>(std::ceil(settings.own_distance / kCell));
  const auto cellOf = [](const Vec2& p) {
    return std::make_pair(std::lround(std::floor(p.x() / kCell)), std::lround(std::floor(p.y() / kCell)));
  };
  for (const Vec2& p : own) {
    const auto [i, j] = cellOf(p);
    for (int di = -grow; di <= grow; ++di)
      for (int dj = -grow; dj <= grow; ++dj) own_cells.insert({i + di, j + dj});
  }
  SceneObstacles out;
  std::vector<Vec2> support;
  const Isometry3 T_plane_ref = T_ref_plane.inverse();
  const int width = cloud.width, height = cloud.height;
  cv::Mat above(height, width, CV_8U, cv::Scalar(0));
  std::vector<Vec2> projected(cloud.points.size(), Vec2::Zero());
  for (size_t k = 0; k < cloud.points.size(); ++k) {
    const Eigen::Vector3f& p = cloud.points[k];
    if (!p.allFinite()) continue;
    const Vec3 q = T_plane_ref * p.cast<double>();
    projected[k] = q.head<2>();
    if (std::abs(q.z()) < settings.support_tolerance) support.push_back(q.head<2>());
    if (q.z() > settings.support_margin && q.z() < settings.max_height)
      above.at<std::uint8_t>(static_cast<int>(k) / width, static_cast<int>(k) % width) = 1;
  }
  cv::Mat labels;
  const int count = cv::connectedComponents(above, labels, 8, CV_32S);
  std::vector<std::uint8_t> owned(static_cast<size_t>(count), 0);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const int label = labels.at<int>(v, u);
      if (label > 0 && own_cells.count(cellOf(projected[static_cast<size_t>(v * width + u)]))) owned[static_cast<size_t>(label)] = 1;
    }
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const int label = labels.at<int>(v, u);
      if (label > 0 && !owned[static_cast<size_t>(label)]) out.points.push_back(projected[static_cast<size_t>(v * width + u)]);
    }
  out.support = convexHull(support);
  return out;
}

}  // namespace tactex::planning
