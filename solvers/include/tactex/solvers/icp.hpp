#pragma once
// Rigid registration by iterative closest points (thesis App. B.5, Sec. 3.2): Gauss-Newton on the
// 6x6 normal equations with iteratively reweighted robust losses, point-to-point or point-to-plane.
//
// Why Gauss-Newton and not Ceres here: one ICP iteration is a 6-parameter problem over thousands of
// residuals that is re-associated every iteration; forming J^T W J (6x6) and J^T W r directly costs a
// few flops per correspondence and allocates nothing, while a Ceres problem would be rebuilt each
// iteration (residual blocks, evaluators, a dense QR/Cholesky it does not need). Ceres is used where
// its generality pays: the multi-view refinement over all change sets (refinement issue).

#include <tactex/solvers/correspondence.hpp>

#include <tactex/models/pose.hpp>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace tactex::solvers {

enum class IcpMetric {
  kPointToPoint,  // thesis Eq. (B.14): sum |T p - q|^2
  kPointToPlane,  // sum ((T p - q) . n_q)^2, n_q the target normal (Chen & Medioni)
};

enum class RobustLoss {
  kNone,    // plain least squares
  kHuber,   // quadratic within `loss_scale`, linear beyond
  kTukey,   // Tukey's biweight: zero weight beyond `loss_scale`
  kCauchy,  // w = 1 / (1 + (r / loss_scale)^2)
};

struct IcpSettings {
  IcpMetric metric = IcpMetric::kPointToPlane;
  RobustLoss loss = RobustLoss::kTukey;
  double loss_scale = 0.0;                  // m; 0: one third of max_correspondence_distance
  double max_correspondence_distance = 0.01;  // m: farther pairs are not correspondences
  int max_iterations = 30;
  double translation_tolerance = 1e-6;      // m: converged when the last update moved less ...
  double rotation_tolerance = 1e-6;         // rad: ... and rotated less than these
  double relative_cost_tolerance = 0.0;     // > 0: also converged when the pairs' mean squared residual
                                            // changes by at most this fraction between iterations
  int min_correspondences = 20;             // fewer: status kTooFewPoints
  double damping = 0.0;                     // > 0: point-to-plane steps solve (H + damping * trace(H) / 6 * I):
                                            // a degenerate system (all pairs on one plane, a cylinder) then
                                            // takes a step that leaves its sliding directions alone instead
                                            // of ending kDiverged (coarse stages far from the answer)
  double max_normal_angle_deg = 0.0;        // deg; > 0 and source normals given: reject pairs whose
                                            // normals differ more (after transforming the source's)
  Eigen::Vector3d planar_normal = Eigen::Vector3d::Zero();  // (target frame) non-zero: point-to-plane
                                            // steps only turn about this direction and translate across
                                            // it, the 3 degrees of freedom of an object sliding on a
                                            // support plane with this normal (any length; 0: all six)

  std::string validate() const;  // "" when usable
};

enum class IcpStatus {
  kOk,             // converged (updates below the tolerances, or two updates in a row cancelling:
                   // a two-cycle between correspondence sets)
  kTooFewPoints,   // source smaller than min_correspondences, or too few correspondences found
  kNotConverged,   // max_iterations reached while still moving
  kDiverged,       // non-finite update or a degenerate system (rank below 6 for point-to-plane)
};
const char* toString(IcpStatus status);

struct IcpResult {
  IcpStatus status = IcpStatus::kTooFewPoints;
  Isometry3 T_target_source = Isometry3::Identity();  // maps source points onto the target
  int iterations = 0;
  size_t correspondences = 0;   // at the final transform, within max_correspondence_distance
  double fitness = 0.0;         // correspondences / finite source points
  double inlier_rmse = 0.0;     // m, RMS of the metric's residual over the final correspondences
  double seconds = 0.0;
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();  // J^T W J at the end
                                // (rotation first, then translation, in the target frame): the
                                // curvature; its smallest eigenvalue shows sliding (degenerate) directions
};

/// Aligns `source` (points, and normals when given: same size, for max_normal_angle_deg) to `target`
/// from `T_initial`. Misuse (settings that fail validate(), normals of the wrong size) throws
/// std::invalid_argument; non-finite source points are skipped.
IcpResult alignIcp(const std::vector<Eigen::Vector3f>& source, const CorrespondenceSearch& target,
                   const Isometry3& T_initial, const IcpSettings& settings = {},
                   const std::vector<Eigen::Vector3f>* source_normals = nullptr);

/// Coarse to fine: runs alignIcp once per distance in `max_distances` (each stage starting where the
/// previous ended, loss_scale following each stage's distance when settings.loss_scale is 0). The
/// result is the last stage's, with iterations and seconds summed over the stages; a stage that ends
/// kTooFewPoints or kDiverged stops the schedule and gives its status.
IcpResult alignIcpMultiScale(const std::vector<Eigen::Vector3f>& source, const CorrespondenceSearch& target,
                             const Isometry3& T_initial, const std::vector<double>& max_distances,
                             const IcpSettings& settings = {},
                             const std::vector<Eigen::Vector3f>* source_normals = nullptr);

}  // namespace tactex::solvers
