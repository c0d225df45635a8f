// Superquadric fitting (rock paper Sec. 3.2): Levenberg-Marquardt over semi-axes, exponents and pose
// of rock paper Eq. (6) (or Solina & Bajcsy's variant, "Recovery of parametric models from range
// images: the case for superquadrics with global deformations", PAMI 1990), bounded in Ceres.
//
// Parameters of a run (see detail::SuperquadricParameters): a, e, and the pose update (omega, t) on
// the right of the start frame, T_world_sq = T_world_start [R(omega) | t]. The points are moved into
// the start frame once, q = T_world_start^-1 p, so the rotation stays near zero (no angle-axis
// wrap-around) and translations are of the size of the rock.
//
// Residual of one point (derivation of the analytic Jacobian; automatic differentiation of
// residualOf below gives the same, checked in the tests):
//   P = R(omega)^T (q - t)                                         the point in the superquadric frame
//   q_x = (P_x / a1)^2 + eps (same for y, z; eps keeps the logarithms finite at 0)
//   A_x = q_x^(1/e2), A_y = q_y^(1/e2), A = A_x + A_y  (= |X/a1|^(2/e2) + |Y/a2|^(2/e2))
//   G = A^(e2/e1), H = q_z^(1/e1), F = G + H              rock paper Eq. (5)
//   dF/dq_x = G A_x / (e1 A q_x), dF/dq_y = G A_y / (e1 A q_y), dF/dq_z = H / (e1 q_z)
//   dq_x/dP_x = 2 P_x / a1^2, dq_x/da1 = -2 (P_x / a1)^2 / a1
//   dF/de1 = -(G e2 ln A + H ln q_z) / e1^2
//   dF/de2 = G (ln A / e1 - (A_x ln q_x + A_y ln q_y) / (e1 e2 A))
//   with g = dF/dP:  dF/dt = -(R g)^T,  dF/domega = (J_l(omega) (g x P))^T
//     (R(omega + delta)^T d = P + [P]_x J_l(omega)^T delta to first order, and g^T [P]_x = (g x P)^T)
//   kPaper, rock paper Eq. (6):  r = F - 1,                     dr = dF
//   kSolinaBajcsy:  r = s (F^e1 - 1), s = sqrt(a1 a2 a3 / V0),  dr = s e1 F^(e1 - 1) dF
//     + (dr/de1 += s F^e1 ln F) + (dr/da_k += r / (2 a_k))
//   kRadial:  r = n (1 - F^(-e1/2)), n = |P| = |q - t| (the rotation keeps lengths; F scales as
//     s^(2/e1) along the ray from the centre, which meets the surface at s = F^(-e1/2)),
//     dr = n (e1/2) F^(-e1/2 - 1) dF + (dr/de1 += n (1/2) ln F F^(-e1/2))
//     + (dr/dt += -((q - t) / n) (1 - F^(-e1/2)))
// V0 (the start's a1 a2 a3) only rescales the cost to be dimensionless: the minimiser is unchanged.
//
// Speed (2,000 points in a few milliseconds): a residual block holds 128 points, evaluated together
// with vectorised log and exp, the rotation once per block, and the logarithms and powers kept for
// the Jacobian evaluation that follows an accepted step at the same parameters; the projected line
// search on the bounds is off (see solve). The automatic-differentiation path
// (settings.analytic_jacobian = false) has one block per point.
// Several starts (the axis permutations of the moment ellipsoid) compete on a subsample; only the
// winner is run on all points.

#include <tactex/solvers/superquadric_fit.hpp>

#include "multiview_costs.hpp"  // detail::leftJacobianSO3
#include "superquadric_residuals.hpp"

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <ceres/problem.h>
#include <ceres/rotation.h>
#include <ceres/solver.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

namespace tactex::solvers {

namespace {

// Added to (X / a1)^2 etc.: every logarithm is finite (at X = 0 too), and F >= 1e-9^(2 / e1) > 0, so
// ln F and F^e1 are too; the change of F is below 1e-9 (at e = 2) where a coordinate is 0, nil elsewhere.
constexpr double kEpsilon = 1e-18;

/// One point's residual for any scalar (automatic differentiation): the definitions as they read,
/// rock paper Eq. (5) and Eq. (6) or Solina & Bajcsy's.
template <typename T>
T residualOf(const T* a, const T* e, const T* omega, const T* t, const Vec3& q, SuperquadricError error,
             double inverse_volume) {
  using std::exp;
  using std::log;
  using std::sqrt;
  const T d[3] = {T(q.x()) - t[0], T(q.y()) - t[1], T(q.z()) - t[2]};
  const T minus_omega[3] = {-omega[0], -omega[1], -omega[2]};
  T P[3];
  ceres::AngleAxisRotatePoint(minus_omega, d, P);  // R(omega)^T d
  const T eps(kEpsilon);
  const T x = P[0] / a[0], y = P[1] / a[1], z = P[2] / a[2];
  const T A = exp(log(x * x + eps) / e[1]) + exp(log(y * y + eps) / e[1]);
  const T F = exp(e[1] / e[0] * log(A)) + exp(log(z * z + eps) / e[0]);  // rock paper Eq. (5)
  if (error == SuperquadricError::kPaper) return F - T(1.0);            // rock paper Eq. (6)
  if (error == SuperquadricError::kRadial) {  // the distance along the ray from the centre
    const T n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + eps);
    return n * (T(1.0) - exp(-e[0] / T(2.0) * log(F)));
  }
  return sqrt(a[0] * a[1] * a[2] * T(inverse_volume)) * (exp(e[0] * log(F)) - T(1.0));
}

/// residualOf as a Ceres functor, one residual block per point (settings.analytic_jacobian = false).
struct PointResidual {
  PointResidual(const Vec3& q, SuperquadricError error, double inverse_volume)
      : q_(q), error_(error), inverse_volume_(inverse_volume) {}

  template <typename T>
  bool operator()(const T* a, const T* e, const T* omega, const T* t, T* residual) const {
    residual[0] = residualOf(a, e, omega, t, q_, error_, inverse_volume_);
    return true;
  }

  static ceres::CostFunction* Create(const Vec3& q, SuperquadricError error, double inverse_volume) {
    return new ceres::AutoDiffCostFunction<PointResidual, 1, 3, 2, 3, 3>(new PointResidual(q, error, inverse_volume));
  }

 private:
  Vec3 q_;
  SuperquadricError error_;
  double inverse_volume_;
};

// The points are split into blocks of at most kChunk, one residual block (and cost function) each,
// evaluated with Eigen arrays (vectorised log and exp) that stay in L1. Measured on 2,000 points: one
// block for all was 30% slower (its n x 11 Jacobian buffers, 176 KB, and large arrays came fresh from
// the system and were page-faulted anew in every solve), and so were blocks holding their arrays in
// place (14 KB objects) rather than in small heap pieces.
constexpr Eigen::Index kChunk = 128;
using ChunkArray = Eigen::Array<double, Eigen::Dynamic, 1, Eigen::ColMajor, kChunk, 1>;
using ChunkJacobian = Eigen::Array<double, Eigen::Dynamic, 11, Eigen::ColMajor, kChunk, 11>;  // a, e, omega, t

constexpr std::array<int, 4> kBlockSizes = {3, 2, 3, 3};    // a, e, omega, t
constexpr std::array<int, 4> kBlockOffsets = {0, 3, 5, 8};  // in the 11 parameters

/// Up to kChunk points in one residual block, with the analytic Jacobian (see the derivation at the
/// top). The logarithms and powers (8-10 per point, most of the work) are kept from one evaluation
/// to the next at the same parameters: Ceres evaluates the residuals at a candidate and, once it
/// accepts it, the Jacobian there. Not for concurrent evaluations (the solver runs on one thread).
class SuperquadricCost final : public ceres::CostFunction {
 public:
  /// Points q[begin, begin + count), count <= kChunk.
  SuperquadricCost(const std::vector<Vec3>& q, size_t begin, size_t count, SuperquadricError error,
                   double inverse_volume)
      : error_(error), inverse_volume_(inverse_volume) {
    const auto m = static_cast<Eigen::Index>(count);
    for (Eigen::ArrayXd* v : {&X_, &Y_, &Z_, &lx_, &ly_, &lz_, &Ax_, &Ay_, &lA_, &G_, &H_, &lF_, &Fe_}) v->resize(m);
    for (Eigen::Index i = 0; i < m; ++i) {
      const Vec3& p = q[begin + static_cast<size_t>(i)];
      X_[i] = p.x(), Y_[i] = p.y(), Z_[i] = p.z();
    }
    set_num_residuals(static_cast<int>(m));
    *mutable_parameter_block_sizes() = {kBlockSizes.begin(), kBlockSizes.end()};
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* a = parameters[0];
    const double* e = parameters[1];
    const double* t = parameters[3];
    std::array<double, 11> at{};
    for (size_t b = 0; b < kBlockSizes.size(); ++b)
      for (int k = 0; k < kBlockSizes[b]; ++k) at[static_cast<size_t>(kBlockOffsets[b] + k)] = parameters[b][k];
    const bool reuse = cached_ && at == cached_at_;
    cached_ = false;  // until this evaluation has filled the cache
    const bool paper = error_ == SuperquadricError::kPaper, radial = error_ == SuperquadricError::kRadial;
    const double s = paper || radial ? 1.0 : std::sqrt(a[0] * a[1] * a[2] * inverse_volume_);
    const double inv_e1 = 1.0 / e[0], inv_e2 = 1.0 / e[1];
    Mat3 R;
    ceres::AngleAxisToRotationMatrix(parameters[2], ceres::ColumnMajorAdapter3x3(R.data()));
    const ChunkArray dx = X_ - t[0], dy = Y_ - t[1], dz = Z_ - t[2];
    const ChunkArray Px = R(0, 0) * dx + R(1, 0) * dy + R(2, 0) * dz;  // P = R^T d
    const ChunkArray Py = R(0, 1) * dx + R(1, 1) * dy + R(2, 1) * dz;
    const ChunkArray Pz = R(0, 2) * dx + R(1, 2) * dy + R(2, 2) * dz;
    const ChunkArray x = Px * (1.0 / a[0]), y = Py * (1.0 / a[1]), z = Pz * (1.0 / a[2]);
    if (!reuse) {
      lx_ = (x.square() + kEpsilon).log();
      ly_ = (y.square() + kEpsilon).log();
      lz_ = (z.square() + kEpsilon).log();
      Ax_ = (lx_ * inv_e2).exp();
      Ay_ = (ly_ * inv_e2).exp();
      lA_ = (Ax_ + Ay_).log();
      G_ = (lA_ * (e[1] * inv_e1)).exp();  // F = G + H, rock paper Eq. (5)
      H_ = (lz_ * inv_e1).exp();
      if (!paper) {
        lF_ = (G_ + H_).log();
        Fe_ = (lF_ * (radial ? -0.5 * e[0] : e[0])).exp();  // F^e1, or F^(-e1/2) for kRadial
      }
    }
    const ChunkArray n = radial ? ChunkArray((dx.square() + dy.square() + dz.square() + kEpsilon).sqrt()) : ChunkArray();
    Eigen::Map<Eigen::ArrayXd> r(residuals, X_.size());
    if (paper)
      r = G_ + H_ - 1.0;  // rock paper Eq. (6)
    else if (radial)
      r = n * (1.0 - Fe_);
    else
      r = s * (Fe_ - 1.0);
    if (!r.allFinite()) return false;
    if (jacobians != nullptr) {
      ChunkJacobian J(X_.size(), 11);
      const ChunkArray A = Ax_ + Ay_;
      const ChunkArray GA = G_ * inv_e1 / A;
      const ChunkArray dqx = GA * Ax_ / (x.square() + kEpsilon);  // dF/dq_*
      const ChunkArray dqy = GA * Ay_ / (y.square() + kEpsilon);
      const ChunkArray dqz = H_ * inv_e1 / (z.square() + kEpsilon);
      const ChunkArray gx = dqx * x * (2.0 / a[0]), gy = dqy * y * (2.0 / a[1]), gz = dqz * z * (2.0 / a[2]);  // dF/dP
      J.col(0) = -gx * x;  // -dF/dq_x 2 x^2 / a1
      J.col(1) = -gy * y;
      J.col(2) = -gz * z;
      J.col(3) = -(G_ * (e[1] * lA_) + H_ * lz_) * (inv_e1 * inv_e1);
      J.col(4) = G_ * (lA_ * inv_e1 - (Ax_ * lx_ + Ay_ * ly_) * (inv_e1 * inv_e2) / A);
      const ChunkArray cx = gy * Pz - gz * Py, cy = gz * Px - gx * Pz, cz = gx * Py - gy * Px;  // g x P
      const Mat3 Jl = detail::leftJacobianSO3(Vec3(parameters[2][0], parameters[2][1], parameters[2][2]));
      for (int k = 0; k < 3; ++k) {
        J.col(5 + k) = Jl(k, 0) * cx + Jl(k, 1) * cy + Jl(k, 2) * cz;  // J_l (g x P)
        J.col(8 + k) = -(R(k, 0) * gx + R(k, 1) * gy + R(k, 2) * gz);   // -R g
      }
      if (radial) {
        const ChunkArray scale = n * (0.5 * e[0]) * Fe_ / (G_ + H_);  // dr/dF
        for (int k = 0; k < 11; ++k) J.col(k) *= scale;
        J.col(3) += 0.5 * n * lF_ * Fe_;
        const ChunkArray along = (1.0 - Fe_) / n;  // dn/dt = -(q - t) / n
        J.col(8) -= dx * along;
        J.col(9) -= dy * along;
        J.col(10) -= dz * along;
      } else if (!paper) {
        const ChunkArray scale = s * e[0] * Fe_ / (G_ + H_);  // dr/dF
        for (int k = 0; k < 11; ++k) J.col(k) *= scale;
        J.col(3) += s * Fe_ * lF_;
        for (int k = 0; k < 3; ++k) J.col(k) += (0.5 / a[k]) * r;
      }
      for (size_t b = 0; b < kBlockSizes.size(); ++b) {
        if (jacobians[b] == nullptr) continue;
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            jacobians[b], X_.size(), kBlockSizes[b]) = J.middleCols(kBlockOffsets[b], kBlockSizes[b]).matrix();
      }
    }
    cached_at_ = at;
    cached_ = true;
    return true;
  }

 private:
  Eigen::ArrayXd X_, Y_, Z_;  // the points in the start frame
  SuperquadricError error_;
  double inverse_volume_;
  // The cache: ln q_x, ln q_y, ln q_z, A_x, A_y, ln A, G, H, ln F, F^e1 (kRadial: F^(-e1/2)) per
  // point at `cached_at_`.
  mutable bool cached_ = false;
  mutable std::array<double, 11> cached_at_{};
  mutable Eigen::ArrayXd lx_, ly_, lz_, Ax_, Ay_, lA_, G_, H_, lF_, Fe_;
};

/// The points' residual blocks' cost functions.
std::vector<std::unique_ptr<SuperquadricCost>> makeCosts(const std::vector<Vec3>& q, SuperquadricError error,
                                                         double inverse_volume) {
  std::vector<std::unique_ptr<SuperquadricCost>> costs;
  const auto chunk = static_cast<size_t>(kChunk);
  for (size_t i0 = 0; i0 < q.size(); i0 += chunk)
    costs.push_back(std::make_unique<SuperquadricCost>(q, i0, std::min(chunk, q.size() - i0), error, inverse_volume));
  return costs;
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// F of Eq. (5) in the superquadric's frame, exact (pow(0, positive) is 0).
double insideOutsideLocal(const Superquadric& sq, const Vec3& P) {
  const double e1 = sq.e[0], e2 = sq.e[1];
  const double A = std::pow(std::abs(P.x() / sq.a.x()), 2.0 / e2) + std::pow(std::abs(P.y() / sq.a.y()), 2.0 / e2);
  return std::pow(A, e2 / e1) + std::pow(std::abs(P.z() / sq.a.z()), 2.0 / e1);  // rock paper Eq. (5)
}

/// What the fit reports of a superquadric over the points.
struct Statistics {
  double cost = 0.0;                 // 1/2 sum r^2 of the error function
  double rms_inside_outside = 0.0;   // of F - 1
  double rms_radial_distance = 0.0;  // m
};

/// The statistics of `sq` over `p`, vectorised like the solver's residuals (with its epsilon).
Statistics statistics(const Superquadric& sq, const std::vector<Vec3>& p, SuperquadricError error,
                      double inverse_volume) {
  const Isometry3 T_sq_world = sq.T_world_sq.inverse();
  const double e1 = sq.e[0], e2 = sq.e[1];
  const double s = std::sqrt(sq.a.prod() * inverse_volume);
  const auto n = static_cast<Eigen::Index>(p.size());
  double sum_r = 0.0, sum_f = 0.0, sum_d = 0.0;
  ChunkArray X, Y, Z;
  for (Eigen::Index i0 = 0; i0 < n; i0 += kChunk) {
    const Eigen::Index m = std::min(kChunk, n - i0);
    X.resize(m), Y.resize(m), Z.resize(m);
    for (Eigen::Index i = 0; i < m; ++i) {
      const Vec3 P = T_sq_world * p[static_cast<size_t>(i0 + i)];
      X[i] = P.x(), Y[i] = P.y(), Z[i] = P.z();
    }
    const ChunkArray A = (((X / sq.a.x()).square() + kEpsilon).log() / e2).exp() +
                         (((Y / sq.a.y()).square() + kEpsilon).log() / e2).exp();
    const ChunkArray F = (A.log() * (e2 / e1)).exp() + (((Z / sq.a.z()).square() + kEpsilon).log() / e1).exp();
    const ChunkArray lF = F.log();
    const ChunkArray d = (X.square() + Y.square() + Z.square()).sqrt() * (1.0 - (lF * (-0.5 * e1)).exp());
    sum_f += (F - 1.0).square().sum();
    sum_d += d.square().sum();
    sum_r += error == SuperquadricError::kPaper    ? (F - 1.0).square().sum()
             : error == SuperquadricError::kRadial ? d.square().sum()
                                                   : (s * ((lF * e1).exp() - 1.0)).square().sum();
  }
  Statistics out;
  out.cost = 0.5 * sum_r;
  out.rms_inside_outside = std::sqrt(sum_f / static_cast<double>(n));
  out.rms_radial_distance = std::sqrt(sum_d / static_cast<double>(n));
  return out;
}

Vec3 clampSizes(const Vec3& a, const SuperquadricFitSettings& s) { return a.cwiseMax(s.min_size).cwiseMin(s.max_size); }

Eigen::Vector2d clampExponents(const Eigen::Vector2d& e, const SuperquadricFitSettings& s) {
  return e.cwiseMax(s.min_exponent).cwiseMin(s.max_exponent);
}

/// The moment ellipsoid's starts: z along each principal axis in turn (all_axis_starts), or along the
/// one closest to world z; x, y the other two, the longer one x.
std::vector<Superquadric> momentStarts(const std::vector<Vec3>& p, const SuperquadricFitSettings& settings) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& x : p) c += x;
  c /= static_cast<double>(p.size());
  Mat3 C = Mat3::Zero();
  for (const Vec3& x : p) C.noalias() += (x - c) * (x - c).transpose();
  C /= static_cast<double>(p.size());
  const Eigen::SelfAdjointEigenSolver<Mat3> eigen(C);  // ascending eigenvalues
  const Mat3 V = eigen.eigenvectors();
  // Points spread uniformly over a sphere's surface have variance r^2 / 3 along every axis: sqrt(3 lambda)
  // (close for an ellipsoid's surface; short along a direction a partial view does not cover).
  const Vec3 a = (3.0 * eigen.eigenvalues().cwiseMax(0.0)).cwiseSqrt();
  std::vector<int> z_axes = {0, 1, 2};
  if (!settings.all_axis_starts) {
    int best = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(V(2, k)) > std::abs(V(2, best))) best = k;
    z_axes = {best};
  }
  std::vector<Superquadric> starts;
  for (const int k : z_axes) {
    const int i = std::max((k + 1) % 3, (k + 2) % 3);  // the larger eigenvalue of the other two: x
    const int j = 3 - k - i;
    Superquadric s;
    Mat3 R;
    R.col(0) = V.col(i);
    R.col(1) = V.col(j);
    R.col(2) = V.col(i).cross(V.col(j));  // right-handed whatever the eigenvectors' signs
    s.T_world_sq = Isometry3::Identity();
    s.T_world_sq.linear() = R;
    s.T_world_sq.translation() = c;
    s.a = clampSizes(Vec3(a[i], a[j], a[k]), settings);
    s.e = clampExponents(Eigen::Vector2d::Ones(), settings);
    starts.push_back(s);
  }
  return starts;
}

/// The same superquadric in the canonical form of SuperquadricFit: a1 >= a2, z up, x towards world x.
Superquadric canonical(Superquadric sq) {
  Mat3 R = sq.T_world_sq.linear();
  if (sq.a.x() < sq.a.y()) {  // a quarter turn about z, x' = y, y' = -x: the cross-section's symmetry
    const Vec3 x = R.col(0);
    R.col(0) = R.col(1);
    R.col(1) = -x;
    std::swap(sq.a.x(), sq.a.y());
  }
  if (R(2, 2) < 0.0) R.col(1) = -R.col(1), R.col(2) = -R.col(2);  // half turn about x
  if (R(0, 0) < 0.0) R.col(0) = -R.col(0), R.col(1) = -R.col(1);  // half turn about z
  sq.T_world_sq.linear() = R;
  return sq;
}

struct Run {
  bool usable = false;
  Superquadric sq;
  SuperquadricFitStatus status = SuperquadricFitStatus::kFailed;
  int iterations = 0;
  double final_cost = 0.0;  // Ceres' 1/2 sum r^2 over the run's points
};

/// One bounded Levenberg-Marquardt run from `start` over the points `p`.
Run solve(const std::vector<Vec3>& p, const Superquadric& start, double inverse_volume,
          const SuperquadricFitSettings& settings) {
  const Isometry3 T_start_world = start.T_world_sq.inverse();
  std::vector<Vec3> q(p.size());
  for (size_t i = 0; i < p.size(); ++i) q[i] = T_start_world * p[i];
  std::array<double, 3> a = {start.a.x(), start.a.y(), start.a.z()};
  std::array<double, 2> e = {start.e.x(), start.e.y()};
  std::array<double, 3> omega = {0.0, 0.0, 0.0}, t = {0.0, 0.0, 0.0};

  ceres::Problem problem;
  if (settings.analytic_jacobian) {
    for (std::unique_ptr<SuperquadricCost>& cost : makeCosts(q, settings.error, inverse_volume))
      problem.AddResidualBlock(cost.release(), nullptr, a.data(), e.data(), omega.data(), t.data());
  } else {
    for (const Vec3& x : q)
      problem.AddResidualBlock(PointResidual::Create(x, settings.error, inverse_volume), nullptr, a.data(), e.data(),
                               omega.data(), t.data());
  }
  for (int k = 0; k < 3; ++k) {
    problem.SetParameterLowerBound(a.data(), k, settings.min_size);
    problem.SetParameterUpperBound(a.data(), k, settings.max_size);
  }
  for (int k = 0; k < 2; ++k) {
    problem.SetParameterLowerBound(e.data(), k, settings.min_exponent);
    problem.SetParameterUpperBound(e.data(), k, settings.max_exponent);
  }

  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // 11 unknowns: J^T J is 11 x 11 (forming it costs half a QR of the n x 11 Jacobian).
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  // No projected line search on the bounds: it evaluates a Jacobian per iteration (a third of the
  // time), and the steps stay within the bounds anyway (Ceres clamps x + delta onto them).
  options.max_num_line_search_step_size_iterations = 0;
  options.max_num_iterations = settings.max_iterations;
  options.function_tolerance = settings.function_tolerance;
  options.gradient_tolerance = 1e-14;   // the function tolerance decides
  options.parameter_tolerance = 1e-10;  // relative step
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  Run run;
  run.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  run.final_cost = summary.final_cost;
  Mat3 R;  // not into update.linear(): a block of the 4 x 4 matrix, its columns 4 apart
  ceres::AngleAxisToRotationMatrix(omega.data(), ceres::ColumnMajorAdapter3x3(R.data()));
  Isometry3 update = Isometry3::Identity();
  update.linear() = R;
  update.translation() = Vec3(t[0], t[1], t[2]);
  run.sq.T_world_sq = start.T_world_sq * update;
  run.sq.T_world_sq.linear() = Eigen::Quaterniond(run.sq.T_world_sq.linear()).normalized().toRotationMatrix();
  run.sq.a = Vec3(a[0], a[1], a[2]);
  run.sq.e = Eigen::Vector2d(e[0], e[1]);
  run.usable = summary.IsSolutionUsable() && run.sq.a.allFinite() && run.sq.e.allFinite() &&
               run.sq.T_world_sq.matrix().allFinite() && std::isfinite(run.final_cost);
  if (!run.usable)
    run.status = SuperquadricFitStatus::kFailed;
  else if (summary.termination_type == ceres::CONVERGENCE)
    run.status = SuperquadricFitStatus::kOk;
  else
    run.status = SuperquadricFitStatus::kNotConverged;
  return run;
}

/// Every k-th point, k = ceil(n / max_points), when there are more than max_points (> 0).
std::vector<Vec3> everyKth(std::vector<Vec3> points, size_t max_points) {
  if (max_points == 0 || points.size() <= max_points) return points;
  const size_t k = (points.size() + max_points - 1) / max_points;
  size_t kept = 0;
  for (size_t i = 0; i < points.size(); i += k) points[kept++] = points[i];
  points.resize(kept);
  return points;
}

SuperquadricFit fit(const std::vector<Vec3>& points_world, const Superquadric* guess,
                    const SuperquadricFitSettings& settings) {
  const auto clock = std::chrono::steady_clock::now();
  const std::string problem_text = settings.validate();
  if (!problem_text.empty()) throw std::invalid_argument("fitSuperquadric: " + problem_text);
  if (guess != nullptr && !(guess->a.allFinite() && guess->e.allFinite() && guess->T_world_sq.matrix().allFinite()))
    throw std::invalid_argument("fitSuperquadric: the initial guess is not finite");
  SuperquadricFit result;
  result.error = settings.error;
  std::vector<Vec3> finite;
  finite.reserve(points_world.size());
  for (const Vec3& x : points_world)
    if (x.allFinite()) finite.push_back(x);
  const std::vector<Vec3> p = everyKth(std::move(finite), settings.max_points);
  result.points = p.size();
  if (p.size() < settings.min_points) {
    result.status = SuperquadricFitStatus::kTooFewPoints;
    result.seconds = secondsSince(clock);
    return result;
  }
  std::vector<Superquadric> starts;
  if (guess != nullptr) {
    Superquadric s = *guess;
    s.T_world_sq.linear() = Eigen::Quaterniond(guess->T_world_sq.linear()).normalized().toRotationMatrix();
    s.a = clampSizes(guess->a, settings);
    s.e = clampExponents(guess->e, settings);
    starts.push_back(s);
  } else {
    starts = momentStarts(p, settings);
  }
  // One scale for every start (permutations of one another), so their costs compare.
  const double inverse_volume = 1.0 / starts.front().a.prod();
  // The starts run on every k-th point (cheap, and where most iterations are spent); the best
  // result then starts the run on all points, which needs only a few.
  const bool subsample = settings.start_points > 0 && p.size() > settings.start_points;
  const std::vector<Vec3> few = subsample ? everyKth(p, settings.start_points) : std::vector<Vec3>{};
  Run best;
  size_t best_start = 0;
  for (size_t k = 0; k < starts.size(); ++k) {
    const Run run = solve(subsample ? few : p, starts[k], inverse_volume, settings);
    ++result.starts;
    result.iterations += run.iterations;
    if (run.usable && (!best.usable || run.final_cost < best.final_cost)) best = run, best_start = k;
  }
  if (best.usable && subsample) {
    const Run refined = solve(p, best.sq, inverse_volume, settings);
    result.iterations += refined.iterations;
    if (refined.usable)
      best = refined;
    else
      best.status = SuperquadricFitStatus::kNotConverged;  // the subsample's fit, not refined on all points
  }
  result.initial = starts[best_start];
  result.initial_cost = statistics(result.initial, p, settings.error, inverse_volume).cost;
  if (!best.usable) {
    result.status = SuperquadricFitStatus::kFailed;
    result.superquadric = result.initial;
  } else {
    result.status = best.status;
    result.superquadric = canonical(best.sq);
  }
  const Statistics end = statistics(result.superquadric, p, settings.error, inverse_volume);
  result.final_cost = end.cost;
  result.rms_inside_outside = end.rms_inside_outside;
  result.rms_radial_distance = end.rms_radial_distance;
  result.seconds = secondsSince(clock);
  return result;
}

}  // namespace

double insideOutside(const Superquadric& sq, const Eigen::Vector3d& p_world) {
  return insideOutsideLocal(sq, sq.T_world_sq.inverse() * p_world);
}

double radialDistance(const Superquadric& sq, const Eigen::Vector3d& p_world) {
  const Vec3 P = sq.T_world_sq.inverse() * p_world;
  const double r = P.norm();
  if (!(r > 0.0)) return -sq.a.minCoeff();  // the centre: its depth along the shortest semi-axis
  return r * (1.0 - std::pow(insideOutsideLocal(sq, P), -0.5 * sq.e[0]));
}

Superquadric enclosePoints(const Superquadric& sq, const std::vector<Eigen::Vector3d>& points_world) {
  Superquadric out = sq;
  const Isometry3 T_sq_world = sq.T_world_sq.inverse();
  for (const Eigen::Vector3d& p : points_world) {
    if (!p.allFinite()) continue;
    out.a = out.a.cwiseMax((T_sq_world * p).cwiseAbs());
  }
  return out;
}

const char* toString(SuperquadricError error) {
  switch (error) {
    case SuperquadricError::kPaper:
      return "paper";
    case SuperquadricError::kSolinaBajcsy:
      return "solina-bajcsy";
    case SuperquadricError::kRadial:
      return "radial";
  }
  return "unknown";
}

std::optional<SuperquadricError> superquadricErrorFromString(const std::string& name) {
  for (const SuperquadricError e : {SuperquadricError::kPaper, SuperquadricError::kSolinaBajcsy, SuperquadricError::kRadial})
    if (name == toString(e)) return e;
  return std::nullopt;
}

const char* toString(SuperquadricFitStatus status) {
  switch (status) {
    case SuperquadricFitStatus::kOk:
      return "ok";
    case SuperquadricFitStatus::kTooFewPoints:
      return "too few points";
    case SuperquadricFitStatus::kNotConverged:
      return "not converged";
    case SuperquadricFitStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

std::string SuperquadricFitSettings::validate() const {
  if (error != SuperquadricError::kPaper && error != SuperquadricError::kSolinaBajcsy && error != SuperquadricError::kRadial)
    return "unknown error function";
  if (!(min_exponent > 0.0 && min_exponent < max_exponent && max_exponent <= 4.0))
    return "exponent bounds must satisfy 0 < min_exponent < max_exponent <= 4";
  if (!(min_size > 0.0 && min_size < max_size && std::isfinite(max_size)))
    return "size bounds must satisfy 0 < min_size < max_size, finite";
  if (max_iterations < 1) return "max_iterations must be at least 1";
  if (!(function_tolerance >= 0.0 && function_tolerance < 1.0)) return "function_tolerance must be in [0, 1)";
  if (min_points < 11) return "min_points must be at least 11 (the unknowns)";
  if (max_points != 0 && max_points < min_points) return "max_points must be 0 (all) or at least min_points";
  if (start_points != 0 && start_points < min_points) return "start_points must be 0 (all) or at least min_points";
  return "";
}

namespace {

/// The fit's semi-axes kept in fitted_a; with enclose_points, raised to the points' extents.
SuperquadricFit enclosing(SuperquadricFit result, const std::vector<Eigen::Vector3d>& points_world,
                          const SuperquadricFitSettings& settings) {
  result.fitted_a = result.superquadric.a;
  if (settings.enclose_points && result.status != SuperquadricFitStatus::kTooFewPoints &&
      result.status != SuperquadricFitStatus::kFailed) {
    result.superquadric = enclosePoints(result.superquadric, points_world);
    result.superquadric.a = result.superquadric.a.cwiseMin(settings.max_size);
  }
  return result;
}

}  // namespace

SuperquadricFit fitSuperquadric(const std::vector<Eigen::Vector3d>& points_world,
                                const SuperquadricFitSettings& settings) {
  return enclosing(fit(points_world, nullptr, settings), points_world, settings);
}

SuperquadricFit fitSuperquadric(const std::vector<Eigen::Vector3d>& points_world, const Superquadric& initial,
                                const SuperquadricFitSettings& settings) {
  return enclosing(fit(points_world, &initial, settings), points_world, settings);
}

namespace detail {

Eigen::VectorXd superquadricResiduals(const SuperquadricParameters& x, const std::vector<Eigen::Vector3d>& q,
                                      SuperquadricError error, double inverse_volume, Evaluation evaluation,
                                      Eigen::MatrixXd* jacobian) {
  const double* parameters[4] = {x.data(), x.data() + 3, x.data() + 5, x.data() + 8};
  const auto n = static_cast<Eigen::Index>(q.size());
  Eigen::VectorXd r(n);
  std::array<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>, 4> blocks;
  std::array<double*, 4> pointers{};
  for (size_t b = 0; b < blocks.size(); ++b) {
    blocks[b].resize(n, kBlockSizes[b]);
    pointers[b] = blocks[b].data();
  }
  double** jacobians = jacobian != nullptr ? pointers.data() : nullptr;
  bool ok = true;
  if (evaluation == Evaluation::kAutomatic) {
    for (Eigen::Index i = 0; i < n && ok; ++i) {
      const std::unique_ptr<ceres::CostFunction> cost(PointResidual::Create(q[static_cast<size_t>(i)], error, inverse_volume));
      std::array<double*, 4> rows{};
      for (size_t b = 0; b < blocks.size(); ++b) rows[b] = blocks[b].row(i).data();
      ok = cost->Evaluate(parameters, &r[i], jacobians != nullptr ? rows.data() : nullptr);
    }
  } else {
    const auto costs = makeCosts(q, error, inverse_volume);
    for (size_t c = 0; c < costs.size() && ok; ++c) {
      const auto i0 = static_cast<Eigen::Index>(c) * kChunk;
      std::array<double*, 4> rows{};
      for (size_t b = 0; b < blocks.size(); ++b) rows[b] = blocks[b].row(i0).data();
      double** chunk_jacobians = jacobians != nullptr ? rows.data() : nullptr;
      if (evaluation == Evaluation::kAnalyticAfterResiduals) ok = costs[c]->Evaluate(parameters, r.data() + i0, nullptr);
      ok = ok && costs[c]->Evaluate(parameters, r.data() + i0, chunk_jacobians);
    }
  }
  if (!ok) r.setConstant(std::numeric_limits<double>::quiet_NaN());
  if (jacobian != nullptr) {
    jacobian->resize(n, 11);
    for (size_t b = 0; b < blocks.size(); ++b) jacobian->middleCols(kBlockOffsets[b], kBlockSizes[b]) = blocks[b];
  }
  return r;
}

}  // namespace detail

}  // namespace tactex::solvers
