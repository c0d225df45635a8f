// NLopt stages of minimizeConstrained (see the header). The objective and the constraints are
// wrapped so that every evaluation is counted and the best feasible point is kept whatever the
// stage returns (NLopt's own answer from COBYLA or DIRECT may be an infeasible last iterate).

#include <tactex/solvers/constrained_minimize.hpp>

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tactex::solvers {

std::string ConstrainedMinimizeSettings::validate() const {
  if (global_evaluations < 0) return "global_evaluations must be >= 0";
  if (local_evaluations < 1) return "local_evaluations must be >= 1";
  if (!(constraint_tolerance >= 0.0)) return "constraint_tolerance must be >= 0";
  return "";
}

namespace {

struct Tracker {
  const std::function<double(const std::vector<double>&)>* objective;
  const std::vector<std::function<double(const std::vector<double>&)>>* constraints;
  double tolerance;
  ConstrainedMinimizeResult* result;
  std::string stage;

  /// The objective at x, and the best feasible point updated (constraints evaluated here too).
  double evaluate(const std::vector<double>& x) {
    const double f = (*objective)(x);
    ++result->evaluations;
    if (!std::isfinite(f)) return std::numeric_limits<double>::max();
    if (result->status == MinimizeStatus::kOk && !(f < result->value)) return f;
    for (const auto& g : *constraints)
      if (!(g(x) <= tolerance)) return f;
    result->status = MinimizeStatus::kOk;
    result->x = x;
    result->value = f;
    result->stage = stage;
    return f;
  }
};

double objectiveThunk(const std::vector<double>& x, std::vector<double>& gradient, void* data) {
  (void)gradient;  // derivative-free algorithms only
  return static_cast<Tracker*>(data)->evaluate(x);
}

struct ConstraintData {
  const std::function<double(const std::vector<double>&)>* g;
};

double constraintThunk(const std::vector<double>& x, std::vector<double>& gradient, void* data) {
  (void)gradient;
  const double value = (*static_cast<ConstraintData*>(data)->g)(x);
  return std::isfinite(value) ? value : std::numeric_limits<double>::max();
}

void runStage(nlopt::algorithm algorithm, int evaluations, std::vector<double> x, const std::vector<double>& lower,
              const std::vector<double>& upper, const std::vector<double>* step, Tracker& tracker,
              std::vector<ConstraintData>& constraint_data) {
  nlopt::opt opt(algorithm, static_cast<unsigned>(x.size()));
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  opt.set_min_objective(objectiveThunk, &tracker);
  for (ConstraintData& d : constraint_data) opt.add_inequality_constraint(constraintThunk, &d, tracker.tolerance);
  opt.set_maxeval(evaluations);
  if (step) opt.set_initial_step(*step);
  double value = 0.0;
  try {
    opt.optimize(x, value);
  } catch (const nlopt::roundoff_limited&) {
    // Converged as far as floating point allows: the tracker kept the best point.
  } catch (const std::runtime_error&) {
    // NLOPT_FAILURE (e.g. a degenerate simplex): the tracker kept the best point so far.
  }
}

}  // namespace

ConstrainedMinimizeResult minimizeConstrained(
    const std::function<double(const std::vector<double>&)>& objective,
    const std::vector<std::function<double(const std::vector<double>&)>>& constraints,
    const std::vector<double>& lower, const std::vector<double>& upper,
    const std::vector<std::vector<double>>& starts, const std::vector<double>& local_step,
    const ConstrainedMinimizeSettings& settings) {
  if (const std::string p = settings.validate(); !p.empty()) throw std::invalid_argument("ConstrainedMinimizeSettings: " + p);
  const size_t n = lower.size();
  if (n == 0 || upper.size() != n || local_step.size() != n)
    throw std::invalid_argument("minimizeConstrained: bounds and step must have the same, non-zero size");
  for (size_t i = 0; i < n; ++i)
    if (!(lower[i] < upper[i]) || !(local_step[i] > 0.0))
      throw std::invalid_argument("minimizeConstrained: need lower < upper and positive steps");
  for (const auto& s : starts) {
    if (s.size() != n) throw std::invalid_argument("minimizeConstrained: a start has the wrong size");
    for (size_t i = 0; i < n; ++i)
      if (!(s[i] >= lower[i] && s[i] <= upper[i])) throw std::invalid_argument("minimizeConstrained: a start is out of bounds");
  }
  ConstrainedMinimizeResult result;
  Tracker tracker{&objective, &constraints, settings.constraint_tolerance, &result, "start"};
  std::vector<ConstraintData> constraint_data;
  for (const auto& g : constraints) constraint_data.push_back({&g});
  for (const auto& s : starts) tracker.evaluate(s);
  for (size_t k = 0; k < starts.size(); ++k) {
    tracker.stage = "local from start " + std::to_string(k);
    runStage(nlopt::LN_COBYLA, settings.local_evaluations, starts[k], lower, upper, &local_step, tracker, constraint_data);
  }
  if (settings.global_evaluations > 0) {
    tracker.stage = "global";
    const int before = result.evaluations;
    std::vector<double> middle(n);
    for (size_t i = 0; i < n; ++i) middle[i] = 0.5 * (lower[i] + upper[i]);
    // DIRECT's best (the tracker's best, if it came from this stage) seeds a local polish.
    const std::vector<double> best_before = result.x;
    runStage(nlopt::GN_ORIG_DIRECT_L, settings.global_evaluations, middle, lower, upper, nullptr, tracker, constraint_data);
    result.global_evaluations = result.evaluations - before;
    if (result.status == MinimizeStatus::kOk && result.x != best_before) {
      tracker.stage = "local from global";
      runStage(nlopt::LN_COBYLA, settings.local_evaluations, result.x, lower, upper, &local_step, tracker, constraint_data);
    }
  }
  return result;
}

}  // namespace tactex::solvers
