#pragma once
// A* over the configuration grid (thesis Sec. 4.1.2, Eq. 4.11-4.12, App. B.4), with the two
// corrections the equations need:
//  - one metric over (x, y, theta) in both the cost and the heuristic: Euclidean, theta scaled by the
//    footprint's radius r (a turn by dtheta moves the footprint's rim by r dtheta). Eq. 4.11 uses
//    the L1 distance of (x, y) alone while Eq. 4.12 includes theta, so the heuristic could exceed
//    the cost of a pure rotation;
//  - the potential shifted to be positive: an edge into c costs length * (U(c) - U_min + epsilon).
//    U can be negative (the attractive terms), and A* needs positive costs. Eq. 4.12's heuristic
//    becomes h(c) = epsilon * |c - c_goal| (the shifted potential at the goal, U_min, is epsilon),
//    admissible because every path is at least as long as the metric distance and every edge costs
//    at least epsilon per unit length.
// Neighbours: the 8 cells around in the same theta slice and the two neighbouring slices (theta
// wraps); only admissible cells are entered. The goal is the lowest potential among the cells
// connected to the start (a lower one in a pocket the object cannot get to is no goal).

#include <tactex/planning/planner.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace tactex::planning {

/// The graph A* searches, shared with the tests (which check the heuristic against exact costs).
class ConfigurationGraph {
 public:
  explicit ConfigurationGraph(const PotentialField& field);

  /// Neighbours of `node` with their edge lengths (metric units, m); returns how many (<= 10).
  int neighbours(size_t node, std::array<size_t, 10>& to, std::array<double, 10>& length) const;
  double cost(double length, size_t to) const { return length * shifted(to); }  // edge into `to`
  double heuristic(size_t node, size_t goal) const;
  double shifted(size_t node) const { return field_.potential(node) - field_.minimum() + epsilon_; }
  double rotationRadius() const { return radius_; }  // m per rad of theta

 private:
  const PotentialField& field_;
  double epsilon_;
  double radius_;
};

/// Per grid node: 1 where the configuration connects to `start` through admissible neighbours.
std::vector<std::uint8_t> connectedFrom(const PotentialField& field, size_t start);

/// A* from `start` to `goal` (grid nodes); false when the budget runs out first or no path exists.
bool searchPath(const PotentialField& field, size_t start, size_t goal, std::vector<size_t>& path, double& cost,
                long& expansions);

class AStarPlanner final : public PushPlanner {
 public:
  const char* name() const override { return "astar"; }
  PlanResult plan(const PotentialField& field, const SceneCollision& collision) const override;
};

}  // namespace tactex::planning
