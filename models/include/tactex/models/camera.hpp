#pragma once
// Pinhole camera in the optical (OpenCV) frame: x right, y down, z forward.

#include <tactex/models/pose.hpp>

#include <string>

namespace tactex {

struct Intrinsics {
  int width = 640;     // pixels
  int height = 480;    // pixels
  double fx = 570.3;   // pixels
  double fy = 570.3;   // pixels
  double cx = 319.5;   // pixels
  double cy = 239.5;   // pixels

  /// Empty when usable; otherwise a one-line description of what is wrong.
  std::string validate() const;
};

struct PinholeCamera {
  Intrinsics K;
  Isometry3 T_world_camera = Isometry3::Identity();

  /// Point in camera coordinates for pixel (u, v) at z-depth `depth` (m along the optical axis).
  Vec3 backProject(double u, double v, double depth) const {
    return {(u - K.cx) / K.fx * depth, (v - K.cy) / K.fy * depth, depth};
  }
  /// Pixel (u, v) of a point in camera coordinates; z must be positive.
  Vec2 project(const Vec3& p_camera) const {
    return {K.fx * p_camera.x() / p_camera.z() + K.cx, K.fy * p_camera.y() / p_camera.z() + K.cy};
  }
};

}  // namespace tactex
