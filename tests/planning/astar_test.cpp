// A* over the configuration grid (thesis Sec. 4.1.2, Eq. 4.11-4.12 as corrected in astar.hpp) on the
// canonical problems, and its heuristic against exact costs-to-go.

#include "problems.hpp"

#include <tactex/planning/astar.hpp>
#include <tactex/planning/collision.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <random>

namespace tactex::planning {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// Every path step moves to a neighbouring admissible cell (8 in x, y or one theta step).
void expectValidPath(const PotentialField& field, const PlanResult& r) {
  ASSERT_GE(r.path.size(), 2u);
  for (size_t s = 0; s < r.path.size(); ++s) {
    int i = 0, j = 0, k = 0;
    ASSERT_TRUE(field.cellOf(r.path[s], i, j, k)) << s;
    EXPECT_TRUE(field.admissible(field.index(i, j, k))) << "step " << s;
    if (s == 0) continue;
    int pi = 0, pj = 0, pk = 0;
    field.cellOf(r.path[s - 1], pi, pj, pk);
    const int dk = std::min(std::abs(k - pk), field.ntheta() - std::abs(k - pk));
    const bool xy_step = std::abs(i - pi) <= 1 && std::abs(j - pj) <= 1 && dk == 0;
    const bool theta_step = i == pi && j == pj && dk == 1;
    EXPECT_TRUE(xy_step || theta_step) << "step " << s;
  }
  int gi = 0, gj = 0, gk = 0;
  field.cellOf(r.goal, gi, gj, gk);
  EXPECT_TRUE(field.admissible(field.index(gi, gj, gk)));
  EXPECT_NEAR(r.path.back().x, r.goal.x, 1e-12);
  EXPECT_NEAR(r.path.back().theta, r.goal.theta, 1e-12);
}

TEST(AStar, CanonicalProblemsGiveAdmissibleGoalsAndPaths) {
  const struct {
    const char* name;
    PlanningProblem problem;
  } cases[] = {{"empty table", test::emptyTable()},
               {"wall on one side", test::wallOnOneSide()},
               {"narrow passage", test::narrowPassage()},
               {"goal region out of reach", test::goalRegionOutOfReach()}};
  const PlannerSettings s;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const PotentialField field(c.problem, s);
    const SceneCollision fcl(c.problem);
    const PlanResult r = AStarPlanner().plan(field, fcl);
    ASSERT_EQ(r.status, PlanStatus::kOk) << toString(r.status);
    expectValidPath(field, r);
    // FCL: the path never overlaps anything, and the goal keeps the clearance to within the raster's
    // cell.
    EXPECT_TRUE(r.path_free);
    EXPECT_TRUE(fcl.pathFree(r.path, 0.0, 0.005));
    EXPECT_GE(fcl.signedDistance(r.goal), s.clearance - std::sqrt(2.0) * s.cell);
    EXPECT_LE(r.goal_potential, field.potential(field.index(0, 0, 0)) + 1e-9);
    const double reach = (Vec2(r.goal.x, r.goal.y) - c.problem.reach.base).norm();
    EXPECT_LE(reach, c.problem.reach.max + 1e-9);
    EXPECT_GE(reach, c.problem.reach.min - 1e-9);
    std::cout << "[ measured ] " << c.name << ": goal (" << r.goal.x << ", " << r.goal.y << ", "
              << r.goal.theta / kDeg << " deg), U " << r.goal_potential << ", " << r.path.size() << " steps, "
              << r.iterations << " expansions, " << r.seconds * 1e3 << " ms (field " << field.seconds() * 1e3 << " ms)\n";
  }
}

TEST(AStar, TheWallSideIsAvoidedAndTheNarrowPassageIsTakenOut) {
  const PlannerSettings s;
  {
    const PotentialField field(test::wallOnOneSide(), s);
    const PlanResult r = AStarPlanner().plan(field, SceneCollision(test::wallOnOneSide()));
    ASSERT_EQ(r.status, PlanStatus::kOk);
    for (const Configuration& c : r.path) EXPECT_LT(c.x, 0.09 - 0.01);  // never through the wall
    EXPECT_LT(r.goal.x, 0.0);  // away from it: more clearance
  }
  {
    const PotentialField field(test::narrowPassage(), s);
    const PlanResult r = AStarPlanner().plan(field, SceneCollision(test::narrowPassage()));
    ASSERT_EQ(r.status, PlanStatus::kOk);
    // Out of the pocket (x in [-0.09, 0.09], y in [-0.005, 0.105]) through its open -x side: the
    // path's cells are admissible, so it crosses no wall, and it passes the mouth.
    const bool goal_in_pocket = r.goal.x > -0.09 && r.goal.x < 0.09 && r.goal.y > -0.005 && r.goal.y < 0.105;
    EXPECT_FALSE(goal_in_pocket) << r.goal.x << ", " << r.goal.y;
    bool through_mouth = false;
    for (const Configuration& c : r.path) through_mouth |= c.x < -0.09 && c.y > -0.005 && c.y < 0.105;
    EXPECT_TRUE(through_mouth);
  }
}

TEST(AStar, StatusesForAnObjectThatCannotMoveAndAnInvalidStart) {
  const PlannerSettings s;
  PlannerSettings quarter_turns = s;
  quarter_turns.theta_step_deg = 90.0;
  const PotentialField stuck(test::cannotMove(), quarter_turns);
  {  // the start is admissible, and none of its neighbours is
    int i = 0, j = 0, k = 0;
    ASSERT_TRUE(stuck.cellOf(stuck.start(), i, j, k));
    ASSERT_TRUE(stuck.admissible(stuck.index(i, j, k)));
    std::array<size_t, 10> to{};
    std::array<double, 10> length{};
    ASSERT_EQ(ConfigurationGraph(stuck).neighbours(stuck.index(i, j, k), to, length), 0);
  }
  EXPECT_EQ(AStarPlanner().plan(stuck, SceneCollision(test::cannotMove())).status, PlanStatus::kNoAdmissibleGoal);
  PlanningProblem blocked = test::emptyTable();
  blocked.obstacle_points = {blocked.object.centre + Vec2(0.01, 0.0)};  // something under the object
  EXPECT_EQ(AStarPlanner().plan(PotentialField(blocked, s), SceneCollision(blocked)).status, PlanStatus::kStartInvalid);
  PlannerSettings tiny = s;
  tiny.max_expansions = 3;
  EXPECT_EQ(AStarPlanner().plan(PotentialField(test::emptyTable(), tiny), SceneCollision(test::emptyTable())).status,
            PlanStatus::kBudgetExhausted);
  EXPECT_STREQ(makePlanner(s)->name(), "astar");
}

// Exact cost-to-go by Dijkstra backwards from the goal (an edge a -> b costs length * shifted(b)),
// then h(a) <= cost(a) at every node, on random obstacle fields.
TEST(AStar, HeuristicNeverExceedsTheTrueCostOnRandomGrids) {
  std::mt19937 rng(17);
  PlannerSettings s;
  s.cell = 0.02;
  s.theta_step_deg = 30.0;
  for (int trial = 0; trial < 4; ++trial) {
    PlanningProblem p = test::emptyTable();
    std::uniform_real_distribution<double> ux(-0.6, 0.6), uy(-0.4, 0.4);
    for (int n = 0; n < 60; ++n) {
      const Vec2 q(ux(rng), uy(rng));
      if ((q - p.object.centre).norm() > 0.12) p.obstacle_points.push_back(q);
    }
    const PotentialField field(p, s);
    const ConfigurationGraph graph(field);
    const size_t goal = field.argmin();
    std::vector<double> cost(field.size(), std::numeric_limits<double>::infinity());
    using Entry = std::pair<double, size_t>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
    cost[goal] = 0.0;
    open.emplace(0.0, goal);
    std::array<size_t, 10> to{};
    std::array<double, 10> length{};
    while (!open.empty()) {
      const auto [c, b] = open.top();
      open.pop();
      if (c > cost[b]) continue;
      // The graph is symmetric in who neighbours whom; the edge a -> b costs length * shifted(b).
      const int n = graph.neighbours(b, to, length);
      for (int e = 0; e < n; ++e) {
        const size_t a = to[static_cast<size_t>(e)];
        const double via = c + graph.cost(length[static_cast<size_t>(e)], b);
        if (via < cost[a]) {
          cost[a] = via;
          open.emplace(via, a);
        }
      }
    }
    size_t checked = 0;
    for (size_t a = 0; a < field.size(); ++a) {
      if (!std::isfinite(cost[a])) continue;
      ++checked;
      ASSERT_LE(graph.heuristic(a, goal), cost[a] * (1.0 + 1e-12) + 1e-15) << "trial " << trial << " node " << a;
    }
    EXPECT_GT(checked, 1000u);
  }
}

}  // namespace
}  // namespace tactex::planning
