#pragma once
// The continuous planner (design card: "push planning uses NLopt over a potential cost with FCL
// collision checks"): the potential U of the field (attractive terms exact, the repulsive one
// interpolated from the grid) minimised over continuous (x, y, theta) subject to FCL's signed
// distance >= the clearance and the robot's reach, by ORIG_DIRECT_L (global, takes the nonlinear
// constraints, deterministic) and COBYLA (local) from the current pose and from DIRECT's best, every
// stage stopped by its evaluation budget (solvers::minimizeConstrained). Never started from the
// grid's answer. The path is the straight motion from start to goal, checked by FCL.

#include <tactex/planning/planner.hpp>

namespace tactex::planning {

class NloptPlanner final : public PushPlanner {
 public:
  const char* name() const override { return "nlopt"; }
  PlanResult plan(const PotentialField& field, const SceneCollision& collision) const override;
};

}  // namespace tactex::planning
