#include <tactex/perception/free_space.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tactex::perception {

std::vector<std::int8_t> seenThrough(const std::vector<Eigen::Vector3f>& points_camera, const Observation& view, const Intrinsics& K,
                                     const ChangeSetSettings& change_sets, double min_margin, double lateral,
                                     const std::vector<Eigen::Vector3f>* normals_camera, double grazing_deg) {
  if (normals_camera && normals_camera->size() != points_camera.size())
    throw std::invalid_argument("seenThrough: one normal per point");
  const int W = view.width(), H = view.height();
  // |cos| of the angle between normal and ray below this: within grazing_deg of perpendicular.
  const float edge_on = normals_camera && grazing_deg > 0.0 ? static_cast<float>(std::sin(grazing_deg * M_PI / 180.0)) : 0.0f;
  std::vector<std::int8_t> out(points_camera.size(), -1);
  for (size_t k = 0; k < points_camera.size(); ++k) {
    const Eigen::Vector3f& p = points_camera[k];
    if (!(p.z() > 0.0f) || !p.allFinite()) continue;
    if (edge_on > 0.0f) {
      const Eigen::Vector3f& n = (*normals_camera)[k];
      if (n.allFinite() && std::abs(n.dot(p.normalized())) < edge_on) continue;
    }
    const int u = static_cast<int>(std::lround(K.fx * p.x() / p.z() + K.cx));
    const int v = static_cast<int>(std::lround(K.fy * p.y() / p.z() + K.cy));
    const int r = std::max(1, static_cast<int>(std::lround(K.fx * lateral / p.z())));
    if (u < 0 || v < 0 || u >= W || v >= H) continue;
    // The point's own pixel unmeasured (a face at grazing light, a range shadow): not contradicted,
    // whatever the view measured beside it (the table beyond a face it never measures).
    if (view.unmeasured(static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u))) continue;
    const float margin = static_cast<float>(std::max(min_margin, change_sets.tau(p.z())));
    bool measured = false, behind = true;
    for (int dv = -r; dv <= r && behind; ++dv)
      for (int du = -r; du <= r && behind; ++du) {
        const int uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
        const size_t i = static_cast<size_t>(vv) * W + uu;
        if (!view.reliable(i)) continue;
        measured = true;
        behind = view.frame.depth.data[i] > p.z() + margin;
      }
    if (measured) out[k] = behind ? 1 : 0;
  }
  return out;
}

double freeSpaceFraction(const std::vector<Eigen::Vector3f>& points_camera, const Observation& view, const Intrinsics& K,
                         const ChangeSetSettings& change_sets, double min_margin, double lateral,
                         const std::vector<Eigen::Vector3f>* normals_camera, double grazing_deg) {
  size_t counted = 0, through = 0;
  for (const std::int8_t f : seenThrough(points_camera, view, K, change_sets, min_margin, lateral, normals_camera, grazing_deg)) {
    counted += f >= 0;
    through += f == 1;
  }
  return counted ? static_cast<double>(through) / static_cast<double>(counted) : 0.0;
}

}  // namespace tactex::perception
