// Multi-view pose refinement: see multiview_refinement.hpp for the problem, multiview_costs.hpp for
// the residuals.

#include <tactex/solvers/multiview_refinement.hpp>

#include <tactex/solvers/correspondence.hpp>

#include "multiview_costs.hpp"

#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

namespace tactex::solvers {

std::string MultiViewSettings::validate() const {
  if (!(std::isfinite(max_correspondence_distance) && max_correspondence_distance > 0.0))
    return "max_correspondence_distance must be positive and finite";
  if (!(max_normal_angle_deg >= 0.0 && max_normal_angle_deg <= 180.0)) return "max_normal_angle_deg must be in [0, 180]";
  if (loss != RefinementLoss::kNone && loss != RefinementLoss::kHuber && loss != RefinementLoss::kCauchy)
    return "unknown loss";
  if (!(std::isfinite(loss_scale) && loss_scale > 0.0)) return "loss_scale must be positive and finite";
  if (!(std::isfinite(point_sigma) && point_sigma > 0.0)) return "point_sigma must be positive and finite";
  if (max_points_per_view < 1) return "max_points_per_view must be at least 1";
  if (min_pair_correspondences < 6) return "min_pair_correspondences must be at least 6";
  if (outer_iterations < 1 || solver_iterations < 1) return "outer_iterations and solver_iterations must be at least 1";
  if (!(translation_tolerance >= 0.0 && rotation_tolerance >= 0.0)) return "tolerances must not be negative";
  if (fixed_view < 0) return "fixed_view must not be negative";
  return "";
}

const char* toString(RefinementStatus status) {
  switch (status) {
    case RefinementStatus::kOk:
      return "ok";
    case RefinementStatus::kNotConverged:
      return "not converged";
    case RefinementStatus::kDisconnected:
      return "disconnected";
    case RefinementStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

constexpr double kPi = 3.14159265358979323846;

/// One correspondence: source point index in view i, target point index in view j.
struct Match {
  std::uint32_t source, target;
};

struct PairMatches {
  int i = 0, j = 0;
  std::vector<Match> i_to_j, j_to_i;
  size_t size() const { return i_to_j.size() + j_to_i.size(); }
};

int findRoot(std::vector<int>& parent, int k) {
  while (parent[static_cast<size_t>(k)] != k) k = parent[static_cast<size_t>(k)] = parent[static_cast<size_t>(parent[static_cast<size_t>(k)])];
  return k;
}

void checkInputs(const std::vector<RefinementView>& views, const std::vector<Isometry3>& poses,
                 const std::vector<RelativePosePrior>& priors, const MultiViewSettings& settings,
                 const std::vector<std::pair<int, int>>* pairs) {
  const std::string problem = settings.validate();
  if (!problem.empty()) throw std::invalid_argument("refineMultiView: " + problem);
  if (poses.size() != views.size())
    throw std::invalid_argument("refineMultiView: " + std::to_string(poses.size()) + " poses for " +
                                std::to_string(views.size()) + " views");
  const auto n = static_cast<int>(views.size());
  if (n > 0 && settings.fixed_view >= n) throw std::invalid_argument("refineMultiView: fixed_view out of range");
  for (size_t k = 0; k < views.size(); ++k) {
    if (views[k].normals.size() != views[k].points.size())
      throw std::invalid_argument("refineMultiView: view " + std::to_string(k) + " has " +
                                  std::to_string(views[k].normals.size()) + " normals for " +
                                  std::to_string(views[k].points.size()) + " points");
    if (!poses[k].matrix().allFinite()) throw std::invalid_argument("refineMultiView: pose " + std::to_string(k) + " is not finite");
  }
  for (const RelativePosePrior& p : priors) {
    if (p.a < 0 || p.b < 0 || p.a >= n || p.b >= n || p.a == p.b)
      throw std::invalid_argument("refineMultiView: prior between views " + std::to_string(p.a) + " and " +
                                  std::to_string(p.b) + " of " + std::to_string(n));
    if (!p.T_a_b.matrix().allFinite() || !p.information.allFinite())
      throw std::invalid_argument("refineMultiView: a prior is not finite");
  }
  if (pairs)
    for (const auto& [i, j] : *pairs)
      if (i < 0 || j < 0 || i >= n || j >= n || i == j)
        throw std::invalid_argument("refineMultiView: candidate pair (" + std::to_string(i) + ", " + std::to_string(j) + ")");
}

/// Point-to-plane distance (m) of view a's point s against view b's point t, at the given poses.
double planeDistance(const RefinementView& a, std::uint32_t s, const Isometry3& T_w_a, const RefinementView& b,
                     std::uint32_t t, const Isometry3& T_w_b) {
  const Vec3 p = T_w_a * a.points[s].cast<double>();
  const Vec3 q = T_w_b * b.points[t].cast<double>();
  const Vec3 n = T_w_b.linear() * b.normals[t].cast<double>();
  return n.dot(p - q);
}

class Refiner {
 public:
  Refiner(const std::vector<RefinementView>& views, const MultiViewSettings& settings) : views_(views), settings_(settings) {
    const auto gate = static_cast<float>(settings.max_correspondence_distance);
    for (const RefinementView& v : views) {
      // Targets: points with a normal.
      std::vector<Eigen::Vector3f> points, normals;
      std::vector<std::uint32_t> index;
      for (size_t k = 0; k < v.points.size(); ++k)
        if (v.points[k].allFinite() && v.normals[k].allFinite()) {
          points.push_back(v.points[k]);
          normals.push_back(v.normals[k]);
          index.push_back(static_cast<std::uint32_t>(k));
        }
      target_index_.push_back(std::move(index));
      targets_.push_back(std::make_unique<NearestNeighborTarget>(std::move(points), std::move(normals), gate));
      // Sources: finite points, evenly strided down to max_points_per_view.
      std::vector<std::uint32_t> finite;
      for (size_t k = 0; k < v.points.size(); ++k)
        if (v.points[k].allFinite()) finite.push_back(static_cast<std::uint32_t>(k));
      std::vector<std::uint32_t> sources;
      const size_t cap = static_cast<size_t>(settings.max_points_per_view);
      if (finite.size() <= cap) {
        sources = std::move(finite);
      } else {
        for (size_t k = 0; k < cap; ++k) sources.push_back(finite[k * finite.size() / cap]);
      }
      sources_.push_back(std::move(sources));
    }
  }

  /// Correspondences of view i's sources in view j at the given poses.
  std::vector<Match> match(int i, int j, const std::vector<Isometry3>& T) const {
    const Eigen::Isometry3f T_j_i = (T[static_cast<size_t>(j)].inverse() * T[static_cast<size_t>(i)]).cast<float>();
    const float gate = static_cast<float>(settings_.max_correspondence_distance);
    const float min_cos = static_cast<float>(std::cos(settings_.max_normal_angle_deg * kPi / 180.0));
    const RefinementView& a = views_[static_cast<size_t>(i)];
    std::vector<Match> out;
    TargetPoint hit;
    for (const std::uint32_t s : sources_[static_cast<size_t>(i)]) {
      if (!targets_[static_cast<size_t>(j)]->find(T_j_i * a.points[s], gate, hit)) continue;
      if (a.normals[s].allFinite() && !((T_j_i.linear() * a.normals[s]).dot(hit.normal) >= min_cos)) continue;
      out.push_back({s, target_index_[static_cast<size_t>(j)][static_cast<size_t>(hit.index)]});
    }
    return out;
  }

  double rmse(const PairMatches& m, const std::vector<Isometry3>& T) const {
    double sum = 0.0;
    const auto add = [&](int a, int b, const std::vector<Match>& matches) {
      for (const Match& x : matches) {
        const double r = planeDistance(views_[static_cast<size_t>(a)], x.source, T[static_cast<size_t>(a)],
                                       views_[static_cast<size_t>(b)], x.target, T[static_cast<size_t>(b)]);
        sum += r * r;
      }
    };
    add(m.i, m.j, m.i_to_j);
    add(m.j, m.i, m.j_to_i);
    return m.size() ? std::sqrt(sum / static_cast<double>(m.size())) : 0.0;
  }

  const RefinementView& view(int k) const { return views_[static_cast<size_t>(k)]; }

 private:
  const std::vector<RefinementView>& views_;
  const MultiViewSettings& settings_;
  std::vector<std::unique_ptr<NearestNeighborTarget>> targets_;
  std::vector<std::vector<std::uint32_t>> target_index_;  // per view: tree index -> point index
  std::vector<std::vector<std::uint32_t>> sources_;
};

std::unique_ptr<ceres::LossFunction> makeLoss(const MultiViewSettings& s) {
  const double scale = s.loss_scale / s.point_sigma;  // in residual units
  switch (s.loss) {
    case RefinementLoss::kNone:
      return nullptr;
    case RefinementLoss::kHuber:
      return std::make_unique<ceres::HuberLoss>(scale);
    case RefinementLoss::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(scale);
  }
  return nullptr;
}

/// L^T with Lambda = L L^T (Lambda made symmetric; a tiny ridge keeps a semi-definite one usable).
Matrix6d sqrtInformationTransposed(const Matrix6d& information) {
  Matrix6d S = 0.5 * (information + information.transpose());
  const double ridge = 1e-12 * std::max(1.0, S.diagonal().cwiseAbs().maxCoeff());
  S.diagonal().array() += ridge;
  const Eigen::LLT<Matrix6d> llt(S);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("refineMultiView: a prior's information is not positive semi-definite");
  return llt.matrixL().transpose();
}

/// The candidate pairs as (i < j), sorted and unique; every pair without candidates.
std::vector<std::pair<int, int>> pairList(int n, const std::vector<std::pair<int, int>>* candidate_pairs) {
  std::vector<std::pair<int, int>> pairs;
  if (candidate_pairs) {
    for (auto [i, j] : *candidate_pairs) pairs.emplace_back(std::min(i, j), std::max(i, j));
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  } else {
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) pairs.emplace_back(i, j);
  }
  return pairs;
}

double seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

MultiViewResult refineMultiView(const std::vector<RefinementView>& views, const std::vector<Isometry3>& T_world_view_initial,
                                const std::vector<RelativePosePrior>& priors, const MultiViewSettings& settings,
                                const std::vector<std::pair<int, int>>* candidate_pairs) {
  const auto start = std::chrono::steady_clock::now();
  checkInputs(views, T_world_view_initial, priors, settings, candidate_pairs);
  MultiViewResult result;
  result.T_world_view = T_world_view_initial;
  const auto n = static_cast<int>(views.size());
  result.connected.assign(views.size(), false);
  if (n < 2) {
    if (n == 1) result.connected[0] = true;
    result.status = n == 1 ? RefinementStatus::kOk : RefinementStatus::kDisconnected;
    result.seconds = seconds(start);
    return result;
  }
  const std::vector<std::pair<int, int>> pairs = pairList(n, candidate_pairs);
  std::vector<Matrix6d> prior_sqrt;
  for (const RelativePosePrior& p : priors) prior_sqrt.push_back(sqrtInformationTransposed(p.information));

  const Refiner refiner(views, settings);
  const std::unique_ptr<ceres::LossFunction> loss = makeLoss(settings);
  std::vector<Isometry3>& T = result.T_world_view;
  std::vector<PairMatches> initial_matches, last_matches;
  bool converged = false;
  for (int outer = 0; outer < settings.outer_iterations && !converged; ++outer) {
    // 1. Correspondences at the current poses, both directions of every candidate pair.
    std::vector<PairMatches> overlapping;
    for (const auto& [i, j] : pairs) {
      PairMatches m;
      m.i = i, m.j = j;
      m.i_to_j = refiner.match(i, j, T);
      m.j_to_i = refiner.match(j, i, T);
      if (m.size() >= static_cast<size_t>(settings.min_pair_correspondences)) overlapping.push_back(std::move(m));
    }
    if (outer == 0) initial_matches = overlapping;
    // 2. The views tied to the fixed one (pairs and priors); only those enter the problem.
    std::vector<int> parent(static_cast<size_t>(n));
    std::iota(parent.begin(), parent.end(), 0);
    for (const PairMatches& m : overlapping) parent[static_cast<size_t>(findRoot(parent, m.i))] = findRoot(parent, m.j);
    for (const RelativePosePrior& p : priors) parent[static_cast<size_t>(findRoot(parent, p.a))] = findRoot(parent, p.b);
    const int root = findRoot(parent, settings.fixed_view);
    for (int k = 0; k < n; ++k) result.connected[static_cast<size_t>(k)] = findRoot(parent, k) == root;
    const auto tied = [&](int k) { return result.connected[static_cast<size_t>(k)]; };

    // 3. The problem about the current poses.
    std::vector<std::array<double, 6>> xi(static_cast<size_t>(n), std::array<double, 6>{});
    ceres::Problem::Options problem_options;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    const double inverse_sigma = 1.0 / settings.point_sigma;
    size_t residuals = 0;
    for (const PairMatches& m : overlapping) {
      if (!tied(m.i)) continue;
      const auto add = [&](int a, int b, const std::vector<Match>& matches) {
        const Isometry3& T_a = T[static_cast<size_t>(a)];
        const Isometry3& T_b = T[static_cast<size_t>(b)];
        for (const Match& x : matches) {
          const Vec3 P = T_a * refiner.view(a).points[x.source].cast<double>();
          const Vec3 Q = T_b * refiner.view(b).points[x.target].cast<double>();
          const Vec3 N = T_b.linear() * refiner.view(b).normals[x.target].cast<double>();
          problem.AddResidualBlock(detail::PointToPlaneAnalyticCost::Create(P, Q, N, inverse_sigma), loss.get(),
                                   xi[static_cast<size_t>(a)].data(), xi[static_cast<size_t>(b)].data());
          ++residuals;
        }
      };
      add(m.i, m.j, m.i_to_j);
      add(m.j, m.i, m.j_to_i);
    }
    for (size_t k = 0; k < priors.size(); ++k) {
      const RelativePosePrior& p = priors[k];
      if (!tied(p.a)) continue;
      problem.AddResidualBlock(detail::RelativePoseCost::Create(T[static_cast<size_t>(p.a)], T[static_cast<size_t>(p.b)], p.T_a_b, prior_sqrt[k]),
                               nullptr, xi[static_cast<size_t>(p.a)].data(), xi[static_cast<size_t>(p.b)].data());
      ++residuals;
    }
    if (residuals == 0) break;  // nothing overlaps: poses stay
    if (problem.HasParameterBlock(xi[static_cast<size_t>(settings.fixed_view)].data()))
      problem.SetParameterBlockConstant(xi[static_cast<size_t>(settings.fixed_view)].data());

    ceres::Solver::Options options;
    // 6 N unknowns but 1e4-1e5 residuals: a dense Jacobian would cost rows x (6 N)^2 per iteration, the
    // sparse normal equations only the non-zeros (12 per residual).
    options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    options.max_num_iterations = settings.solver_iterations;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    options.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (outer == 0) result.initial_cost = summary.initial_cost;
    result.final_cost = summary.final_cost;
    result.solver_iterations += static_cast<int>(summary.iterations.size());
    result.outer_iterations = outer + 1;
    if (!summary.IsSolutionUsable()) {
      result.status = RefinementStatus::kFailed;
      result.T_world_view = T_world_view_initial;
      result.seconds = seconds(start);
      return result;
    }
    // 4. Apply the updates; converged once none moves a pose beyond the tolerances.
    double max_translation = 0.0, max_rotation = 0.0;
    for (int k = 0; k < n; ++k) {
      const std::array<double, 6>& d = xi[static_cast<size_t>(k)];
      const Isometry3 updated = detail::applyTwist(d.data(), T[static_cast<size_t>(k)]);
      if (!updated.matrix().allFinite()) {
        result.status = RefinementStatus::kFailed;
        result.T_world_view = T_world_view_initial;
        result.seconds = seconds(start);
        return result;
      }
      max_rotation = std::max(max_rotation, Eigen::Vector3d(d[0], d[1], d[2]).norm());
      max_translation = std::max(max_translation, (updated.translation() - T[static_cast<size_t>(k)].translation()).norm());
      T[static_cast<size_t>(k)] = updated;
      T[static_cast<size_t>(k)].linear() = Eigen::Quaterniond(updated.linear()).normalized().toRotationMatrix();
    }
    converged = max_translation <= settings.translation_tolerance && max_rotation <= settings.rotation_tolerance;
    last_matches = std::move(overlapping);
  }
  // The pairs' residuals at the final poses (with the last iteration's correspondences) and at the
  // initial ones (with the first iteration's).
  for (const PairMatches& m : last_matches) {
    PairReport r;
    r.i = m.i, r.j = m.j;
    r.correspondences = m.size();
    r.rmse_final = refiner.rmse(m, T);
    r.rmse_initial = r.rmse_final;
    for (const PairMatches& m0 : initial_matches)
      if (m0.i == m.i && m0.j == m.j) r.rmse_initial = refiner.rmse(m0, T_world_view_initial);
    result.pairs.push_back(r);
  }
  const bool all = std::all_of(result.connected.begin(), result.connected.end(), [](bool c) { return c; });
  result.status = !all ? RefinementStatus::kDisconnected : converged ? RefinementStatus::kOk : RefinementStatus::kNotConverged;
  result.seconds = seconds(start);
  return result;
}

std::vector<PairReport> pairResiduals(const std::vector<RefinementView>& views, const std::vector<Isometry3>& T_world_view,
                                      const MultiViewSettings& settings, const std::vector<std::pair<int, int>>* candidate_pairs) {
  checkInputs(views, T_world_view, {}, settings, candidate_pairs);
  const Refiner refiner(views, settings);
  std::vector<PairReport> out;
  for (const auto& [i, j] : pairList(static_cast<int>(views.size()), candidate_pairs)) {
    PairMatches m;
    m.i = i, m.j = j;
    m.i_to_j = refiner.match(i, j, T_world_view);
    m.j_to_i = refiner.match(j, i, T_world_view);
    if (m.size() < static_cast<size_t>(settings.min_pair_correspondences)) continue;
    PairReport r;
    r.i = i, r.j = j;
    r.correspondences = m.size();
    r.rmse_initial = r.rmse_final = refiner.rmse(m, T_world_view);
    out.push_back(r);
  }
  return out;
}

double pooledRmse(const std::vector<PairReport>& pairs) {
  double sum = 0.0, count = 0.0;
  for (const PairReport& p : pairs) {
    sum += p.rmse_final * p.rmse_final * static_cast<double>(p.correspondences);
    count += static_cast<double>(p.correspondences);
  }
  return count > 0.0 ? std::sqrt(sum / count) : 0.0;
}

}  // namespace tactex::solvers
