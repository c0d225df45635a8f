#pragma once
// Rigid transforms. Conventions (notebooks_docs/conventions.md): T_a_b maps coordinates in frame b to
// frame a; quaternions are stored (x, y, z, w), Hamilton, acting on column vectors.

#include <Eigen/Geometry>
#include <array>

namespace tactex {

using Isometry3 = Eigen::Isometry3d;
using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;
using Mat3 = Eigen::Matrix3d;

/// Planar pose of an object resting on the table: position (m) and yaw about world z (rad).
struct Pose2 {
  double x = 0.0;    // m
  double y = 0.0;    // m
  double yaw = 0.0;  // rad
};

/// A pose as [x, y, z, qx, qy, qz, qw] (metres; unit quaternion, Hamilton).
using PoseVector = std::array<double, 7>;

PoseVector toPoseVector(const Isometry3& T);
/// Throws std::invalid_argument when the quaternion is not (close to) unit length or not finite.
Isometry3 fromPoseVector(const PoseVector& v);

/// Isometry that rotates by yaw about z and translates by (x, y, z).
Isometry3 fromPose2(const Pose2& p, double z);

/// Heading about z (rad): the angle of the rotated x axis in the xy plane.
double yawOf(const Isometry3& T);

/// 4x4 row-major numbers, as stored in capture files.
std::array<double, 16> toRowMajor(const Isometry3& T);
/// Throws std::invalid_argument when the top-left block is not a rotation or the last row is not 0 0 0 1.
Isometry3 fromRowMajor(const std::array<double, 16>& m);

/// Camera pose for a camera at `position` looking at `target`, optical frame (x right, y down,
/// z forward), with world z as "up" in the image. Throws std::invalid_argument when the view
/// direction is (anti)parallel to z or position == target.
Isometry3 lookAt(const Vec3& position, const Vec3& target);

/// Rotation angle (rad) of R_a^T R_b.
double rotationAngle(const Mat3& R_a, const Mat3& R_b);

}  // namespace tactex
