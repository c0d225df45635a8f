#pragma once
// The clam-shell grasp of the rock paper (Sec. 6, Fig. 13), geometry only: "the center of the gripper
// is first aligned with the center of mass of the surface, then the gripper is rotated so that the
// jaws are parallel to the main axis of the surface. Finally the gripper is lowered until the jaws are
// in contact with the terrain surrounding the object." The paper assumes isolated rocks ("no
// collision occurs between the gripper and the neighboring rocks") and allows the jaws to touch the
// sand; here the neighbours are checked with FCL and, when the first orientation hits one, other
// yaws are tried.
//
// The gripper: two hemispherical jaws of radius jaw_radius, hinged on a horizontal axis through the
// gripper centre (the centre of the spheres). Closed, jaw +y is the half ball {|p| <= r, p.y >= 0} of
// the gripper frame (x = hinge axis, z up) and jaw -y its mirror; open, each is turned outwards about
// the hinge (x) by open_angle / 2, so their rims' planes make open_angle and the lowest rim points
// are at y = +-r sin(open_angle / 2), z = -r cos(open_angle / 2) below the centre. For collisions each
// jaw is its solid half ball (the shell's convex hull). The wrist and arm above the jaws are not
// modelled.

#include <tactex/models/mesh.hpp>
#include <tactex/models/pose.hpp>
#include <tactex/models/terrain.hpp>

#include <string>
#include <vector>

namespace tactex::planning {

inline constexpr double kClamshellPi = 3.14159265358979323846;
inline constexpr double kClamshellDeg = kClamshellPi / 180.0;

/// What the grasp needs of an object: from a superquadric (its centre and longest axis) or a
/// deformable surface (its volume centroid and principal axis).
struct GraspTarget {
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();  // m, world
  Eigen::Vector3d main_axis = Eigen::Vector3d::UnitX();      // world, any length > 0, either sign
  double size = 0.0;                                         // m, the object's largest extent
};

/// A neighbouring rock (perceived or, in tests, a true mesh), world frame.
struct Obstacle {
  TriangleMesh mesh;
  std::string id;
};

struct ClamshellGraspSettings {
  double jaw_radius = 0.045;          // m, the hemispherical jaws' radius
  double open_angle = kClamshellPi / 2.0;  // rad between the open jaws' rims (each turned by half); (0, pi)
  double clearance = 0.005;           // m: free margin the jaws need around neighbours (the jaws are
                                      // checked inflated by it, and the lowering sampled every
                                      // max(clearance, 1 mm): the sweep itself keeps >= clearance / 2)
  double sink = 0.0;                  // m the jaws go on into the sand past their first contact (they
                                      // pass through sand; the bowl then reaches further under a buried
                                      // rock). 0: the paper's "lowered until the jaws are in contact with
                                      // the terrain". The neighbour check ends at the first contact: below
                                      // it lie only sand and buried parts, which no range image shows
  double max_tilt = 75.0 * kClamshellDeg;  // rad: a main axis steeper than this above the horizontal
                                      // has no usable horizontal direction; the nominal yaw is then 0
  std::vector<double> yaw_candidates = {15.0 * kClamshellDeg, -15.0 * kClamshellDeg, 30.0 * kClamshellDeg,
                                        -30.0 * kClamshellDeg, 45.0 * kClamshellDeg, -45.0 * kClamshellDeg,
                                        60.0 * kClamshellDeg, -60.0 * kClamshellDeg, 75.0 * kClamshellDeg,
                                        -75.0 * kClamshellDeg, 90.0 * kClamshellDeg};
                                      // rad, offsets from the nominal yaw tried in order when it
                                      // collides (yaws equal modulo pi to one tried are skipped)
  double min_size = 0.02, max_size = 0.08;  // m: objects the gripper takes (max_size <= 2 jaw_radius)
  int rim_segments = 48;              // jaw mesh resolution around the rim (multiple of 4, >= 8)
  int rings = 8;                      // and from the pole to the rim (>= 2)
  std::string validate() const;       // "" when usable
};

enum class GraspPlanStatus {
  kOk,
  kTooSmall,  // target.size < min_size
  kTooLarge,  // target.size > max_size
  kBlocked,   // every yaw tried collides with a neighbour
};

const char* toString(GraspPlanStatus status);

struct ClamshellGraspPlan {
  GraspPlanStatus status = GraspPlanStatus::kBlocked;
  Isometry3 T_world_gripper = Isometry3::Identity();  // x = hinge axis, z up, origin = gripper centre at
                                      // its final (lowered) height; for kBlocked the nominal yaw's pose
  double yaw = 0.0;                   // rad, of the hinge axis about world z, in (-pi/2, pi/2]
  double nominal_yaw = 0.0;           // rad: the main axis' horizontal direction (0 when too steep)
  bool axis_too_steep = false;        // the main axis was steeper than max_tilt
  double lowered_to_z = 0.0;          // m: the gripper centre's final height: where the jaws first
                                      // touch the sand (their lowest point over it: the rim on flat
                                      // sand), less `sink`
  Eigen::Vector3d sand_contact = Eigen::Vector3d::Zero();  // m, world: the jaw point that touches
  int yaws_tried = 0;
  std::string reason;                 // why not kOk (empty when kOk)
  std::vector<std::string> blocking;      // ids of the neighbours hit by the first (nominal) orientation
  std::vector<std::string> blocking_all;  // ids hit by any orientation tried, first hits first
};

/// Plans the grasp. Only the sand's heights are used for lowering (the jaws may pass through sand);
/// neighbours must not be touched (within clearance) by the open jaws anywhere on the way down, from
/// above the highest neighbour to the final height. Throws std::invalid_argument for invalid settings,
/// a non-finite target, a zero main axis or an empty heightfield.
ClamshellGraspPlan planClamshellGrasp(const GraspTarget& target, const Heightfield& sand,
                                      const std::vector<Obstacle>& neighbours,
                                      const ClamshellGraspSettings& settings = {});

/// The open jaws (jaw +y, then jaw -y) as closed, outward-oriented convex meshes in the world at a
/// plan's pose (for pictures and for the physics later).
std::vector<TriangleMesh> clamshellJawMeshes(const ClamshellGraspPlan& plan,
                                             const ClamshellGraspSettings& settings = {});

}  // namespace tactex::planning
