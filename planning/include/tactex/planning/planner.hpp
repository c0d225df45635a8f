#pragma once
// Push planners (thesis Sec. 4.1.2): the goal configuration of the next push and the path to it over
// a PotentialField. One interface, chosen by name (`planner.kind`), in the style of OMPL's planners:
// a status enum says why there is no plan.

#include <tactex/planning/collision.hpp>
#include <tactex/planning/potential.hpp>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

namespace tactex::planning {

enum class PlanStatus {
  kOk,
  kStartInvalid,      // the object's current configuration is not admissible
  kNoAdmissibleGoal,  // no admissible configuration anywhere (the footprint cannot move)
  kBudgetExhausted,   // the search or optimiser ran out of its budget before reaching the goal
};
const char* toString(PlanStatus status);

struct PlanResult {
  PlanStatus status = PlanStatus::kNoAdmissibleGoal;
  Configuration start;
  Configuration goal;
  double goal_potential = 0.0;       // U at the goal, unshifted (PotentialField::potentialAt or the grid's)
  std::vector<Configuration> path;   // start .. goal
  double path_cost = 0.0;            // the planner's own cost of the path
  bool path_free = false;            // FCL: the path (sampled every 5 mm) overlaps nothing
  double goal_clearance = 0.0;       // m, FCL: signed distance of the footprint at the goal
  long iterations = 0;               // A*: nodes expanded; NLopt: objective evaluations
  double seconds = 0.0;
};

class PushPlanner {
 public:
  virtual ~PushPlanner() = default;
  virtual const char* name() const = 0;
  /// The field and the FCL checker must describe the same problem.
  virtual PlanResult plan(const PotentialField& field, const SceneCollision& collision) const = 0;
};

/// The planner named by settings.kind ("astar" or "nlopt").
std::unique_ptr<PushPlanner> makePlanner(const PlannerSettings& settings);

/// FCL's verdict on a plan: fills path_free and goal_clearance (used by both planners).
void checkPlan(const SceneCollision& collision, PlanResult& result);

/// `result` with `status` and the seconds since `start`: the planners' common exit.
PlanResult finished(PlanResult result, PlanStatus status, std::chrono::steady_clock::time_point start);

}  // namespace tactex::planning
