#include <tactex/models/pose.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tactex {

PoseVector toPoseVector(const Isometry3& T) {
  Eigen::Quaterniond q(T.rotation());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;  // one canonical sign, so files compare equal
  const Vec3 t = T.translation();
  return {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
}

Isometry3 fromPoseVector(const PoseVector& v) {
  for (double x : v)
    if (!std::isfinite(x)) throw std::invalid_argument("pose has a non-finite number");
  Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // Eigen's constructor takes (w, x, y, z)
  const double n = q.norm();
  if (std::abs(n - 1.0) > 1e-3)
    throw std::invalid_argument("pose quaternion is not unit length (norm " + std::to_string(n) + ")");
  q.normalize();
  Isometry3 T = Isometry3::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = Vec3(v[0], v[1], v[2]);
  return T;
}

double yawOf(const Isometry3& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

Isometry3 fromPose2(const Pose2& p, double z) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(p.yaw, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = Vec3(p.x, p.y, z);
  return T;
}

std::array<double, 16> toRowMajor(const Isometry3& T) {
  std::array<double, 16> m{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m[static_cast<size_t>(4 * r + c)] = T.matrix()(r, c);
  return m;
}

Isometry3 fromRowMajor(const std::array<double, 16>& m) {
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = m[static_cast<size_t>(4 * r + c)];
  if (!M.allFinite()) throw std::invalid_argument("transform has a non-finite number");
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
    throw std::invalid_argument("transform's last row is not 0 0 0 1");
  const Mat3 R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Mat3::Identity()).norm() > 1e-4 || R.determinant() < 0)
    throw std::invalid_argument("transform's rotation block is not a rotation");
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

Isometry3 lookAt(const Vec3& position, const Vec3& target) {
  const Vec3 forward = target - position;
  if (forward.norm() < 1e-9) throw std::invalid_argument("camera position equals look_at");
  const Vec3 z = forward.normalized();
  // Image "down" (optical y) is world -z projected onto the image plane.
  const Vec3 x_unnormalized = z.cross(Vec3::UnitZ());  // z cross up points to the image's right
  if (x_unnormalized.norm() < 1e-6)
    throw std::invalid_argument("camera looks straight up or down: image orientation undefined");
  const Vec3 x = x_unnormalized.normalized();
  const Vec3 y = z.cross(x);
  Isometry3 T_world_camera = Isometry3::Identity();
  T_world_camera.linear().col(0) = x;
  T_world_camera.linear().col(1) = y;
  T_world_camera.linear().col(2) = z;
  T_world_camera.translation() = position;
  return T_world_camera;
}

double rotationAngle(const Mat3& R_a, const Mat3& R_b) {
  const double c = std::clamp(((R_a.transpose() * R_b).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

}  // namespace tactex
