#pragma once
// The initial push (thesis Sec. 4.2): with no object model yet, push a candidate at the centre of
// its largest side face, against that face's normal. Faces come from region growing on the
// organized cloud's normals (thesis Eq. 4.13-4.14).

#include <tactex/models/push_action.hpp>
#include <tactex/perception/candidates.hpp>

#include <string>
#include <vector>

namespace tactex::perception {

/// Unit normals of an organized cloud from the cross product of central differences `radius`
/// pixels apart, turned towards the cloud frame's origin (the camera); NaN where a neighbour is missing.
std::vector<Eigen::Vector3f> organizedNormals(const OrganizedCloud& cloud, int radius = 2);

struct RegionSettings {
  int normal_radius = 4;    // px between the points a normal is taken from (smooths Kinect quantisation)
  double eps_deg = 12.0;    // deg, thesis Eq. (4.14): a neighbour joins when its normal is this close to mu
  int min_points = 60;      // smaller regions are dropped
  std::string validate() const;
};

struct Region {
  std::vector<size_t> pixels;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // mean normal, unit, cloud frame
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // mean point, cloud frame
};

/// Region growing (thesis Sec. 4.2, steps 1-6) over the pixels where `allowed` is 1: each region
/// starts at a not yet assigned pixel, mu is the mean normal of that seed's neighbourhood
/// (Eq. 4.13), and 4-neighbours join while the angle between their normal and mu is at most eps
/// (Eq. 4.14). Regions with at least min_points pixels, largest first.
std::vector<Region> growRegions(const OrganizedCloud& cloud, const std::vector<Eigen::Vector3f>& normals,
                                const std::vector<std::uint8_t>& allowed, const RegionSettings& settings = {});

struct InitialPushSettings {
  RegionSettings regions;
  double max_parallel_deg = 45.0;  // deg: faces whose normal is this close to the plane's are tops
  double distance = 0.05;          // m, length of the push
  double height_fraction = 0.4;    // of the candidate's height: push below its centre of mass
  double min_height = 0.01;        // m: the fingers push at least this high above the plane
  double tip_fraction = 0.8;       // and at most this fraction of half the candidate's depth along the
                                   // push: a block pushed higher than depth / (2 mu) tips (quasi-static
                                   // balance about its front edge; mu <= 1 assumed), a tall narrow box
                                   // pushed at 40 % of its height does
  enum class WithoutFace { kNone, kNearSide };
  WithoutFace without_face = WithoutFace::kNearSide;  // no side face (a stone): kNearSide pushes the
                                   // largest candidate at the side nearest the camera, away from it
                                   // across the plane (beyond the thesis, which needs a face); kNone
                                   // reports kNoSideFace
  std::string validate() const;
};

enum class InitialPushStatus { kOk, kNoReachableCandidate, kNoSideFace };
const char* toString(InitialPushStatus status);

struct InitialPushResult {
  InitialPushStatus status = InitialPushStatus::kNoReachableCandidate;
  PushAction action;               // a translate action in the world frame (see T_world_cloud)
  std::string candidate;           // id of the candidate pushed
  bool without_face = false;       // pushed at its near side: no side face was found (see WithoutFace)
  Region face;                     // the face pushed, cloud frame
  size_t regions_considered = 0;
};

/// Chooses the largest side face over all reachable candidates and pushes its centre (in the plane,
/// at height_fraction of the candidate's height, below its centre of mass) against its normal
/// projected on the plane. `T_world_cloud` maps the cloud frame to the world frame the
/// action is expressed in.
InitialPushResult initialPush(const OrganizedCloud& cloud, const Plane& plane, const CandidateResult& candidates,
                              const Isometry3& T_world_cloud, const InitialPushSettings& settings = {});

}  // namespace tactex::perception
