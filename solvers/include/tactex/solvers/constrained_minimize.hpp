#pragma once
// Bound- and inequality-constrained minimisation of a small derivative-free problem with NLopt: an
// optional global stage that takes nonlinear constraints (ORIG_DIRECT_L, deterministic), then COBYLA
// locally from each given start and from the global stage's best. Every stage stops at its
// evaluation budget (maxeval), so a run is deterministic.

#include <functional>
#include <string>
#include <vector>

namespace tactex::solvers {

struct ConstrainedMinimizeSettings {
  int global_evaluations = 600;  // ORIG_DIRECT_L evaluations (0: no global stage)
  int local_evaluations = 150;   // COBYLA evaluations per local start
  double constraint_tolerance = 1e-6;  // a point is feasible when every constraint is <= this
  std::string validate() const;
};

enum class MinimizeStatus {
  kOk,            // a feasible point was found
  kNoFeasible,    // no evaluated point satisfied the constraints
};

struct ConstrainedMinimizeResult {
  MinimizeStatus status = MinimizeStatus::kNoFeasible;
  std::vector<double> x;   // the best feasible point evaluated (empty without one)
  double value = 0.0;      // the objective there
  int evaluations = 0;     // objective evaluations over all stages
  int global_evaluations = 0;
  std::string stage;       // which stage found it: "start", "global", "local from start k", "local from global"
};

/// Minimises f(x) over lower <= x <= upper subject to g_i(x) <= 0, from `starts` (inside the bounds).
/// The best feasible point any stage evaluated is the answer. Misuse (sizes, bounds) throws
/// std::invalid_argument.
ConstrainedMinimizeResult minimizeConstrained(
    const std::function<double(const std::vector<double>&)>& objective,
    const std::vector<std::function<double(const std::vector<double>&)>>& constraints,
    const std::vector<double>& lower, const std::vector<double>& upper,
    const std::vector<std::vector<double>>& starts, const std::vector<double>& local_step,
    const ConstrainedMinimizeSettings& settings = {});

}  // namespace tactex::solvers
