#pragma once
// Internal to tactex::solvers: the superquadric fit's residuals and their analytic Jacobian, declared
// here for the Jacobian test (tests/solvers sees solvers/src).

#include <tactex/solvers/superquadric_fit.hpp>

#include <Eigen/Core>

#include <vector>

namespace tactex::solvers {

namespace detail {

/// The parameters of one Levenberg-Marquardt run: a (3, m), e (2), omega (3, rad) and t (3, m) with
/// T_world_sq = T_world_start * [R(omega) | t] (R: the rotation of the angle-axis omega).
using SuperquadricParameters = Eigen::Matrix<double, 11, 1>;

enum class Evaluation {
  kAnalytic,                // the solver's residuals with their analytic Jacobian
  kAnalyticAfterResiduals,  // the same after a residual-only evaluation at x (its cached powers reused)
  kAutomatic,               // Ceres' automatic differentiation of the same residuals
};

/// The residuals of the points q (in the start frame) at x and, when `jacobian` is given, their
/// n x 11 Jacobian: what the solver evaluates, exposed for the Jacobian test. `inverse_volume`
/// scales a1 a2 a3 in the kSolinaBajcsy residual. NaN residuals when an evaluation fails.
Eigen::VectorXd superquadricResiduals(const SuperquadricParameters& x, const std::vector<Eigen::Vector3d>& q,
                                      SuperquadricError error, double inverse_volume, Evaluation evaluation,
                                      Eigen::MatrixXd* jacobian);

}  // namespace detail

}  // namespace tactex::solvers
