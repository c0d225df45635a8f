#pragma once
// Object candidates (issue "Scene perception", part 3): points standing above the support plane,
// grouped into connected clusters over the organized cloud's pixel grid.

#include <tactex/models/footprint.hpp>
#include <tactex/models/point_cloud.hpp>
#include <tactex/models/scene.hpp>
#include <tactex/perception/support_plane.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tactex::perception {

struct CandidateSettings {
  double min_height = 0.01;        // m above the plane: lower points belong to the support (h_min)
  double max_height = 0.6;         // m above the plane: higher points are not objects on it
  double neighbour_distance = 0.015;  // m: 4-neighbour pixels closer than this in 3D are connected
  int min_points = 80;             // smaller clusters are noise
  bool within_support = true;      // keep only clusters over the support: centroid's foot inside the
                                   // convex hull of the plane's inliers (drops walls behind a table)

  std::string validate() const;  // "" when usable
};

struct Candidate {
  std::string id;                  // perception's own: "c0", "c1", ... by decreasing size
  std::vector<size_t> pixels;      // indices into the cloud
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // m, cloud frame
  double height = 0.0;             // m, highest point above the plane
  Polygon2 footprint;              // convex hull of the points projected on the plane (plane frame, m)
  bool reachable = true;           // set by markReachable(); out-of-reach candidates are ignored later
};

/// The plane's own 2D frame: origin at the foot of the cloud frame's origin, z along the normal.
Isometry3 planeFrame(const Plane& plane);  // T_cloud_plane

enum class CandidateStatus { kOk, kNoCandidates };

struct CandidateResult {
  CandidateStatus status = CandidateStatus::kOk;
  std::vector<Candidate> candidates;
  std::vector<int> labels;         // per cloud point: candidate index, or -1
  Isometry3 T_cloud_plane = Isometry3::Identity();
  Polygon2 support;                // convex hull of the plane's inliers (plane frame), when given
  double seconds = 0.0;
};

/// `inliers` (per cloud point, e.g. PlaneFitResult::inliers) outline the support for
/// within_support; without them every point above the plane counts.
CandidateResult findCandidates(const OrganizedCloud& cloud, const Plane& plane, const CandidateSettings& settings = {},
                               const std::vector<std::uint8_t>* use = nullptr,
                               const std::vector<std::uint8_t>* inliers = nullptr);

/// Thesis Sec. 2.1: candidates the robot cannot reach are listed but ignored. A candidate is
/// reachable when its centroid's distance from the robot base, on the plane, is within
/// [reach_min, reach_max]; `T_world_cloud` places the cloud in the world where the base is given.
void markReachable(CandidateResult& result, const Isometry3& T_world_cloud, const RobotSpec& robot);

}  // namespace tactex::perception
