#pragma once
// Organized point cloud made from a depth frame: one point per pixel, NaN where not valid.

#include <tactex/models/camera.hpp>
#include <tactex/models/rgbd_frame.hpp>

#include <string>
#include <vector>

namespace tactex {

struct OrganizedCloud {
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector3f> points;  // frame given by `frame`; NaN where the pixel is not valid
  std::vector<Rgb8> colors;             // empty when the frame had no colour
  enum class Frame { kCamera, kWorld } frame = Frame::kCamera;

  const Eigen::Vector3f& at(int u, int v) const { return points[static_cast<size_t>(v) * width + u]; }
  size_t finiteCount() const;
};

/// The pinhole intrinsics an organized camera-frame cloud was made with: least squares of
/// u = fx x / z + cx and v = fy y / z + cy over its finite points. Throws InputError (naming
/// `source`) when the cloud is not organized, has fewer than 100 finite points, or is not a pinhole
/// projection (RMS reprojection error above 0.5 px).
Intrinsics intrinsicsOf(const OrganizedCloud& cloud, const std::string& source);

/// The depth frame of an organized camera-frame cloud: z-depth of its finite points (valid), no
/// measurement elsewhere, and its colours when it has them.
RgbdFrame frameOf(const OrganizedCloud& cloud);

/// Back-projects every valid pixel (camera frame).
OrganizedCloud toCameraCloud(const RgbdFrame& frame, const PinholeCamera& camera);
/// Back-projects every valid pixel and maps it with camera.T_world_camera.
OrganizedCloud toWorldCloud(const RgbdFrame& frame, const PinholeCamera& camera);

}  // namespace tactex
