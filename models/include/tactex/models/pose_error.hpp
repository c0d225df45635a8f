#pragma once
// Pose errors measured at the object's true centroid (notebooks_docs/conventions.md, "Pose errors").

#include <tactex/models/pose.hpp>

namespace tactex {

struct PoseError {
  double translation = 0.0;  // m, |T_est c - T_true c| for the object-frame centroid c
  double rotation = 0.0;     // rad
};

/// Error of `T_world_estimate` against `T_world_truth` for an object whose volume centroid is
/// `centroid_object` (object frame). With `symmetric`, rotation about the object's vertical (its
/// frame's z axis, through the centroid) is unobservable and not counted: the rotation error is the
/// smallest angle over all such extra rotations, which equals the angle between the two poses'
/// images of that axis.
PoseError poseError(const Isometry3& T_world_estimate, const Isometry3& T_world_truth, const Vec3& centroid_object,
                    bool symmetric = false);

}  // namespace tactex
