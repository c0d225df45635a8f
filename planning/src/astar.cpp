// A* over the configuration grid: see astar.hpp for the cost and heuristic (thesis Eq. 4.11-4.12 as
// corrected there).

#include <tactex/planning/astar.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <stdexcept>
#include <utility>

namespace tactex::planning {

ConfigurationGraph::ConfigurationGraph(const PotentialField& field)
    : field_(field),
      epsilon_(field.settings().astar_epsilon),
      radius_(std::max(field.footprint().radius, field.cell())) {}

int ConfigurationGraph::neighbours(size_t node, std::array<size_t, 10>& to, std::array<double, 10>& length) const {
  const size_t nx = static_cast<size_t>(field_.nx()), ny = static_cast<size_t>(field_.ny());
  const int i = static_cast<int>(node % nx), j = static_cast<int>((node / nx) % ny);
  const int k = static_cast<int>(node / (nx * ny));
  int n = 0;
  const double cell = field_.cell();
  for (int dj = -1; dj <= 1; ++dj)
    for (int di = -1; di <= 1; ++di) {
      if ((di == 0 && dj == 0) || !field_.contains(i + di, j + dj)) continue;
      const size_t m = field_.index(i + di, j + dj, k);
      if (!field_.admissible(m)) continue;
      to[static_cast<size_t>(n)] = m;
      length[static_cast<size_t>(n)] = (di != 0 && dj != 0) ? cell * std::sqrt(2.0) : cell;
      ++n;
    }
  const int nt = field_.ntheta();
  if (nt > 1) {
    for (const int dk : {-1, 1}) {
      const int kk = ((k + dk) % nt + nt) % nt;
      if (nt == 2 && dk == 1) break;  // both neighbours are the same slice
      const size_t m = field_.index(i, j, kk);
      if (!field_.admissible(m)) continue;
      to[static_cast<size_t>(n)] = m;
      length[static_cast<size_t>(n)] = radius_ * field_.thetaStep();
      ++n;
    }
  }
  return n;
}

double ConfigurationGraph::heuristic(size_t node, size_t goal) const {
  const size_t nx = static_cast<size_t>(field_.nx()), ny = static_cast<size_t>(field_.ny());
  const auto coords = [&](size_t n) {
    return std::array<long, 3>{static_cast<long>(n % nx), static_cast<long>((n / nx) % ny), static_cast<long>(n / (nx * ny))};
  };
  const auto a = coords(node), b = coords(goal);
  const double dx = field_.cell() * static_cast<double>(a[0] - b[0]);
  const double dy = field_.cell() * static_cast<double>(a[1] - b[1]);
  long dk = std::labs(a[2] - b[2]);
  dk = std::min(dk, static_cast<long>(field_.ntheta()) - dk);
  const double dr = radius_ * field_.thetaStep() * static_cast<double>(dk);
  return epsilon_ * std::sqrt(dx * dx + dy * dy + dr * dr);  // Eq. 4.12, corrected (astar.hpp)
}

const char* toString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kStartInvalid:
      return "start_invalid";
    case PlanStatus::kNoAdmissibleGoal:
      return "no_admissible_goal";
    case PlanStatus::kBudgetExhausted:
      return "budget_exhausted";
  }
  return "unknown";
}

std::vector<std::uint8_t> connectedFrom(const PotentialField& field, size_t start) {
  const ConfigurationGraph graph(field);
  std::array<size_t, 10> to{};
  std::array<double, 10> length{};
  std::vector<std::uint8_t> seen(field.size(), 0);
  if (!field.admissible(start)) return seen;
  std::vector<size_t> stack{start};
  seen[start] = 1;
  while (!stack.empty()) {
    const size_t node = stack.back();
    stack.pop_back();
    const int n = graph.neighbours(node, to, length);
    for (int e = 0; e < n; ++e) {
      const size_t m = to[static_cast<size_t>(e)];
      if (!seen[m]) {
        seen[m] = 1;
        stack.push_back(m);
      }
    }
  }
  return seen;
}

bool searchPath(const PotentialField& field, size_t start, size_t goal, std::vector<size_t>& path, double& cost,
                long& expansions) {
  const ConfigurationGraph graph(field);
  std::array<size_t, 10> to{};
  std::array<double, 10> length{};
  std::vector<double> g(field.size(), std::numeric_limits<double>::infinity());
  std::vector<std::int32_t> parent(field.size(), -1);
  std::vector<std::uint8_t> closed(field.size(), 0);
  using Entry = std::pair<double, size_t>;  // (f, node): ties broken by the node index
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  g[start] = 0.0;
  open.emplace(graph.heuristic(start, goal), start);
  const long budget = field.settings().max_expansions;
  expansions = 0;
  while (!open.empty()) {
    const size_t node = open.top().second;
    open.pop();
    if (closed[node]) continue;
    closed[node] = 1;
    if (node == goal) {
      path.clear();
      for (std::int64_t n = static_cast<std::int64_t>(goal); n >= 0; n = parent[static_cast<size_t>(n)])
        path.push_back(static_cast<size_t>(n));
      std::reverse(path.begin(), path.end());
      cost = g[goal];
      return true;
    }
    if (++expansions > budget) return false;
    const int n = graph.neighbours(node, to, length);
    for (int e = 0; e < n; ++e) {
      const size_t m = to[static_cast<size_t>(e)];
      if (closed[m]) continue;
      const double candidate = g[node] + graph.cost(length[static_cast<size_t>(e)], m);  // Eq. 4.11, corrected
      if (candidate < g[m]) {
        g[m] = candidate;
        parent[m] = static_cast<std::int32_t>(node);
        open.emplace(candidate + graph.heuristic(m, goal), m);  // Eq. 4.12, corrected
      }
    }
  }
  return false;
}

PlanResult AStarPlanner::plan(const PotentialField& field, const SceneCollision& collision) const {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r;
  r.start = field.start();
  const auto finish = [&](PlanStatus status) { return finished(r, status, t0); };
  if (!field.hasAdmissible()) return finish(PlanStatus::kNoAdmissibleGoal);
  int si = 0, sj = 0, sk = 0;
  if (!field.cellOf(field.start(), si, sj, sk)) return finish(PlanStatus::kStartInvalid);
  const size_t start = field.index(si, sj, sk);
  if (!field.admissible(start)) return finish(PlanStatus::kStartInvalid);
  // The goal (thesis Sec. 4.1.2: the configuration of lowest potential) among the configurations
  // the start connects to: a lower one in a pocket the object cannot get to is no goal.
  const std::vector<std::uint8_t> connected = connectedFrom(field, start);
  size_t goal = start;
  for (size_t n = 0; n < field.size(); ++n)
    if (connected[n] && field.potential(n) < field.potential(goal)) goal = n;
  if (goal == start) return finish(PlanStatus::kNoAdmissibleGoal);  // nowhere better to go
  r.goal = field.configurationOf(goal);
  r.goal_potential = field.potential(goal);
  std::vector<size_t> nodes;
  if (!searchPath(field, start, goal, nodes, r.path_cost, r.iterations)) return finish(PlanStatus::kBudgetExhausted);
  for (const size_t n : nodes) r.path.push_back(field.configurationOf(n));
  r.path.front() = r.start;  // the exact start, not its cell's centre
  checkPlan(collision, r);
  return finish(PlanStatus::kOk);
}

PlanResult finished(PlanResult result, PlanStatus status, std::chrono::steady_clock::time_point start) {
  result.status = status;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void checkPlan(const SceneCollision& collision, PlanResult& result) {
  result.path_free = collision.pathFree(result.path, 0.0, 0.005);
  result.goal_clearance = collision.signedDistance(result.goal);
}

}  // namespace tactex::planning
