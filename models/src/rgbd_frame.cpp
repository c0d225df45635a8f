#include <tactex/models/point_cloud.hpp>
#include <tactex/models/rgbd_frame.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace tactex {

size_t RgbdFrame::validCount() const {
  size_t n = 0;
  for (DepthStatus s : status.data) n += (s == DepthStatus::kValid);
  return n;
}

size_t OrganizedCloud::finiteCount() const {
  size_t n = 0;
  for (const auto& p : points) n += p.allFinite();
  return n;
}

namespace {

OrganizedCloud backProject(const RgbdFrame& frame, const PinholeCamera& camera, bool to_world) {
  if (!frame.status.sameSize(frame.depth.width, frame.depth.height))
    throw std::invalid_argument("frame: status image size differs from depth");
  if (frame.depth.width != camera.K.width || frame.depth.height != camera.K.height)
    throw std::invalid_argument("frame size differs from the camera's image size");
  OrganizedCloud cloud;
  cloud.width = frame.width();
  cloud.height = frame.height();
  cloud.frame = to_world ? OrganizedCloud::Frame::kWorld : OrganizedCloud::Frame::kCamera;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.points.assign(frame.depth.size(), Eigen::Vector3f::Constant(nan));
  const Eigen::Matrix3f R = camera.T_world_camera.linear().cast<float>();
  const Eigen::Vector3f t = camera.T_world_camera.translation().cast<float>();
  for (int v = 0; v < cloud.height; ++v) {
    for (int u = 0; u < cloud.width; ++u) {
      const size_t i = frame.depth.index(u, v);
      const float z = frame.depth.data[i];
      if (frame.status.data[i] != DepthStatus::kValid || !(z > 0.0f) || !std::isfinite(z)) continue;
      const Eigen::Vector3f p_camera = camera.backProject(u, v, z).cast<float>();
      cloud.points[i] = to_world ? Eigen::Vector3f(R * p_camera + t) : p_camera;
    }
  }
  if (frame.color.sameSize(cloud.width, cloud.height) && !frame.color.empty()) cloud.colors = frame.color.data;
  return cloud;
}

}  // namespace

OrganizedCloud toCameraCloud(const RgbdFrame& frame, const PinholeCamera& camera) {
  return backProject(frame, camera, false);
}
OrganizedCloud toWorldCloud(const RgbdFrame& frame, const PinholeCamera& camera) {
  return backProject(frame, camera, true);
}

}  // namespace tactex
