// The refinement's point-to-plane residual with its Jacobian written out, against automatic
// differentiation of the same functor, at random twists (small and large turns) and points.

#include "multiview_costs.hpp"

#include <gtest/gtest.h>

#include <random>

namespace tactex::solvers::detail {
namespace {

TEST(MultiViewCosts, AnalyticPointToPlaneJacobianMatchesAutomaticDifferentiation) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  const auto vec = [&](double scale) { return Vec3(scale * unit(rng), scale * unit(rng), scale * unit(rng)); };
  int checked = 0;
  for (const double turn : {0.0, 1e-6, 1e-3, 0.1, 1.0, 2.5}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Vec3 P = vec(0.3), Q = P + vec(0.003), N = vec(1.0).normalized();
      const double inverse_sigma = 1000.0;
      double xi_i[6], xi_j[6];
      const Vec3 w_i = turn * vec(1.0).normalized(), w_j = turn * vec(1.0).normalized(), v_i = vec(0.01), v_j = vec(0.01);
      for (int a = 0; a < 3; ++a) xi_i[a] = w_i[a], xi_i[3 + a] = v_i[a], xi_j[a] = w_j[a], xi_j[3 + a] = v_j[a];
      const double* parameters[2] = {xi_i, xi_j};

      std::unique_ptr<ceres::CostFunction> automatic(PointToPlaneCost::Create(P, Q, N, inverse_sigma));
      std::unique_ptr<ceres::CostFunction> analytic(PointToPlaneAnalyticCost::Create(P, Q, N, inverse_sigma));
      double r_auto = 0.0, r_analytic = 0.0, J_auto[2][6], J_analytic[2][6];
      double* jacobians_auto[2] = {J_auto[0], J_auto[1]};
      double* jacobians_analytic[2] = {J_analytic[0], J_analytic[1]};
      ASSERT_TRUE(automatic->Evaluate(parameters, &r_auto, jacobians_auto));
      ASSERT_TRUE(analytic->Evaluate(parameters, &r_analytic, jacobians_analytic));
      EXPECT_NEAR(r_analytic, r_auto, 1e-9 * std::max(1.0, std::abs(r_auto)));
      for (int b = 0; b < 2; ++b)
        for (int k = 0; k < 6; ++k)
          EXPECT_NEAR(J_analytic[b][k], J_auto[b][k], 1e-7 * std::max(1.0, std::abs(J_auto[b][k])))
              << "turn " << turn << ", block " << b << ", entry " << k;
      // Residual only (no Jacobians requested) and one block only.
      double r_only = 0.0;
      ASSERT_TRUE(analytic->Evaluate(parameters, &r_only, nullptr));
      EXPECT_EQ(r_only, r_analytic);
      double J_one[6];
      double* only_second[2] = {nullptr, J_one};
      ASSERT_TRUE(analytic->Evaluate(parameters, &r_only, only_second));
      for (int k = 0; k < 6; ++k) EXPECT_EQ(J_one[k], J_analytic[1][k]);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 120);
}

TEST(MultiViewCosts, LeftJacobianIsTheDerivativeOfTheRotatedPoint) {
  // Central differences of R(omega) x against -[R x]_x J_l(omega).
  std::mt19937_64 rng(3);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (const double turn : {1e-5, 0.3, 2.0}) {
    const Vec3 omega = turn * Vec3(unit(rng), unit(rng), unit(rng)).normalized();
    const Vec3 x(unit(rng), unit(rng), unit(rng));
    const auto rotate = [&](const Vec3& w) {
      Vec3 out;
      ceres::AngleAxisRotatePoint(w.data(), x.data(), out.data());
      return out;
    };
    const Vec3 Rx = rotate(omega);
    Mat3 skew;
    skew << 0.0, -Rx.z(), Rx.y(), Rx.z(), 0.0, -Rx.x(), -Rx.y(), Rx.x(), 0.0;
    const Mat3 J = -skew * leftJacobianSO3(omega);
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      const Vec3 e = h * Vec3::Unit(k);
      const Vec3 numeric = (rotate(omega + e) - rotate(omega - e)) / (2.0 * h);
      EXPECT_LT((numeric - J.col(k)).norm(), 1e-7) << "turn " << turn << ", column " << k;
    }
  }
}

}  // namespace
}  // namespace tactex::solvers::detail
