#pragma once
// Multi-view pose refinement (refinement issue): the poses of N views of one rigid object (or scene)
// solved together as one Ceres problem, instead of chained pair by pair.
//
//   unknowns   T_world_view_k for every view (gauge: one view held fixed);
//   residuals  point-to-plane distances r = n_j . (T_w_i p - T_w_j q) (world frame; n_j, q in view j)
//              between every pair of views whose surfaces overlap (not only consecutive ones, so
//              loops close), under a robust loss, with correspondences re-estimated in an outer
//              loop (nearest neighbour within a gate, normals compatible);
//              optional relative-pose priors (the sequential estimates with their information
//              matrices): e = log(T_a_b_measured * T_a_b(estimate)^-1), cost e^T Lambda e.
//
// Each outer iteration linearises about the current poses: view k's parameter block is a twist
// (omega, v) with T_w_k = [R(omega) | v] * T_w_k^0, zero at the start of the iteration, so no
// parameterisation singularity is ever approached and the fixed view is simply a constant block.

#include <tactex/models/pose.hpp>

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace tactex::solvers {

/// One view: points and their unit normals in the view's own frame (NaN normal: the point is still a
/// source, never a target).
struct RefinementView {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
};

/// A measured relative pose: T_a_b maps view b's frame into view a's (a sequential tracking or
/// pairwise registration estimate). `information` is that of the twist xi (rotation first, then
/// translation, in view a's frame) with T_a_b_measured = exp(xi) * T_a_b: an ICP's J^T W J scaled
/// by 1 / sigma^2 (m^-2), for instance.
struct RelativePosePrior {
  int a = 0;
  int b = 1;
  Isometry3 T_a_b = Isometry3::Identity();
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Identity();
};

enum class RefinementLoss { kNone, kHuber, kCauchy };

struct MultiViewSettings {
  double max_correspondence_distance = 0.005;  // m: pairs farther apart (at the current poses) are not used
  double max_normal_angle_deg = 45.0;          // deg: pairs whose normals differ more are not used
  RefinementLoss loss = RefinementLoss::kHuber;
  double loss_scale = 0.001;                   // m: where the robust loss leaves the quadratic
  double point_sigma = 0.001;                  // m: a point-to-plane residual is divided by this (so the
                                               // priors' information in m^-2 weighs against it)
  int max_points_per_view = 2000;              // sources taken evenly from each view (targets: all points)
  int min_pair_correspondences = 50;           // fewer: the two views do not overlap (no residuals)
  int outer_iterations = 10;                   // correspondence re-estimations at most
  int solver_iterations = 20;                  // Levenberg-Marquardt iterations per outer iteration
  double translation_tolerance = 1e-6;         // m: stop once no pose moved more than this ...
  double rotation_tolerance = 1e-6;            // rad: ... and turned more than this in an outer iteration
  int fixed_view = 0;                          // the gauge
  std::string validate() const;                // "" when usable
};

enum class RefinementStatus {
  kOk,            // converged (poses stopped moving)
  kNotConverged,  // outer_iterations spent while poses still moved (poses are the last estimate)
  kDisconnected,  // some views share no residual with the fixed view's component: they keep their
                  // initial poses (see MultiViewResult::connected); the rest is refined
  kFailed,        // the solver failed or returned a non-finite pose (poses are the initial ones)
};
const char* toString(RefinementStatus status);

/// Residual statistics of one overlapping pair (i < j; both directions counted) at the final poses.
struct PairReport {
  int i = 0, j = 0;
  size_t correspondences = 0;
  double rmse_initial = 0.0;  // m, point-to-plane, at the initial poses (with their correspondences)
  double rmse_final = 0.0;    // m, at the final poses
};

struct MultiViewResult {
  RefinementStatus status = RefinementStatus::kFailed;
  std::vector<Isometry3> T_world_view;  // refined (the fixed view's unchanged)
  std::vector<bool> connected;          // per view: tied to the fixed view by residuals or priors
  std::vector<PairReport> pairs;        // overlapping pairs found in the last outer iteration
  int outer_iterations = 0;
  int solver_iterations = 0;            // summed over outer iterations
  double initial_cost = 0.0;            // Ceres cost of the first problem at its start
  double final_cost = 0.0;              // of the last problem at its end
  double seconds = 0.0;
};

/// Refines `T_world_view_initial` (one per view). Pairs are all view pairs unless `candidate_pairs`
/// (i, j) restricts them (an overlap graph). Misuse (settings that fail validate(), sizes that do not
/// match, prior indices out of range, non-finite poses) throws std::invalid_argument.
MultiViewResult refineMultiView(const std::vector<RefinementView>& views, const std::vector<Isometry3>& T_world_view_initial,
                                const std::vector<RelativePosePrior>& priors = {}, const MultiViewSettings& settings = {},
                                const std::vector<std::pair<int, int>>* candidate_pairs = nullptr);

/// The point-to-plane residuals of every overlapping pair at the given poses, without solving: for
/// each candidate pair (all pairs without `candidate_pairs`), correspondences found at these poses
/// exactly as refineMultiView finds them (gate, normal angle, sources per view), kept when at least
/// min_pair_correspondences; rmse_initial = rmse_final = the RMS at these poses. For comparing pose
/// sets (sequential, refined, a reference) by how well they make the views agree. Misuse throws as
/// refineMultiView does.
std::vector<PairReport> pairResiduals(const std::vector<RefinementView>& views, const std::vector<Isometry3>& T_world_view,
                                      const MultiViewSettings& settings = {},
                                      const std::vector<std::pair<int, int>>* candidate_pairs = nullptr);

/// RMS over all the pairs' residuals together (each pair weighted by its correspondences); 0 for none.
double pooledRmse(const std::vector<PairReport>& pairs);

}  // namespace tactex::solvers
