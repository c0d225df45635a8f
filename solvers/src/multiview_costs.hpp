#pragma once
// The residuals of the multi-view refinement (internal to tactex::solvers; see
// multiview_refinement.hpp). Plain functors in the style of Ceres' examples/slam: a derivation in the
// comment, templated operator() for automatic differentiation and a static Create.
//
// Parameter block of a view k: the twist xi_k = (omega_k, v_k) of the update applied on the left of
// its pose at the start of the outer iteration, T_w_k = [R(omega_k) | v_k] * T_w_k^0 (R: Rodrigues'
// rotation of the angle-axis omega). The residuals receive the points already moved by T^0.

#include <tactex/models/pose.hpp>

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <cmath>

namespace tactex::solvers::detail {

/// Point-to-plane distance between view i's point and view j's tangent plane, in the world frame
/// (Chen & Medioni 1992), divided by sigma:
///   r = (R(omega_j) N) . ((R(omega_i) P + v_i) - (R(omega_j) Q + v_j)) / sigma,
/// P = T_w_i^0 p, Q = T_w_j^0 q, N = R_w_j^0 n (p in view i; q, n in view j).
struct PointToPlaneCost {
  PointToPlaneCost(const Vec3& P, const Vec3& Q, const Vec3& N, double inverse_sigma)
      : P_(P), Q_(Q), N_(N), inverse_sigma_(inverse_sigma) {}

  template <typename T>
  bool operator()(const T* xi_i, const T* xi_j, T* residual) const {
    const T P[3] = {T(P_.x()), T(P_.y()), T(P_.z())};
    const T Q[3] = {T(Q_.x()), T(Q_.y()), T(Q_.z())};
    const T N[3] = {T(N_.x()), T(N_.y()), T(N_.z())};
    T p[3], q[3], n[3];
    ceres::AngleAxisRotatePoint(xi_i, P, p);
    ceres::AngleAxisRotatePoint(xi_j, Q, q);
    ceres::AngleAxisRotatePoint(xi_j, N, n);
    T r = T(0.0);
    for (int a = 0; a < 3; ++a) r += n[a] * ((p[a] + xi_i[3 + a]) - (q[a] + xi_j[3 + a]));
    residual[0] = r * T(inverse_sigma_);
    return true;
  }

  static ceres::CostFunction* Create(const Vec3& P, const Vec3& Q, const Vec3& N, double inverse_sigma) {
    return new ceres::AutoDiffCostFunction<PointToPlaneCost, 1, 6, 6>(new PointToPlaneCost(P, Q, N, inverse_sigma));
  }

 private:
  Vec3 P_, Q_, N_;
  double inverse_sigma_;
};

/// d(R(omega) x) / d omega = -[R(omega) x]_x J_l(omega), with the left Jacobian of SO(3)
///   J_l(omega) = I + (1 - cos t) / t^2 [omega]_x + (t - sin t) / t^3 [omega]_x^2,  t = |omega|
/// (series below 1e-4 rad: I + [omega]_x / 2 + [omega]_x^2 / 6).
inline Mat3 leftJacobianSO3(const Vec3& omega) {
  const double t2 = omega.squaredNorm(), t = std::sqrt(t2);
  Mat3 W;
  W << 0.0, -omega.z(), omega.y(), omega.z(), 0.0, -omega.x(), -omega.y(), omega.x(), 0.0;
  if (t < 1e-4) return Mat3::Identity() + 0.5 * W + (1.0 / 6.0) * W * W;
  return Mat3::Identity() + (1.0 - std::cos(t)) / t2 * W + (t - std::sin(t)) / (t2 * t) * W * W;
}

/// PointToPlaneCost with its Jacobian written out (the refinement's hot loop: automatic
/// differentiation's 12-dimensional jets cost ten times as much). With p' = R(omega_i) P,
/// q' = R(omega_j) Q, n' = R(omega_j) N, d = p' + v_i - q' - v_j and r = s n'^T d:
///   dr/dv_i = s n',   dr/dv_j = -s n',
///   dr/domega_i = -s n'^T [p']_x J_l(omega_i) = s (p' x n')^T J_l(omega_i),
///   dr/domega_j = s (n' x d + n' x q')^T J_l(omega_j) = s (n' x (p' + v_i - v_j))^T J_l(omega_j)
/// (using a^T [b]_x = (a x b)^T; n' and q' both turn with omega_j).
class PointToPlaneAnalyticCost final : public ceres::SizedCostFunction<1, 6, 6> {
 public:
  PointToPlaneAnalyticCost(const Vec3& P, const Vec3& Q, const Vec3& N, double inverse_sigma)
      : P_(P), Q_(Q), N_(N), s_(inverse_sigma) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* xi_i = parameters[0];
    const double* xi_j = parameters[1];
    Vec3 p, q, n;
    ceres::AngleAxisRotatePoint(xi_i, P_.data(), p.data());
    ceres::AngleAxisRotatePoint(xi_j, Q_.data(), q.data());
    ceres::AngleAxisRotatePoint(xi_j, N_.data(), n.data());
    const Vec3 v_i(xi_i[3], xi_i[4], xi_i[5]), v_j(xi_j[3], xi_j[4], xi_j[5]);
    residuals[0] = s_ * n.dot(p + v_i - q - v_j);
    if (!jacobians) return true;
    if (jacobians[0]) {
      const Vec3 w = s_ * (leftJacobianSO3(Vec3(xi_i[0], xi_i[1], xi_i[2])).transpose() * p.cross(n));
      for (int a = 0; a < 3; ++a) jacobians[0][a] = w[a], jacobians[0][3 + a] = s_ * n[a];
    }
    if (jacobians[1]) {
      const Vec3 w = s_ * (leftJacobianSO3(Vec3(xi_j[0], xi_j[1], xi_j[2])).transpose() * n.cross(p + v_i - v_j));
      for (int a = 0; a < 3; ++a) jacobians[1][a] = w[a], jacobians[1][3 + a] = -s_ * n[a];
    }
    return true;
  }

  static ceres::CostFunction* Create(const Vec3& P, const Vec3& Q, const Vec3& N, double inverse_sigma) {
    return new PointToPlaneAnalyticCost(P, Q, N, inverse_sigma);
  }

 private:
  Vec3 P_, Q_, N_;
  double s_;
};

/// A measured relative pose T_a_b^m = exp(xi) T_a_b with information Lambda of xi (rotation first):
///   T_a_b = T_w_a^-1 T_w_b = (R_a^T R_b, R_a^T (t_b - t_a)),
///   E = T_a_b^m T_a_b^-1 = (R_E, t_E), R_E = R_m R_ab^T, t_E = t_m - R_E t_ab,
///   e = (angle-axis(R_E), t_E)  (the first-order log of E, exact in its rotation part),
///   r = L^T e with Lambda = L L^T, so |r|^2 = e^T Lambda e.
struct RelativePoseCost {
  using Matrix6 = Eigen::Matrix<double, 6, 6>;

  RelativePoseCost(const Isometry3& T_w_a0, const Isometry3& T_w_b0, const Isometry3& T_a_b_measured,
                   const Matrix6& sqrt_information_transposed)
      : T_w_a0_(T_w_a0), T_w_b0_(T_w_b0), T_m_(T_a_b_measured), LT_(sqrt_information_transposed) {}

  template <typename T>
  bool operator()(const T* xi_a, const T* xi_b, T* residual) const {
    using M3 = Eigen::Matrix<T, 3, 3>;
    using V3 = Eigen::Matrix<T, 3, 1>;
    const auto pose = [](const T* xi, const Isometry3& T0, M3& R, V3& t) {
      M3 D;
      ceres::AngleAxisToRotationMatrix(xi, ceres::ColumnMajorAdapter3x3(D.data()));
      R = D * T0.linear().cast<T>();
      t = D * T0.translation().cast<T>() + V3(xi[3], xi[4], xi[5]);
    };
    M3 Ra, Rb;
    V3 ta, tb;
    pose(xi_a, T_w_a0_, Ra, ta);
    pose(xi_b, T_w_b0_, Rb, tb);
    const M3 R_ab = Ra.transpose() * Rb;
    const V3 t_ab = Ra.transpose() * (tb - ta);
    const M3 R_E = T_m_.linear().cast<T>() * R_ab.transpose();
    const V3 t_E = T_m_.translation().cast<T>() - R_E * t_ab;
    Eigen::Matrix<T, 6, 1> e;
    ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(R_E.data()), e.data());
    e.template tail<3>() = t_E;
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r = LT_.cast<T>() * e;
    return true;
  }

  static ceres::CostFunction* Create(const Isometry3& T_w_a0, const Isometry3& T_w_b0, const Isometry3& T_a_b_measured,
                                     const Matrix6& sqrt_information_transposed) {
    return new ceres::AutoDiffCostFunction<RelativePoseCost, 6, 6, 6>(
        new RelativePoseCost(T_w_a0, T_w_b0, T_a_b_measured, sqrt_information_transposed));
  }

 private:
  Isometry3 T_w_a0_, T_w_b0_, T_m_;
  Matrix6 LT_;
};

/// The update of an outer iteration: [R(omega) | v] * T0.
inline Isometry3 applyTwist(const double* xi, const Isometry3& T0) {
  Mat3 D;
  ceres::AngleAxisToRotationMatrix(xi, ceres::ColumnMajorAdapter3x3(D.data()));
  Isometry3 T = Isometry3::Identity();
  T.linear() = D * T0.linear();
  T.translation() = D * T0.translation() + Vec3(xi[3], xi[4], xi[5]);
  return T;
}

}  // namespace tactex::solvers::detail
