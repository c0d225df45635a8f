// The NLopt planner (see nlopt_planner.hpp).
//
// Constraints (each <= 0 when satisfied):
//  - clearance: margin - FCL's signed distance of the footprint at c. Where the raster puts c more
//    than three cells from every inadmissible configuration, its clearance (conservatively reduced
//    by two cells) stands in for the FCL query, and where it puts c more than three cells deep in the
//    inadmissible region, that depth (less two cells) does: such points are clear, or blocked, by a
//    cell or more either way, and FCL decides every point that could be near the boundary;
//  - reach: the distance to the base within [reach.min, reach.max] (two constraints);
//  - connection: c must lie in a cell connected to the start's (through admissible cells), so that
//    a path exists; a goal beyond a wall is no goal.
// Local starts: the current pose, and the current pose moved by each of the four preferred shifts
// (+-d_2* along o_1 or +-d_1* along o_2, Eq. 4.8) turned by theta* (Eq. 4.10): the attraction is
// nearly flat at the current pose itself (its bumps are centred away from it), so COBYLA from there
// alone seldom finds them.

#include <tactex/planning/nlopt_planner.hpp>

#include <tactex/planning/astar.hpp>
#include <tactex/solvers/constrained_minimize.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace tactex::planning {

PlanResult NloptPlanner::plan(const PotentialField& field, const SceneCollision& collision) const {
  const auto t0 = std::chrono::steady_clock::now();
  const PlannerSettings& s = field.settings();
  PlanResult r;
  r.start = field.start();
  const auto finish = [&](PlanStatus status) { return finished(r, status, t0); };
  const double margin = s.clearance;
  const auto config = [](const std::vector<double>& x) { return Configuration{x[0], x[1], x[2]}; };
  int si = 0, sj = 0, sk = 0;
  if (!collision.admissible(r.start, margin) || !field.cellOf(r.start, si, sj, sk)) return finish(PlanStatus::kStartInvalid);
  const size_t start_node = field.index(si, sj, sk);
  const std::vector<std::uint8_t> connected = connectedFrom(field, start_node);

  const double cell = field.cell();
  const auto objective = [&](const std::vector<double>& x) { return field.potentialAt(config(x)); };
  const Reach& reach = collision.reach();
  const std::vector<std::function<double(const std::vector<double>&)>> constraints = {
      [&](const std::vector<double>& x) {
        const Configuration c = config(x);
        const double raster = field.clearanceAt(c);
        if (raster > 3.0 * cell) return margin - (raster + s.clearance - 2.0 * cell);
        const double depth = field.depthAt(c);
        if (depth > 3.0 * cell) return depth - 2.0 * cell;  // deep in what the raster rules out
        return margin - collision.signedDistance(c);
      },
      [&](const std::vector<double>& x) { return std::hypot(x[0] - reach.base.x(), x[1] - reach.base.y()) - reach.max; },
      [&](const std::vector<double>& x) { return reach.min - std::hypot(x[0] - reach.base.x(), x[1] - reach.base.y()); },
      [&](const std::vector<double>& x) {
        int i = 0, j = 0, k = 0;
        return field.cellOf(config(x), i, j, k) && connected[field.index(i, j, k)] ? -1.0 : 1.0;
      },
  };
  const Vec2 lo = field.origin();
  const Vec2 hi = lo + Vec2(field.nx(), field.ny()) * cell;
  const std::vector<double> lower = {lo.x(), lo.y(), -M_PI}, upper = {hi.x(), hi.y(), M_PI};
  std::vector<std::vector<double>> starts = {{r.start.x, r.start.y, r.start.theta}};
  const Footprint& f = field.footprint();
  const double theta_star = wrapAngle(s.theta_star_deg * M_PI / 180.0);
  for (const Vec2& shift : {Vec2(s.xi2 * f.l2 * f.o1), Vec2(-s.xi2 * f.l2 * f.o1), Vec2(s.xi1 * f.l1 * f.o2),
                            Vec2(-s.xi1 * f.l1 * f.o2)}) {
    const Vec2 p = f.centre + shift;
    starts.push_back({std::clamp(p.x(), lower[0], upper[0]), std::clamp(p.y(), lower[1], upper[1]), theta_star});
  }
  solvers::ConstrainedMinimizeSettings ms;
  ms.global_evaluations = s.nlopt_global_evaluations;
  ms.local_evaluations = s.nlopt_local_evaluations;
  ms.constraint_tolerance = 0.0;
  const double radius = std::max(f.radius, cell);
  const solvers::ConstrainedMinimizeResult m = solvers::minimizeConstrained(
      objective, constraints, lower, upper, starts, {2.0 * cell, 2.0 * cell, 2.0 * cell / radius}, ms);
  r.iterations = m.evaluations;
  if (m.status != solvers::MinimizeStatus::kOk) return finish(PlanStatus::kBudgetExhausted);
  r.goal = config(m.x);
  r.goal.theta = wrapAngle(r.goal.theta);
  r.goal_potential = m.value;
  // A goal within a cell and half a theta step of the start is no push (the grid's resolution).
  if (std::hypot(r.goal.x - r.start.x, r.goal.y - r.start.y) < cell &&
      std::abs(wrapAngle(r.goal.theta - r.start.theta)) < 0.5 * field.thetaStep())
    return finish(PlanStatus::kNoAdmissibleGoal);

  // The path: straight when FCL finds it free, else the grid's A* path to the goal's cell, then on.
  r.path = {r.start, r.goal};
  r.path_cost = m.value;
  checkPlan(collision, r);
  if (!r.path_free) {
    int gi = 0, gj = 0, gk = 0;
    field.cellOf(r.goal, gi, gj, gk);
    std::vector<size_t> nodes;
    long expansions = 0;
    double cost = 0.0;
    if (searchPath(field, start_node, field.index(gi, gj, gk), nodes, cost, expansions)) {
      r.path.clear();
      for (const size_t n : nodes) r.path.push_back(field.configurationOf(n));
      r.path.front() = r.start;
      r.path.push_back(r.goal);
      checkPlan(collision, r);
    }
  }
  return finish(PlanStatus::kOk);
}

std::unique_ptr<PushPlanner> makePlanner(const PlannerSettings& settings) {
  if (settings.kind == "astar") return std::make_unique<AStarPlanner>();
  if (settings.kind == "nlopt") return std::make_unique<NloptPlanner>();
  throw std::invalid_argument("makePlanner: unknown planner '" + settings.kind + "' (allowed: astar, nlopt)");
}

}  // namespace tactex::planning
