#pragma once
// The support plane (thesis Sec. 3.3, App. B.2): RANSAC over the organized cloud, then a
// least-squares refinement on the inliers.

#include <tactex/models/point_cloud.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tactex::perception {

/// n . p + d = 0 with |n| = 1; points in the frame of the cloud it was fitted to.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  double signedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) + d; }
};

struct PlaneFitSettings {
  double inlier_threshold = 0.01;  // m, thesis Eq. (B.8): |distance| <= epsilon
  int iterations = 200;            // RANSAC hypotheses at most
  double confidence = 0.999;       // stop once a better plane would have been drawn with this probability
  int stride = 2;                  // use every stride-th pixel in u and v while hypothesising
  double min_inlier_fraction = 0.1;  // of the valid points, for a plane to count
  int refinements = 2;             // least-squares refits on the inliers
  std::uint64_t seed = 0;          // the random samples flow from it

  std::string validate() const;  // "" when usable
};

enum class PlaneFitStatus { kOk, kTooFewPoints, kNoConsensus };
const char* toString(PlaneFitStatus status);

struct PlaneFitResult {
  PlaneFitStatus status = PlaneFitStatus::kTooFewPoints;
  Plane plane;                        // normal towards the cloud frame's origin (the camera)
  std::vector<std::uint8_t> inliers;  // per cloud point: 1 if within inlier_threshold of the plane
  size_t inlier_count = 0;
  size_t valid_count = 0;             // finite points considered
  double rms = 0.0;                   // m, of the inliers' distances after refinement
  int iterations = 0;
  double seconds = 0.0;
};

/// Fits the dominant plane to the finite points of `cloud` (where `use` is 1, if given: e.g. the
/// noisy-pixel filter's reliable mask).
PlaneFitResult fitSupportPlane(const OrganizedCloud& cloud, const PlaneFitSettings& settings = {},
                               const std::vector<std::uint8_t>* use = nullptr);

}  // namespace tactex::perception
