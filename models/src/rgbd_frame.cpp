#include <tactex/models/error.hpp>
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

Intrinsics intrinsicsOf(const OrganizedCloud& cloud, const std::string& source) {
  if (cloud.height < 2 || cloud.width < 2) throw InputError(source, "the cloud is not organized (height 1): no image to take intrinsics from");
  // Two independent 2-parameter least-squares fits: [x/z 1] [fx cx]^T = u, [y/z 1] [fy cy]^T = v.
  Eigen::Matrix2d Au = Eigen::Matrix2d::Zero(), Av = Eigen::Matrix2d::Zero();
  Eigen::Vector2d bu = Eigen::Vector2d::Zero(), bv = Eigen::Vector2d::Zero();
  size_t n = 0;
  for (int v = 0; v < cloud.height; ++v)
    for (int u = 0; u < cloud.width; ++u) {
      const Eigen::Vector3f& p = cloud.at(u, v);
      if (!p.allFinite() || !(p.z() > 0.0f)) continue;
      const Eigen::Vector2d a(p.x() / p.z(), 1.0), b(p.y() / p.z(), 1.0);
      Au += a * a.transpose();
      bu += a * u;
      Av += b * b.transpose();
      bv += b * v;
      ++n;
    }
  if (n < 100) throw InputError(source, "fewer than 100 finite points: cannot estimate the camera's intrinsics");
  const Eigen::Vector2d xu = Au.ldlt().solve(bu), xv = Av.ldlt().solve(bv);
  Intrinsics K;
  K.width = cloud.width;
  K.height = cloud.height;
  K.fx = xu(0);
  K.cx = xu(1);
  K.fy = xv(0);
  K.cy = xv(1);
  double sq = 0.0;
  for (int v = 0; v < cloud.height; ++v)
    for (int u = 0; u < cloud.width; ++u) {
      const Eigen::Vector3f& p = cloud.at(u, v);
      if (!p.allFinite() || !(p.z() > 0.0f)) continue;
      const double du = K.fx * p.x() / p.z() + K.cx - u, dv = K.fy * p.y() / p.z() + K.cy - v;
      sq += du * du + dv * dv;
    }
  const double rms = std::sqrt(sq / static_cast<double>(n));
  if (!(rms <= 0.5) || !K.validate().empty())
    throw InputError(source, "the points are not a pinhole projection of their pixels (RMS " + std::to_string(rms) + " px)");
  return K;
}

RgbdFrame frameOf(const OrganizedCloud& cloud) {
  RgbdFrame frame;
  frame.depth = Image<float>(cloud.width, cloud.height, 0.0f);
  frame.status = Image<DepthStatus>(cloud.width, cloud.height, DepthStatus::kNoMeasurement);
  for (size_t i = 0; i < cloud.points.size(); ++i)
    if (cloud.points[i].allFinite() && cloud.points[i].z() > 0.0f) {
      frame.depth.data[i] = cloud.points[i].z();
      frame.status.data[i] = DepthStatus::kValid;
    }
  if (cloud.colors.size() == cloud.points.size()) {
    frame.color = Image<Rgb8>(cloud.width, cloud.height);
    frame.color.data = cloud.colors;
  }
  return frame;
}

OrganizedCloud toCameraCloud(const RgbdFrame& frame, const PinholeCamera& camera) {
  return backProject(frame, camera, false);
}
OrganizedCloud toWorldCloud(const RgbdFrame& frame, const PinholeCamera& camera) {
  return backProject(frame, camera, true);
}

}  // namespace tactex
