#include <tactex/models/pose_error.hpp>

#include <algorithm>
#include <cmath>

namespace tactex {

PoseError poseError(const Isometry3& T_world_estimate, const Isometry3& T_world_truth, const Vec3& centroid_object,
                    bool symmetric) {
  PoseError e;
  e.translation = (T_world_estimate * centroid_object - T_world_truth * centroid_object).norm();
  if (symmetric) {
    // min over phi of angle(R_est^T R_true Rz(phi)) = angle between R_est z and R_true z.
    const Vec3 a = T_world_estimate.linear().col(2), b = T_world_truth.linear().col(2);
    e.rotation = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
  } else {
    e.rotation = rotationAngle(T_world_estimate.linear(), T_world_truth.linear());
  }
  return e;
}

}  // namespace tactex
