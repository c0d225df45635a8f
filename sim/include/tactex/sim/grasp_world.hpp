#pragma once
// Executing a clam-shell grasp in MuJoCo on a terrain scene (rock paper Sec. 6; rock sampling part
// II). The gripper comes as plain geometry (a pose, a jaw radius and an opening angle), so that sim
// needs no planning types: pass ClamshellGraspPlan::T_world_gripper and the plan's settings.
//
// Model (built as MJCF text, MuJoCo stays inside grasp_world.cpp):
// - Sand: the heightfield as a MuJoCo hfield geom of the world body (same grid; MuJoCo 2.2.2 reads
//   hfield elevations only from files, so they are written into the loaded model). It collides with
//   the rocks but not with the jaws (the paper lets the jaws pass through sand). A floor plane 0.5 m
//   below the sand catches whatever is pushed through it.
// - Rocks: free bodies with their mass and the inertia of their mesh (MuJoCo collides with the mesh's
//   convex hull) at their scene poses. A buried rock (burial > 0) does not collide with the sand (its
//   hull overlaps it); it stands on hidden static boxes only buried rocks touch: a floor at its
//   lowest point (where buryRock put it) as wide as its footprint, and a well of eight walls around
//   its buried part up to 0.5 mm below the sand, and at least 3 mm high (the sand that holds it; on
//   the floor alone a rock on a point rolls off within half a second). Walls that would cut into a
//   neighbour are left out. An unburied rock rests on the sand.
// - Gripper: a lifting body (no mocap) on a slide joint along world z, driven by a position actuator
//   whose force is limited to lift_force (the weight is fed forward), and at its centre two hinge
//   joints about the hinge axis (gripper x), one per jaw. Each jaw is a hemispherical shell of outer
//   radius jaw_radius and thickness jaw_thickness, modelled as shell_bands x shell_sectors convex
//   pieces (each the hull of a shell patch's corners); position actuators with a torque limit of
//   jaw_torque close them onto joint limits at the closed pose. Jaws do not collide with each other.
//
// Procedure: the open gripper stands at T_world_gripper (its centre at the lowered height; x = hinge
// axis, z up) while the rocks settle for settle_time; the jaws close over close_time; the gripper
// rises by lift plus the depth of the closed jaws' bottom below the sand under the gripper centre
// (i.e. until the bowl's bottom is `lift` above the sand it started in), at lift_speed; then holds
// for `hold` s. The target rock counts as lifted when its centre of mass rose by at least
// success_fraction * lift at the end of the lift and stayed so throughout the hold.

#include <tactex/models/pose.hpp>
#include <tactex/models/terrain.hpp>

#include <string>
#include <vector>

namespace tactex::sim {

struct GraspExecutionSettings {
  double jaw_radius = 0.045;       // m, outer radius of the hemispherical jaws
  double open_angle = 1.5707963267948966;  // rad between the open jaws' rims (each turned by half); (0, pi)
  double lift = 0.05;              // m the load is raised clear of the sand
  double hold = 1.0;               // s held in the air after the lift
  double jaw_torque = 2.0;         // N m, torque limit of each jaw's actuator
  double lift_force = 30.0;        // N, force limit of the lift actuator (must carry the gripper)
  double timestep = 0.002;         // s
  double jaw_thickness = 0.004;    // m, shell thickness
  int shell_bands = 4;             // convex pieces per jaw: bands from the pole to the rim ...
  int shell_sectors = 12;          // ... times sectors around the pole
  double gripper_mass = 0.5;       // kg, the lifting body
  double jaw_mass = 0.1;           // kg, each jaw
  double jaw_friction = 0.8;       // Coulomb coefficient of the jaws
  double settle_time = 0.3;        // s the rocks settle before the jaws close
  double close_time = 0.5;         // s the jaws take to close
  double lift_speed = 0.05;        // m/s
  double success_fraction = 0.9;   // share of `lift` the rock's centre must rise

  std::string validate() const;  // "" when usable
};

struct GraspExecutionResult {
  enum Status { kLifted, kDropped, kMissed, kFailed };
  Status status = kFailed;
  int rock = -1;                 // index of the target rock in scene.rocks
  double lifted_height = 0.0;    // m, rise of the target's centre of mass at the end (after the hold)
  double max_lifted_height = 0.0;  // m, the largest rise seen
  double held_seconds = 0.0;     // s of the hold the target stayed >= success_fraction * lift up
  double seconds = 0.0;          // simulated s
  double wall_seconds = 0.0;     // s, building the model and simulating
  long steps = 0;
  std::vector<double> displacement;  // m, every rock's centre-of-mass displacement (scene order)
                                     // from its scene pose to the end (settling included)
  double max_other_displacement = 0.0;  // m, largest displacement among the other rocks
  std::vector<int> lifted_rocks;      // every rock up at the end of the lift and through the hold
                                      // (scene order; two when the jaws took a neighbour too)
  std::vector<Isometry3> final_poses;  // T_world_rock of every rock at the end (scene order)
  bool open_jaws_touched = false;  // the open jaws touched a rock where they were placed (before
                                   // closing): a pose the planner should not have produced
  std::string detail;
};

const char* toString(GraspExecutionResult::Status status);

/// Simulates the grasp of scene.rocks[rock_index] with the open gripper at T_world_gripper.
/// Deterministic. Throws std::invalid_argument for invalid settings, a rock index out of range or
/// an empty heightfield; std::runtime_error when MuJoCo rejects the model.
GraspExecutionResult executeClamshellGrasp(const TerrainScene& scene, int rock_index,
                                           const Isometry3& T_world_gripper,
                                           const GraspExecutionSettings& settings = {});

/// The same grasp without a designated target, as a gripper would run it: the target is the rock
/// that rose most by the end of the lift (result.rock; -1 only for a scene without rocks), the
/// status is that rock's, and lifted_rocks says what the jaws hold.
GraspExecutionResult executeClamshellGrasp(const TerrainScene& scene, const Isometry3& T_world_gripper,
                                           const GraspExecutionSettings& settings = {});

/// The generated MuJoCo model (MJCF text) of the grasp, for inspection.
std::string graspMjcf(const TerrainScene& scene, const Isometry3& T_world_gripper,
                      const GraspExecutionSettings& settings = {});

}  // namespace tactex::sim
