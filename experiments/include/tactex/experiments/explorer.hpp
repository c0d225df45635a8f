#pragma once
// Autonomous exploration (thesis Ch. 2, Sec. 4.2, Ch. 5; exploration issue): from an unknown table
// to a model of every movable object. The loop talks to a Sensor and a Manipulator only
// (models/robot_interfaces.hpp) and never reads ground truth:
//
//   sense -> filter -> plane -> candidates (reachable ones, nearest first);
//   per candidate: initial push -> no change set: not movable; else track and merge, then
//   repeat { plan -> translational push -> sense -> update -> rotational push (not for
//   near-circular footprints) -> sense -> update } until the stopping rule or the push budget.

#include <tactex/experiments/explore_settings.hpp>
#include <tactex/models/robot_interfaces.hpp>
#include <tactex/perception/scene_tracker.hpp>
#include <tactex/planning/planner.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace tactex::experiments {

/// A motion on the support in the world frame: of the footprint's centre, and the turn about the
/// support's normal.
struct PlanarMotion {
  double dx = 0.0, dy = 0.0;  // m
  double dtheta = 0.0;        // rad, counter-clockwise seen from above
};

/// A camera-frame motion as a planar motion of world point `c_world` (the footprint's centre).
PlanarMotion planarMotion(const Isometry3& T_motion_camera, const Isometry3& T_world_camera, const Vec3& c_world);

/// The perceived support (plane n . p + d = 0 in the camera frame) as the planning frame in the world:
/// z along its normal, x the world's x projected on it.
Isometry3 supportFrame(const perception::Plane& plane_camera, const Isometry3& T_world_camera);

enum class StopReason {
  kRotation,       // cumulative rotation reached explore.stop_rotation_deg
  kNoGrowth,       // the model grew by at most min_growth over growth_window pushes
  kBudget,         // explore.max_pushes spent
  kStuck,          // max_stuck_pushes plans in a row whose pushes moved nothing or were not tracked
  kNoPlan,         // the planner found no admissible goal (or the model no footprint)
  kNotMovable,     // the initial push produced no change set (blocked, too heavy or fixed)
  kNotPushable,    // no initial push could be made (no side face, or the arm refused it)
  kManipulatorFailed,  // the arm (or the simulation) failed during a push
  kCaptureEnd,     // offline (refineCapture): the recorded capture ended
};
const char* toString(StopReason reason);  // "rotation", "no_growth", "budget", "stuck", ...

/// One push and what followed it: a line of trace.jsonl.
struct ExploreStep {
  int object = -1;                 // index into ExploreResult::objects
  int from_state = 0;              // the push happened after this state
  std::string kind;                // initial | translate | rotate
  bool has_action = false;         // an action was made (else `status` says why not)
  PushAction action;               // world frame, as planned
  bool executed = false;
  std::string status;              // the arm's status, or why the push was not executed
  std::string detail;              // the arm's detail (e.g. what blocked it)
  bool has_plan = true;            // `planned` is known (false: a recorded push replayed offline)
  PlanarMotion planned;            // what the planner meant the object to do (initial: the push's length)
  PlanarMotion perceived;          // tracking's estimate (world frame), when tracked
  bool tracked = false;
  std::string moved_model;         // the model the change sets fell on ("" none)
  perception::StepReport report;   // change sets, tracking (valid when executed)
  std::string plan_status;         // translate: the planner's status
  double plan_seconds = 0.0;
  Eigen::Vector2d footprint_centre = Eigen::Vector2d::Zero();  // world xy of the object's centre before the push
  // rotate: the gripper's arc (rad) and the turn response it was planned with (planning/turn_response.hpp):
  // planned.dtheta = turn_gain * arc; fingers on the face (2, or 1 on faces shorter than their span).
  // translate: fingers 1 when the footprint is narrower than the opening between them (one pushes)
  double arc = 0.0, turn_gain = 1.0;
  int fingers = 0;
  double sensing_seconds = 0.0, perception_seconds = 0.0, physics_seconds = 0.0;
};

/// The multi-view refinement of an object's poses when its exploration ended (refine.enabled).
struct ObjectRefinement {
  bool ran = false;
  perception::ModelRefinementStatus status = perception::ModelRefinementStatus::kTooFewViews;
  solvers::RefinementStatus solver_status = solvers::RefinementStatus::kOk;
  int views = 0, priors = 0, pairs = 0, outer_iterations = 0, solver_iterations = 0;
  std::vector<int> view_states;      // per view: its state
  std::vector<size_t> view_points;   // per view: its points
  double initial_cost = 0.0, final_cost = 0.0, seconds = 0.0;
  std::vector<perception::LinkTurnSearch> turn_searches;  // at the weak links, in chain order
  /// The pose chain as tracked (before any refinement), per state 0 .. the last refined one; the
  /// model's own chain (the tracker's) is the refined one.
  std::vector<Isometry3> T_camera_obj_sequential;
};

struct ExploredObject {
  std::string id;                  // the model's id ("" when no model was made)
  std::string candidate;           // the candidate it started from
  int first_state = 0;             // state in which it was first segmented (after its initial push)
  bool movable = true;
  StopReason stop_reason = StopReason::kBudget;
  int pushes = 0;                  // executed pushes aimed at it
  double rotation_deg = 0.0;       // cumulative perceived rotation
  std::vector<int> steps;          // indices into ExploreResult::steps
  std::vector<size_t> model_sizes; // model points after each push
  ObjectRefinement refinement;
};

enum class ExploreStatus { kOk, kNoPlane, kNoCandidates };
const char* toString(ExploreStatus status);

struct TimeSplit {
  double sensing = 0.0, perception = 0.0, planning = 0.0, physics = 0.0, refinement = 0.0;  // s, wall
};

struct ExploreResult {
  ExploreStatus status = ExploreStatus::kOk;
  std::vector<ExploredObject> objects;
  std::vector<ExploreStep> steps;
  std::vector<std::string> unreachable;     // candidates of the first state out of the robot's reach
  std::vector<std::string> warnings;        // e.g. a push that moved another object
  std::shared_ptr<const perception::SceneTracker> tracker;  // every view, model and pose chain
  Isometry3 T_world_camera = Isometry3::Identity();
  Isometry3 T_world_plane = Isometry3::Identity();  // the perceived support's frame (planning frame)
  TimeSplit seconds;
  double wall_seconds = 0.0;
};

/// Called with the raw frames of every sensed state (before ground truth is cleared), e.g. to
/// record the run as a capture, and with every push as executed.
struct ExploreRecorder {
  std::function<void(int state, const std::vector<RgbdFrame>& frames)> sensed;
  std::function<void(int after_state, const PushAction& executed)> pushed;
};

ExploreResult explore(Sensor& sensor, Manipulator& manipulator, const ExploreSettings& settings,
                      const ExploreRecorder& recorder = {});

/// The multi-view refinement of object `o`'s poses (SceneTracker::refineModel: its model is rebuilt
/// from them) with its record in o.refinement. The chain as tracked is kept: an object refined
/// before keeps its first tracked chain, extended by the motions tracked since.
void refineExploredObject(perception::SceneTracker& tracker, ExploredObject& o, const RefineSection& settings);

}  // namespace tactex::experiments
