#pragma once
// The rock paper's whole autonomous cycle (Sec. 1, 6; rock sampling issue, part II): sense, perceive
// (features, selection, contours, superquadrics or deformable surfaces), plan a clam-shell grasp of
// one rock with the other detections as obstacles, grasp; sense again after each grasp, until no
// detection is left that the gripper can take. The loop talks to a RangeSource and a RockGripper only
// (models/rock_interfaces.hpp): it never sees ground truth. notebooks_docs/rocks.md, "The cycle".

#include <tactex/experiments/rock_perception.hpp>
#include <tactex/models/rock_interfaces.hpp>
#include <tactex/planning/clamshell_grasp.hpp>

#include <functional>
#include <string>
#include <vector>

namespace tactex::experiments {

/// What describes a detection to the grasp planner (rock paper Sec. 6 names both).
enum class RockModel { kSuperquadric, kSurface };
const char* toString(RockModel model);
/// "superquadric" or "surface"; throws std::invalid_argument otherwise.
RockModel rockModelFromString(const std::string& name);

struct SandSettings {
  double cell = 0.008;    // m, grid spacing (the sand's relief is smooth at this scale; rocks are 2-8 cm)
  double quantile = 0.5;   // of the heights in a cell (the lower envelope below leaves out the cells on
                           // unsegmented rock)
  int margin = 3;          // pixels the detections' regions are grown by before their points are left out
  double radius = 0.05;    // m, the lower envelope's window (0: none); an 8 cm rock fills a quarter of it
  double rejection = 0.003;  // m: cells this far above the window's surface are left out of it
  double start_quantile = 0.3;  // the first fit takes the window's cells up to this quantile of height
};

struct RockCycleSettings {
  RockPerceptionSettings perception;  // .surfaces is set from `model`
  RockModel model = RockModel::kSuperquadric;
  planning::ClamshellGraspSettings grasp = [] {  // jaw_radius and open_angle come from the gripper
    planning::ClamshellGraspSettings g;
    g.min_size = 0.015;  // m: the fits' own extents, which the planner uses (plan_on_fitted_surface), run
                         // ~20 % below the true ones (rocks.md: size error median 0.18 without
                         // enclose_points), so a 2 cm rock often looks 1.6-1.9 cm
    g.sink = 0.01;       // m into the sand past the first contact (rocks.md: the cycle's grasps)
    return g;
  }();
  int max_grasps = 20;              // grasps executed at most (a terrain holds at most 8 rocks)
  int attempts_per_place = 2;       // grasps at one place (targets within same_place of each other)
  double same_place = 0.015;        // m
  SandSettings sand;                // the measured sand the jaws are lowered onto
  double obstacle_depth = 0.0;       // m: neighbours' models are flattened below the measured sand less this
  int model_rings = 12;             // superquadric obstacle meshes: rings x 2 rings segments
  bool plan_on_fitted_surface = true;  // the grasps are planned on each fit's own surface (fitted_a), not
                                       // on the semi-axes raised to the points' extents (enclose_points):
                                       // the planner's sizes, margins and clearance were set on it; with the
                                       // enclosing ones the cycle lifted 110 of 126 rocks, not 121 (rocks.md)
  std::string validate() const;     // "" when usable
};

/// One detection's grasp target and plan in one cycle.
struct GraspCandidate {
  int detection = -1;                 // index into the cycle's perception.detections
  bool has_model = false;             // the chosen model is usable (fit or surface converged)
  planning::GraspTarget target;
  TriangleMesh model;                 // world frame, the obstacle the others see
  planning::ClamshellGraspPlan plan;  // planned when has_model
  double isolation = 0.0;             // m, horizontal distance to the nearest other detection's centre
  std::string skipped;                // why it was not attempted this cycle ("" when attempted or eligible)
};

struct RockCycleStep {
  RangeImage image;
  RockPerceptionResult perception;
  std::vector<GraspCandidate> candidates;
  int chosen = -1;                    // index into candidates of the grasp executed, -1: none (the last step)
  GraspReport report;                 // of the executed grasp
  double seconds_planning = 0.0;      // s, models, obstacles and plans of every candidate
};

enum class RockCycleStop {
  kNothingLeft,      // no detection left that the gripper can take (or that was not tried enough)
  kMaxGrasps,        // max_grasps executed
  kGripperFailed,    // the gripper reported a failure
};
const char* toString(RockCycleStop stop);

struct RockCycleResult {
  std::vector<RockCycleStep> steps;  // one per capture; every step but the last executed a grasp
  RockCycleStop stop = RockCycleStop::kNothingLeft;
  int grasps = 0, holding = 0;       // grasps executed, and those that came up holding something
  double seconds_perception = 0.0, seconds_planning = 0.0;  // s of computation, summed over the steps
  double seconds_gripper = 0.0;      // s of the gripper's motion (simulated time)
  double wall_seconds_gripper = 0.0;  // s of computing it (the physics)
};

/// Called after each capture (before perception) and after each grasp, e.g. to record ground truth.
struct RockCycleRecorder {
  std::function<void(int step)> sensed;
  std::function<void(int step, const GraspReport& report)> grasped;
};

/// The grasp target of a superquadric (its centre, its longest axis, its horizontal extent) or of a
/// deformable surface (its volume centroid and principal axis, the mesh's horizontal extent).
planning::GraspTarget graspTarget(const solvers::Superquadric& q, const TriangleMesh& world_mesh);
planning::GraspTarget graspTarget(const perception::DeformableSurfaceResult& surface);

/// One cycle's candidates from its perception: models, targets, plans against the other detections'
/// models (flattened below the sand less obstacle_depth; the planner keeps its clearance). A detection
/// whose centre lies inside the target's model, or the other way round, is taken for a part of the
/// same rock and is no obstacle. Deterministic.
std::vector<GraspCandidate> planGrasps(const RockPerceptionResult& perception, const Heightfield& sand,
                                       const RockCycleSettings& settings);

/// Runs the cycle. The sand the planner lowers the jaws onto is measured: a heightfield rebuilt from
/// each capture's points (sandFromRange). Throws std::invalid_argument for invalid settings;
/// InputError / runtime errors of the source or gripper pass through.
RockCycleResult runRockCycle(RangeSource& source, RockGripper& gripper, const RockCycleSettings& settings = {},
                             const RockCycleRecorder& recorder = {});


/// The sand's heights as measured in a range image: a low quantile of the z of the valid points in
/// each cell of a grid over the image's footprint, leaving out the pixels in (or within `margin` of)
/// any detection's region; then the lower envelope (a quadratic surface per cell over its window,
/// first fitted to the window's lowest cells, then refitted to every cell not above it); empty cells (under rocks, in shadows) take the mean of their filled
/// neighbours, grown outwards. Throws std::invalid_argument for an image without a valid point.
Heightfield sandFromRange(const RangeImage& image, const std::vector<RockDetection>& detections,
                          const SandSettings& settings = {});

// ---- Scoring (ground truth) ---------------------------------------------------------------------

/// The grasp the planner makes of scene.rocks[rock] from its true geometry (the mesh's centre of mass,
/// its longest principal axis, rockSize) among the other rocks' true meshes on the true sand. kOk
/// means no neighbour is within the jaws' clearance for some yaw tried: part of "graspable" (rock
/// sampling issue: 2-8 cm, buried <= 30 %, no neighbour within the jaws' clearance).
planning::ClamshellGraspPlan truthGraspPlan(const TerrainScene& scene, int rock,
                                            const planning::ClamshellGraspSettings& settings = {});

}  // namespace tactex::experiments
