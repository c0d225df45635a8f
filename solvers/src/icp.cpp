// ICP after the thesis App. B.5 (Eq. (B.14); five steps: associate, estimate, apply, error, iterate)
// with the refinements of Sec. 3.2's use: a correspondence gate, robust weights (IRLS) and a
// point-to-plane metric (Chen & Medioni, "Object modelling by registration of multiple range images",
// 1992).
//
// Point-to-plane: Gauss-Newton. The increment xi = (omega, v) (rotation first) is left-multiplied,
// T <- exp(xi) T, so with p' = T p the linearised residual is
//   r(xi) = n . (p' + omega x p' + v - q) = r0 + (p' x n) . omega + n . v,   J = [(p' x n)^T, n^T],
// and each iteration solves (J^T W J) xi = -J^T W r, accumulated directly (a 6 x 6 and a 6-vector
// update per pair, no Jacobian stored).
// Point-to-point: the weighted closed form (Horn 1987 / Umeyama 1991 SVD, the thesis' "closed form
// using a SVD [5]"), an exact minimiser of the weighted Eq. (B.14) for the current pairs; its
// information matrix is the same J^T W J with J = [-[p']x, I].

#include <tactex/solvers/icp.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace tactex::solvers {

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

constexpr double kPi = 3.14159265358979323846;

// Smallest eigenvalue over largest of the information matrix normalised to be independent of units
// and of where the origin is (see degenerate()): below this the system has rank < 6. Well-posed
// shapes sit near 0.1 (the box of the tests, the bunny: 0.08-0.1); exactly sliding ones (plane,
// sphere) fall to the float round-off of the residuals, ~1e-8, or to 0.
constexpr double kDegenerateRatio = 1e-6;

/// IRLS weight of a residual of magnitude `r` (>= 0) for scale 1 / `inverse_k` (k > 0).
double robustWeight(RobustLoss loss, double r, double inverse_k) {
  const double u = r * inverse_k;
  switch (loss) {
    case RobustLoss::kNone:
      return 1.0;
    case RobustLoss::kHuber:
      return u <= 1.0 ? 1.0 : 1.0 / u;
    case RobustLoss::kTukey: {
      if (u >= 1.0) return 0.0;
      const double a = 1.0 - u * u;
      return a * a;
    }
    case RobustLoss::kCauchy:
      return 1.0 / (1.0 + u * u);
  }
  return 1.0;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

/// exp of the twist (omega, v) in SE(3) (rotation first).
Isometry3 expSe3(const Vector6d& xi) {
  const Eigen::Vector3d omega = xi.head<3>();
  const Eigen::Vector3d v = xi.tail<3>();
  const double theta = omega.norm();
  const Eigen::Matrix3d W = skew(omega);
  double a = 0.0, b = 0.0, c = 0.0;  // sin(t)/t, (1 - cos t)/t^2, (t - sin t)/t^3
  if (theta < 1e-4) {  // Taylor series: exact to double precision below 1e-4
    const double t2 = theta * theta;
    a = 1.0 - t2 / 6.0;
    b = 0.5 - t2 / 24.0;
    c = 1.0 / 6.0 - t2 / 120.0;
  } else {
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / (theta * theta);
    c = (theta - std::sin(theta)) / (theta * theta * theta);
  }
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::Matrix3d::Identity() + a * W + b * W * W;
  T.translation() = (Eigen::Matrix3d::Identity() + b * W + c * W * W) * v;
  return T;
}

/// Sums of one association pass at a fixed transform.
struct Pass {
  size_t pairs = 0;
  double squared_residuals = 0.0;  // unweighted, of the metric's residual
  double weight_sum = 0.0;
  // Point-to-plane: the normal equations.
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  // Point-to-point: weighted moments of the transformed source p' and the target q.
  Eigen::Vector3d sum_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_q = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_qp = Eigen::Matrix3d::Zero();  // sum w q p'^T
  Eigen::Matrix3d sum_pp = Eigen::Matrix3d::Zero();  // sum w p' p'^T
  double sum_p_squared = 0.0;  // sum w |p'|^2 (point-to-plane, for the degeneracy test's spread)
};

struct Problem {
  const std::vector<Eigen::Vector3f>& source;
  const CorrespondenceSearch& target;
  const IcpSettings& settings;
  const std::vector<Eigen::Vector3f>* source_normals;  // null unless the normal gate is on
  float max_distance;
  double loss_scale;
  float min_normal_cos;
  float stable_cap;  // m: the largest stable distance asked of the target (see associate)
};

/// What the last pass learnt about one source point's partner, for the next pass.
struct Partner {
  TargetPoint match;  // the last search's answer (match.index: the next search's hint)
  Eigen::Vector3f asked_at = Eigen::Vector3f::Zero();  // where that search was made
  Eigen::Vector3f previous = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());  // the
                      // point's position in the previous pass
  bool valid = false;  // `match` holds an answer
};

/// One association pass at T_target_source. `partners` (one per source point) carries each point's
/// last partner over passes and stages: the search starts from it (a hint), and is skipped while the
/// point has moved less than the answer's stable distance since it was asked (exact: the target
/// guarantees the same answer there). A stable distance is asked for (it costs a second-nearest
/// search) only for points that moved less than `problem.stable_cap` in the last pass: far from
/// convergence every point moves more than any margin, and the plain search is cheaper.
Pass associate(const Problem& problem, const Isometry3& T_target_source, std::vector<Partner>& partners) {
  const Eigen::Matrix3f R = T_target_source.linear().cast<float>();
  const Eigen::Vector3f t = T_target_source.translation().cast<float>();
  const bool plane = problem.settings.metric == IcpMetric::kPointToPlane;
  const RobustLoss loss = problem.settings.loss;
  const double inverse_k = 1.0 / problem.loss_scale;
  const float max_sq = problem.max_distance * problem.max_distance;
  const float stable_cap_sq = problem.stable_cap * problem.stable_cap;
  Pass pass;
  std::int32_t last_found = -1;  // the latest partner searched in this pass
  const size_t n = problem.source.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& s = problem.source[i];
    if (!s.allFinite()) continue;
    const Eigen::Vector3f p = R * s + t;
    Partner& partner = partners[i];
    const float moved_last_sq = (p - partner.previous).squaredNorm();  // NaN on the first pass
    partner.previous = p;
    // Reuse the answer while the point stays inside its stable ball (float round-off kept out of it).
    const float reach = partner.match.stable_distance - 1e-6f * p.cwiseAbs().maxCoeff();
    if (partner.valid && reach > 0.0f && (p - partner.asked_at).squaredNorm() < reach * reach) {
      partner.match.squared_distance = (p - partner.match.point).squaredNorm();
      if (!(partner.match.squared_distance <= max_sq)) continue;  // the nearest point is beyond the gate
    } else {
      // A stable distance pays when the point moves little: when it moved less than the cap in the
      // last pass. (Also skipping it for near ties, which outrun their tiny margin again and again,
      // measured slower: their second-nearest search is short.) The ball asked for is the last
      // move plus 10 um: Gauss-Newton's steps shrink, so that holds the partner over the next pass
      // and usually the rest, and the second-nearest search (to d1 + 2 cap) stays short (on the
      // bunny benchmark 6.0 ms instead of 6.4 ms with the cap at a twentieth of the gate).
      const float cap = moved_last_sq < stable_cap_sq
                            ? std::min(problem.stable_cap, std::sqrt(moved_last_sq) + 1e-5f)
                            : 0.0f;
      // Without a partner of its own (the first pass), the last point's partner: scans and
      // downsampled clouds keep neighbours in order, so it is usually a few millimetres away.
      const std::int32_t hint = partner.match.index >= 0 ? partner.match.index : last_found;
      partner.valid = problem.target.findNear(p, problem.max_distance, hint, cap, partner.match);
      partner.asked_at = p;
      if (!partner.valid) {
        partner.match.index = -1;
        continue;
      }
      last_found = partner.match.index;
    }
    const TargetPoint& match = partner.match;
    if (problem.source_normals != nullptr) {
      const Eigen::Vector3f ns = R * (*problem.source_normals)[i];
      if (!(ns.dot(match.normal) >= problem.min_normal_cos)) continue;  // NaN normals fail too
    }
    const Eigen::Vector3d pd = p.cast<double>();
    if (plane) {
      // Residual and Jacobian in float (relative error ~1e-7 of each term), summed in double.
      const Eigen::Vector3f& nf = match.normal;
      if (!nf.allFinite()) continue;
      const float rf = (p - match.point).dot(nf);
      Eigen::Matrix<float, 6, 1> Jf;
      Jf.head<3>() = p.cross(nf);
      Jf.tail<3>() = nf;
      const auto r = static_cast<double>(rf);
      const double w = robustWeight(loss, std::abs(r), inverse_k);
      const Vector6d J = Jf.cast<double>();
      const Vector6d wJ = w * J;
      pass.H.noalias() += wJ * J.transpose();  // full 6 x 6: packet math beats the triangle's loops
      pass.g.noalias() += wJ * r;
      pass.sum_p += w * pd;
      pass.sum_p_squared += w * pd.squaredNorm();
      pass.squared_residuals += r * r;
      pass.weight_sum += w;
    } else {
      const Eigen::Vector3d qd = match.point.cast<double>();
      const double r2 = (pd - qd).squaredNorm();
      const double w = robustWeight(loss, std::sqrt(r2), inverse_k);
      pass.sum_p += w * pd;
      pass.sum_q += w * qd;
      pass.sum_qp += w * qd * pd.transpose();
      pass.sum_pp += w * pd * pd.transpose();
      pass.squared_residuals += r2;
      pass.weight_sum += w;
    }
    ++pass.pairs;
  }
  return pass;
}

/// J^T W J of the pass (rotation first, then translation).
Matrix6d information(const Pass& pass, IcpMetric metric) {
  if (metric == IcpMetric::kPointToPlane) return pass.H;
  // sum w J^T J with J = [-[p]x, I]: [[tr(S) I - S, [sum w p]x], [-[sum w p]x, sum w I]], S = sum w p p^T.
  Matrix6d H;
  H.topLeftCorner<3, 3>() = pass.sum_pp.trace() * Eigen::Matrix3d::Identity() - pass.sum_pp;
  H.topRightCorner<3, 3>() = skew(pass.sum_p);
  H.bottomLeftCorner<3, 3>() = -skew(pass.sum_p);
  H.bottomRightCorner<3, 3>() = pass.weight_sum * Eigen::Matrix3d::Identity();
  return H;
}

/// The twist directions (rotation first) a planar constraint leaves: a turn about n and the two
/// translations across it, orthonormal columns; empty (0 x 0) for a free motion.
Eigen::MatrixXd motionBasis(const Eigen::Vector3d& planar_normal) {
  if (planar_normal.isZero(0.0)) return {};
  const Eigen::Vector3d n = planar_normal.normalized();
  const Eigen::Vector3d e1 = n.unitOrthogonal();
  const Eigen::Vector3d e2 = n.cross(e1);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(6, 3);
  B.block<3, 1>(0, 0) = n;
  B.block<3, 1>(3, 1) = e1;
  B.block<3, 1>(3, 2) = e2;
  return B;
}

/// True when the point-to-plane system H (restricted to `basis` when not empty) has rank < 6 (< 3). H is first moved to the (weighted) centroid c
/// of the pairs (the adjoint of a translation by -c: rotations about c, so where the origin lies does
/// not couple rotation and translation) and its rotation rows and columns scaled by the RMS spread L
/// of the pairs about c (rad -> m of motion at the spread), so all six directions have the same units
/// and a good geometry has eigenvalues of the same order (at most sum w). A sliding direction (plane,
/// sphere, cylinder axis, surface of revolution) then shows as an eigenvalue orders of magnitude
/// below the largest.
bool degenerate(const Pass& pass, const Matrix6d& H, const Eigen::MatrixXd& basis) {
  if (!(pass.weight_sum > 0.0) || !H.allFinite()) return true;
  const Eigen::Vector3d c = pass.sum_p / pass.weight_sum;
  const double spread_sq = pass.sum_p_squared / pass.weight_sum - c.squaredNorm();
  if (!(spread_sq > 0.0)) return true;  // all pairs at one point
  // The motion omega x p + v of a twist about the origin equals omega x (p - c) + v_c about c when
  // v = v_c + c x omega: xi = A xi_c with A = [[I, 0], [[c]x, I]], so H_c = A^T H A.
  Matrix6d A = Matrix6d::Identity();
  A.bottomLeftCorner<3, 3>() = skew(c);
  const double L = std::sqrt(spread_sq);
  Vector6d scale;
  scale << 1.0 / L, 1.0 / L, 1.0 / L, 1.0, 1.0, 1.0;
  const Matrix6d Hc = scale.asDiagonal() * (A.transpose() * H * A) * scale.asDiagonal();
  const auto rankDeficient = [](const auto& eigen) {
    if (eigen.info() != Eigen::Success) return true;
    const double largest = eigen.eigenvalues()[eigen.eigenvalues().size() - 1];
    return !(largest > 0.0) || !(eigen.eigenvalues()[0] > kDegenerateRatio * largest);
  };
  if (basis.size() == 0) return rankDeficient(Eigen::SelfAdjointEigenSolver<Matrix6d>(Hc, Eigen::EigenvaluesOnly));
  // A planar subspace (turns about n, slides across it) maps onto itself under A and the scaling.
  const Eigen::Matrix3d Hr = basis.transpose() * Hc * basis;
  return rankDeficient(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Hr, Eigen::EigenvaluesOnly));
}

/// Weighted closed-form rigid fit p' -> q (Umeyama 1991 without scale); false if degenerate.
bool pointToPointStep(const Pass& pass, Isometry3& step) {
  if (!(pass.weight_sum > 0.0)) return false;
  const double W = pass.weight_sum;
  const Eigen::Vector3d mp = pass.sum_p / W;
  const Eigen::Vector3d mq = pass.sum_q / W;
  const Eigen::Matrix3d C = pass.sum_qp - W * mq * mp.transpose();  // sum w (q - mq)(p - mp)^T
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d V = svd.matrixV();
  Eigen::Vector3d d(1.0, 1.0, (U * V.transpose()).determinant() < 0.0 ? -1.0 : 1.0);
  step = Isometry3::Identity();
  step.linear() = U * d.asDiagonal() * V.transpose();
  step.translation() = mq - step.linear() * mp;
  return step.matrix().allFinite();
}

}  // namespace

std::string IcpSettings::validate() const {
  if (metric != IcpMetric::kPointToPoint && metric != IcpMetric::kPointToPlane) return "unknown metric";
  if (loss != RobustLoss::kNone && loss != RobustLoss::kHuber && loss != RobustLoss::kTukey &&
      loss != RobustLoss::kCauchy)
    return "unknown robust loss";
  if (!(std::isfinite(max_correspondence_distance) && max_correspondence_distance > 0.0))
    return "max_correspondence_distance must be positive and finite";
  if (!(std::isfinite(loss_scale) && loss_scale >= 0.0)) return "loss_scale must be finite and not negative";
  if (max_iterations < 1) return "max_iterations must be at least 1";
  if (!(std::isfinite(damping) && damping >= 0.0)) return "damping must be finite and not negative";
  if (!(relative_cost_tolerance >= 0.0 && relative_cost_tolerance < 1.0))
    return "relative_cost_tolerance must be in [0, 1)";
  if (!(std::isfinite(translation_tolerance) && translation_tolerance >= 0.0))
    return "translation_tolerance must be finite and not negative";
  if (!(std::isfinite(rotation_tolerance) && rotation_tolerance >= 0.0))
    return "rotation_tolerance must be finite and not negative";
  if (min_correspondences < 3) return "min_correspondences must be at least 3";
  if (!(max_normal_angle_deg >= 0.0 && max_normal_angle_deg <= 180.0))
    return "max_normal_angle_deg must be in [0, 180]";
  if (!planar_normal.allFinite()) return "planar_normal must be finite";
  if (!planar_normal.isZero(0.0) && metric != IcpMetric::kPointToPlane)
    return "planar_normal needs the point-to-plane metric";
  return "";
}

const char* toString(IcpStatus status) {
  switch (status) {
    case IcpStatus::kOk:
      return "ok";
    case IcpStatus::kTooFewPoints:
      return "too few points";
    case IcpStatus::kNotConverged:
      return "not converged";
    case IcpStatus::kDiverged:
      return "diverged";
  }
  return "unknown";
}

namespace {

/// Checks what alignIcp documents as misuse; throws std::invalid_argument.
void checkInputs(const std::vector<Eigen::Vector3f>& source, const CorrespondenceSearch& target,
                 const Isometry3& T_initial, const IcpSettings& settings,
                 const std::vector<Eigen::Vector3f>* source_normals) {
  const std::string problem_text = settings.validate();
  if (!problem_text.empty()) throw std::invalid_argument("alignIcp: " + problem_text);
  if (source_normals != nullptr && source_normals->size() != source.size())
    throw std::invalid_argument("alignIcp: " + std::to_string(source_normals->size()) + " source normals for " +
                                std::to_string(source.size()) + " points");
  if (settings.metric == IcpMetric::kPointToPlane && !target.hasNormals())
    throw std::invalid_argument("alignIcp: point-to-plane needs a target with normals");
  if (settings.max_normal_angle_deg > 0.0 && source_normals != nullptr && !target.hasNormals())
    throw std::invalid_argument("alignIcp: max_normal_angle_deg needs a target with normals");
  if (!T_initial.matrix().allFinite()) throw std::invalid_argument("alignIcp: T_initial is not finite");
}

size_t finiteCount(const std::vector<Eigen::Vector3f>& points) {
  size_t finite = 0;
  for (const auto& p : points) finite += p.allFinite() ? 1 : 0;
  return finite;
}

Problem makeProblem(const std::vector<Eigen::Vector3f>& source, const CorrespondenceSearch& target,
                    const IcpSettings& settings, const std::vector<Eigen::Vector3f>* source_normals) {
  const bool normal_gate = settings.max_normal_angle_deg > 0.0 && source_normals != nullptr;
  return {source,
          target,
          settings,
          normal_gate ? source_normals : nullptr,
          static_cast<float>(settings.max_correspondence_distance),
          settings.loss_scale > 0.0 ? settings.loss_scale : settings.max_correspondence_distance / 3.0,
          static_cast<float>(std::cos(settings.max_normal_angle_deg * kPi / 180.0)),
          // A twentieth of the gate: on the bunny's 2 mm spacing the margins are ~0.25 mm, and
          // near convergence the points move by micrometres per iteration.
          static_cast<float>(settings.max_correspondence_distance / 20.0)};
}

/// The iterations of one alignIcp from `T`; fills status, T_target_source and iterations.
void iterate(const Problem& problem, const Isometry3& T_initial, std::vector<Partner>& partners,
             IcpResult& result) {
  const IcpSettings& settings = problem.settings;
  const auto min_pairs = static_cast<size_t>(settings.min_correspondences);
  const Eigen::MatrixXd basis = motionBasis(settings.planar_normal);
  IcpStatus status = IcpStatus::kNotConverged;
  Isometry3 T = T_initial;
  Isometry3 previous_step = Isometry3::Identity();
  double previous_cost = 0.0;
  result.iterations = 0;
  for (int iteration = 0; iteration < settings.max_iterations; ++iteration) {
    const Pass pass = associate(problem, T, partners);  // step 1: associate (and weigh)
    if (pass.pairs < min_pairs) {
      status = IcpStatus::kTooFewPoints;
      break;
    }
    Isometry3 step;  // step 2: estimate
    if (settings.metric == IcpMetric::kPointToPlane && basis.size() == 0) {
      Matrix6d H = pass.H;
      if (settings.damping > 0.0) {  // Levenberg-Marquardt style: a degenerate direction gets no step
        H.diagonal().array() += settings.damping * H.trace() / 6.0;
      } else if (degenerate(pass, pass.H, basis)) {
        status = IcpStatus::kDiverged;
        break;
      }
      const Eigen::LDLT<Matrix6d> ldlt(H);
      const Vector6d xi = -ldlt.solve(pass.g);
      if (ldlt.info() != Eigen::Success || !xi.allFinite()) {
        status = IcpStatus::kDiverged;
        break;
      }
      step = expSe3(xi);
    } else if (settings.metric == IcpMetric::kPointToPlane) {
      // Planar: xi = B zeta, so the normal equations become (B^T H B) zeta = -B^T g (3 x 3).
      Eigen::Matrix3d H = basis.transpose() * pass.H * basis;
      if (settings.damping > 0.0) {
        H.diagonal().array() += settings.damping * H.trace() / 3.0;
      } else if (degenerate(pass, pass.H, basis)) {
        status = IcpStatus::kDiverged;
        break;
      }
      const Eigen::LDLT<Eigen::Matrix3d> ldlt(H);
      const Eigen::Vector3d zeta = -ldlt.solve(basis.transpose() * pass.g);
      const Vector6d xi = basis * zeta;
      if (ldlt.info() != Eigen::Success || !xi.allFinite()) {
        status = IcpStatus::kDiverged;
        break;
      }
      step = expSe3(xi);
    } else if (!pointToPointStep(pass, step)) {
      status = IcpStatus::kDiverged;
      break;
    }
    T = step * T;  // step 3: apply (left-multiplied: the step acts in the target frame)
    // Keep the rotation orthonormal against round-off over many iterations.
    T.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
    result.iterations = iteration + 1;
    // Steps 4-5: stop when the update is below the tolerances, or when it undoes the previous one:
    // a two-cycle between two correspondence sets (a point trading partners back and forth, seen on
    // the bunny as +-4e-6 rad for ever) is as much a fixed point as a zero update.
    const auto small = [&](const Isometry3& motion) {
      return motion.translation().norm() < settings.translation_tolerance &&
             Eigen::AngleAxisd(motion.linear()).angle() < settings.rotation_tolerance;
    };
    if (small(step) || (iteration > 0 && small(step * previous_step))) {
      status = IcpStatus::kOk;
      break;
    }
    // Or when the mean squared residual of the pairs has stopped changing (Open3D's relative RMSE
    // criterion): below the noise, steps only follow re-association.
    const double cost = pass.pairs > 0 ? pass.squared_residuals / static_cast<double>(pass.pairs) : 0.0;
    if (settings.relative_cost_tolerance > 0.0 && iteration > 0 &&
        std::abs(cost - previous_cost) <= settings.relative_cost_tolerance * previous_cost) {
      status = IcpStatus::kOk;
      break;
    }
    previous_cost = cost;
    previous_step = step;
  }
  result.T_target_source = T;
  result.status = status;
}

/// Correspondences, residual and information at the result's final transform.
void evaluate(const Problem& problem, size_t finite, std::vector<Partner>& partners, IcpResult& result) {
  const Pass pass = associate(problem, result.T_target_source, partners);
  result.correspondences = pass.pairs;
  result.fitness = static_cast<double>(pass.pairs) / static_cast<double>(finite);
  result.inlier_rmse = pass.pairs > 0 ? std::sqrt(pass.squared_residuals / static_cast<double>(pass.pairs)) : 0.0;
  result.information = information(pass, problem.settings.metric);
  if (result.status != IcpStatus::kDiverged && pass.pairs < static_cast<size_t>(problem.settings.min_correspondences))
    result.status = IcpStatus::kTooFewPoints;
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

IcpResult alignIcp(const std::vector<Eigen::Vector3f>& source, const CorrespondenceSearch& target,
                   const Isometry3& T_initial, const IcpSettings& settings,
                   const std::vector<Eigen::Vector3f>* source_normals) {
  return alignIcpMultiScale(source, target, T_initial, {settings.max_correspondence_distance}, settings, source_normals);
}

IcpResult alignIcpMultiScale(const std::vector<Eigen::Vector3f>& source, const CorrespondenceSearch& target,
                             const Isometry3& T_initial, const std::vector<double>& max_distances,
                             const IcpSettings& settings, const std::vector<Eigen::Vector3f>* source_normals) {
  const auto start = std::chrono::steady_clock::now();
  if (max_distances.empty()) throw std::invalid_argument("alignIcpMultiScale: no distances given");
  std::vector<IcpSettings> stages(max_distances.size(), settings);
  for (size_t k = 0; k < stages.size(); ++k) {
    stages[k].max_correspondence_distance = max_distances[k];  // loss_scale 0 follows it
    checkInputs(source, target, T_initial, stages[k], source_normals);
  }
  IcpResult result;
  result.T_target_source = T_initial;
  const size_t finite = finiteCount(source);
  if (finite < static_cast<size_t>(settings.min_correspondences)) {
    result.status = IcpStatus::kTooFewPoints;
    result.seconds = secondsSince(start);
    return result;
  }
  // Stage after stage (alignIcp is the one-stage case); the partners carry over from stage to stage
  // (hints and reuse, see associate), and only the last stage (or one that stops the schedule)
  // evaluates its end.
  std::vector<Partner> partners(source.size());
  int iterations = 0;
  for (size_t k = 0; k < stages.size(); ++k) {
    const Problem problem = makeProblem(source, target, stages[k], source_normals);
    iterate(problem, result.T_target_source, partners, result);
    iterations += result.iterations;
    const bool stop = result.status == IcpStatus::kTooFewPoints || result.status == IcpStatus::kDiverged;
    if (stop || k + 1 == stages.size()) {
      evaluate(problem, finite, partners, result);
      break;
    }
  }
  result.iterations = iterations;
  result.seconds = secondsSince(start);
  return result;
}

}  // namespace tactex::solvers
