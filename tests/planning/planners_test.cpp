// Both planners (chosen by name) on the shared canonical problems: admissible goals, FCL-free
// paths, statuses; NLopt's goal against the grid's optimum (issue: no worse than the grid optimum's
// potential plus 5 % of the potential's range).

#include "problems.hpp"

#include <tactex/planning/astar.hpp>
#include <tactex/planning/nlopt_planner.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace tactex::planning {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Case {
  const char* name;
  PlanningProblem problem;
};

std::vector<Case> canonical() {
  return {{"empty table", test::emptyTable()},
          {"wall on one side", test::wallOnOneSide()},
          {"narrow passage", test::narrowPassage()},
          {"goal region out of reach", test::goalRegionOutOfReach()}};
}

TEST(Planners, BothReachAdmissibleGoalsOnTheCanonicalProblems) {
  for (const char* kind : {"astar", "nlopt"}) {
    PlannerSettings s;
    s.kind = kind;
    const auto planner = makePlanner(s);
    EXPECT_STREQ(planner->name(), kind);
    for (const Case& c : canonical()) {
      SCOPED_TRACE(std::string(kind) + ": " + c.name);
      const PotentialField field(c.problem, s);
      const SceneCollision fcl(c.problem);
      const PlanResult r = planner->plan(field, fcl);
      ASSERT_EQ(r.status, PlanStatus::kOk) << toString(r.status);
      EXPECT_TRUE(r.path_free);
      EXPECT_TRUE(fcl.inReach(r.goal));
      // NLopt's constraint is FCL's clearance itself; A*'s goal keeps it to within a raster cell.
      EXPECT_GE(r.goal_clearance, s.clearance - (std::string(kind) == "astar" ? std::sqrt(2.0) * s.cell : 1e-9));
      std::cout << "[ measured ] " << kind << ", " << c.name << ": goal (" << r.goal.x << ", " << r.goal.y << ", "
                << r.goal.theta / kDeg << " deg), U " << r.goal_potential << ", clearance " << r.goal_clearance
                << " m, " << r.iterations << (std::string(kind) == "astar" ? " expansions, " : " evaluations, ")
                << r.seconds * 1e3 << " ms\n";
    }
  }
}

TEST(Planners, NloptGoalIsNoWorseThanTheGridOptimumPlusFivePercentOfTheRange) {
  PlannerSettings s;
  for (const Case& c : canonical()) {
    SCOPED_TRACE(c.name);
    const PotentialField field(c.problem, s);
    const SceneCollision fcl(c.problem);
    const PlanResult grid = AStarPlanner().plan(field, fcl);
    const PlanResult continuous = NloptPlanner().plan(field, fcl);
    ASSERT_EQ(grid.status, PlanStatus::kOk);
    ASSERT_EQ(continuous.status, PlanStatus::kOk);
    const double range = field.maximum() - field.minimum();
    EXPECT_LE(continuous.goal_potential, grid.goal_potential + 0.05 * range)
        << "nlopt " << continuous.goal_potential << " grid " << grid.goal_potential << " range " << range;
    // The value reported is the continuous potential at the goal.
    EXPECT_NEAR(continuous.goal_potential, field.potentialAt(continuous.goal), 1e-9);
  }
}

TEST(Planners, StatusesAndDeterminism) {
  PlannerSettings s;
  s.kind = "nlopt";
  PlanningProblem blocked = test::emptyTable();
  blocked.obstacle_points = {blocked.object.centre + Vec2(0.01, 0.0)};
  EXPECT_EQ(NloptPlanner().plan(PotentialField(blocked, s), SceneCollision(blocked)).status, PlanStatus::kStartInvalid);
  PlannerSettings quarter = s;
  quarter.theta_step_deg = 90.0;
  EXPECT_EQ(NloptPlanner().plan(PotentialField(test::cannotMove(), quarter), SceneCollision(test::cannotMove())).status,
            PlanStatus::kNoAdmissibleGoal);
  const PlanningProblem p = test::wallOnOneSide();
  const PotentialField field(p, s);
  const SceneCollision fcl(p);
  const PlanResult a = NloptPlanner().plan(field, fcl), b = NloptPlanner().plan(field, fcl);
  EXPECT_EQ(a.goal.x, b.goal.x);
  EXPECT_EQ(a.goal.y, b.goal.y);
  EXPECT_EQ(a.goal.theta, b.goal.theta);
  EXPECT_EQ(a.iterations, b.iterations);
  s.kind = "rrt";
  EXPECT_THROW(makePlanner(s), std::invalid_argument);
}

}  // namespace
}  // namespace tactex::planning
