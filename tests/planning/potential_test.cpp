// The potential field (thesis Sec. 4.1.1, Eq. 4.3, 4.8-4.10) on the canonical problems.

#include "problems.hpp"

#include <tactex/planning/potential.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace tactex::planning {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(PotentialField, GridCoversTheTableWithItsResolution) {
  const PotentialField field(test::emptyTable(), PlannerSettings{});
  EXPECT_EQ(field.nx(), 120);
  EXPECT_EQ(field.ny(), 80);
  EXPECT_EQ(field.ntheta(), 36);
  const Configuration c = field.configuration(0, 0, 3);
  EXPECT_NEAR(c.x, -0.595, 1e-12);
  EXPECT_NEAR(c.y, -0.395, 1e-12);
  EXPECT_NEAR(c.theta, 30.0 * kDeg, 1e-12);
  int i = 0, j = 0, k = 0;
  ASSERT_TRUE(field.cellOf({0.001, 0.001, -10.0 * kDeg}, i, j, k));
  EXPECT_EQ(i, 60);
  EXPECT_EQ(j, 40);
  EXPECT_EQ(k, 35);
  EXPECT_FALSE(field.cellOf({0.7, 0.0, 0.0}, i, j, k));
}

TEST(PotentialField, RepulsiveIsDMaxWhereInadmissibleAndFallsWithClearance) {
  PlannerSettings s;
  s.d_max = 0.3;  // above the clearances measured here
  const PotentialField field(test::wallOnOneSide(), s);
  int i = 0, j = 0, k = 0;
  // Centre 5 cm from the wall (x = 0.09): the 10 cm box (half 5 cm) plus 1 cm clearance overlaps.
  ASSERT_TRUE(field.cellOf({0.045, 0.05, 0.0}, i, j, k));
  EXPECT_FALSE(field.admissible(field.index(i, j, k)));
  EXPECT_DOUBLE_EQ(field.repulsive(field.configuration(i, j, k)), s.d_max);
  // At x = -0.1 the box's edge is 13 cm from the wall: inadmissible from x = 0.09 - 0.01 - 0.05 = 0.03
  // on, so d = 0.13 (to within a cell); U_- = d_max - d.
  ASSERT_TRUE(field.cellOf({-0.1, 0.05, 0.0}, i, j, k));
  const size_t n = field.index(i, j, k);
  ASSERT_TRUE(field.admissible(n));
  EXPECT_NEAR(field.clearance(n), 0.13, 0.015);
  EXPECT_NEAR(field.repulsive(field.configuration(i, j, k)), s.d_max - field.clearance(n), 1e-6);
  // Turned by 90 deg the box is 6 cm wide along x: admissible closer to the wall.
  ASSERT_TRUE(field.cellOf({0.045, 0.05, 90.0 * kDeg}, i, j, k));
  EXPECT_TRUE(field.admissible(field.index(i, j, k)));
  // Out of reach (beyond 0.85 m of the base at (0, -0.55)) and off the table: inadmissible.
  ASSERT_TRUE(field.cellOf({-0.55, 0.35, 0.0}, i, j, k));
  EXPECT_FALSE(field.admissible(field.index(i, j, k)));
  ASSERT_TRUE(field.cellOf({0.0, -0.395, 0.0}, i, j, k));
  EXPECT_FALSE(field.admissible(field.index(i, j, k)));
}

TEST(PotentialField, AttractiveMinimaAtThePureAxisShiftsAndThePreferredTurn) {
  PlanningProblem p = test::emptyTable({0.0, 0.05});
  p.reach = {{0.0, -2.0}, 0.0, 10.0};  // reach is no limit
  PlannerSettings s;
  s.d_max = 0.01;  // the clearance term nearly flat: the attraction decides
  const PotentialField field(p, s);
  const Configuration goal = [&] {
    const size_t n = field.argmin();
    const size_t nx = static_cast<size_t>(field.nx()), ny = static_cast<size_t>(field.ny());
    return field.configuration(static_cast<int>(n % nx), static_cast<int>((n / nx) % ny), static_cast<int>(n / (nx * ny)));
  }();
  // Box 10 x 6 cm along x: o_1 = x, l_1 = 0.1, l_2 = 0.06; d_1* = 5 cm across o_1 (a shift in y
  // alone) or d_2* = 3 cm along it (a shift in x alone).
  const Footprint& f = field.footprint();
  const double a1 = std::abs((Vec2(goal.x, goal.y) - f.centre).dot(f.o1));
  const double a2 = std::abs((Vec2(goal.x, goal.y) - f.centre).dot(f.o2));
  const bool across_o1 = std::abs(a2 - 0.5 * f.l1) < 0.011 && a1 < 0.011;
  const bool along_o1 = std::abs(a1 - 0.5 * f.l2) < 0.011 && a2 < 0.011;
  EXPECT_TRUE(across_o1 || along_o1) << "shift " << a1 << " along o1, " << a2 << " along o2";
  EXPECT_NEAR(goal.theta, 30.0 * kDeg, 1e-9);
  // The continuous potential agrees with the grid at cell centres.
  EXPECT_NEAR(field.potentialAt(goal), field.potential(field.argmin()), 1e-5);
}

TEST(PotentialField, MisuseThrows) {
  PlannerSettings s;
  s.theta_step_deg = 7.0;
  EXPECT_THROW(PotentialField(test::emptyTable(), s), std::invalid_argument);
  s = PlannerSettings{};
  s.kind = "rrt";
  EXPECT_NE(s.validate(), "");
  PlanningProblem p = test::emptyTable();
  p.table = {p.table[3], p.table[2], p.table[1], p.table[0]};  // clockwise
  EXPECT_THROW(PotentialField(p, PlannerSettings{}), std::invalid_argument);
  p = test::emptyTable();
  p.object = Footprint{};
  EXPECT_THROW(PotentialField(p, PlannerSettings{}), std::invalid_argument);
  p = test::emptyTable();
  p.reach.max = p.reach.min;
  EXPECT_THROW(PotentialField(p, PlannerSettings{}), std::invalid_argument);
}

}  // namespace
}  // namespace tactex::planning
