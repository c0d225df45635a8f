// The clam-shell grasp planner (rock paper Sec. 6), geometry only.

#include <tactex/planning/clamshell_grasp.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

namespace tactex::planning {
namespace {

constexpr double kDeg = kClamshellDeg;

/// Sand on [-0.3, 0.3]^2 every 5 mm, z = f(x, y).
Heightfield sandOf(const std::function<double(double, double)>& f) {
  Heightfield h;
  h.nx = h.ny = 121;
  h.cell = 0.005;
  h.x0 = h.y0 = -0.3;
  h.z.resize(static_cast<size_t>(h.nx) * static_cast<size_t>(h.ny));
  for (int j = 0; j < h.ny; ++j)
    for (int i = 0; i < h.nx; ++i)
      h.z[static_cast<size_t>(j) * static_cast<size_t>(h.nx) + static_cast<size_t>(i)] =
          static_cast<float>(f(h.x0 + i * h.cell, h.y0 + j * h.cell));
  return h;
}

Heightfield flatSand(double z) {
  return sandOf([z](double, double) { return z; });
}

GraspTarget targetAt(const Eigen::Vector3d& com, const Eigen::Vector3d& axis, double size = 0.04) {
  GraspTarget t;
  t.center_of_mass = com;
  t.main_axis = axis;
  t.size = size;
  return t;
}

/// A box-shaped pebble spanning [lo, hi] (world).
Obstacle pebble(const std::string& id, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Isometry3 T = Isometry3::Identity();
  T.translation() = 0.5 * (lo + hi);
  return {transformed(makeBox(hi - lo), T), id};
}

/// Inside a closed, outward-oriented convex mesh (within `tol` m of its faces counts as inside).
bool insideConvex(const TriangleMesh& mesh, const Eigen::Vector3d& p, double tol = 0.0) {
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[static_cast<size_t>(t[0])].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[static_cast<size_t>(t[1])].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[static_cast<size_t>(t[2])].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-15) continue;
    if ((p - a).dot(n.normalized()) > tol) return false;
  }
  return true;
}

/// Points of the box [lo, hi] on a 2 mm grid (its volume, surface included).
std::vector<Eigen::Vector3d> gridIn(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::vector<Eigen::Vector3d> out;
  const double h = 0.002;
  for (double x = lo.x(); x <= hi.x() + 1e-9; x += h)
    for (double y = lo.y(); y <= hi.y() + 1e-9; y += h)
      for (double z = lo.z(); z <= hi.z() + 1e-9; z += h) out.emplace_back(x, y, z);
  return out;
}

/// How many of `points` lie inside the plan's jaws (shifted up by dz), within tol of their faces.
int pointsInJaws(const ClamshellGraspPlan& plan, const std::vector<Eigen::Vector3d>& points, double dz = 0.0,
                 double tol = 0.0) {
  ClamshellGraspPlan moved = plan;
  moved.T_world_gripper.translation().z() += dz;
  int n = 0;
  for (const TriangleMesh& jaw : clamshellJawMeshes(moved))
    for (const Eigen::Vector3d& p : points) n += insideConvex(jaw, p, tol) ? 1 : 0;
  return n;
}

bool contains(const std::vector<std::string>& ids, const std::string& id) {
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

TEST(ClamshellGrasp, FlatSandAxisAlongXHingeAlongXRimsOnTheSand) {
  const double sand_z = 0.01;
  const Heightfield sand = flatSand(sand_z);
  const ClamshellGraspSettings s;
  const ClamshellGraspPlan plan = planClamshellGrasp(targetAt({0.02, -0.01, 0.025}, {1, 0, 0}), sand, {});
  ASSERT_EQ(plan.status, GraspPlanStatus::kOk) << plan.reason;
  EXPECT_TRUE(plan.reason.empty());
  EXPECT_EQ(plan.yaws_tried, 1);
  EXPECT_TRUE(plan.blocking.empty());
  EXPECT_NEAR(plan.yaw, 0.0, 1e-12);
  const Eigen::Matrix3d R = plan.T_world_gripper.linear();
  EXPECT_NEAR(std::abs(R.col(0).dot(Eigen::Vector3d::UnitX())), 1.0, 1e-12);  // hinge along x
  EXPECT_NEAR(R.col(2).dot(Eigen::Vector3d::UnitZ()), 1.0, 1e-12);            // z up
  // Centre straight above the centre of mass.
  EXPECT_NEAR(plan.T_world_gripper.translation().x(), 0.02, 1e-12);
  EXPECT_NEAR(plan.T_world_gripper.translation().y(), -0.01, 1e-12);
  // Lowered until the rims' lowest points (r cos(open / 2) below the centre) touch the sand.
  const double half = 0.5 * s.open_angle;
  EXPECT_NEAR(plan.lowered_to_z, sand_z + s.jaw_radius * std::cos(half), 1e-6);
  EXPECT_NEAR(plan.T_world_gripper.translation().z(), plan.lowered_to_z, 1e-12);
  EXPECT_NEAR(plan.sand_contact.z(), sand_z, 1e-6);
  EXPECT_NEAR(std::abs(plan.sand_contact.y() - (-0.01)), s.jaw_radius * std::sin(half), 1e-3);
  // The jaws' meshes: their lowest points on the sand within 1 mm, nothing below it.
  const std::vector<TriangleMesh> jaws = clamshellJawMeshes(plan);
  ASSERT_EQ(jaws.size(), 2u);
  for (const TriangleMesh& jaw : jaws) {
    EXPECT_TRUE(isClosedManifold(jaw));
    EXPECT_NEAR(signedVolume(jaw), 2.0 / 3.0 * kClamshellPi * std::pow(s.jaw_radius, 3), 0.03 * 2.0 / 3.0 * kClamshellPi * std::pow(s.jaw_radius, 3));
    EXPECT_NEAR(bounds(jaw).min.z(), sand_z, 1e-3);
  }
  // One jaw on each side of the hinge.
  EXPECT_GT(centroid(jaws[0]).y(), -0.01 + 0.01);
  EXPECT_LT(centroid(jaws[1]).y(), -0.01 - 0.01);
}

TEST(ClamshellGrasp, SinkLowersTheJawsIntoTheSandPastTheCheckedContact) {
  // A pebble beside the jaws' path that only the sunk jaws would reach (below the sand: a buried
  // part no range image shows): the check ends at the first contact, so the plan stands, 1 cm lower.
  const Heightfield sand = flatSand(0.0);
  const GraspTarget target = targetAt({0, 0, 0.012}, {1, 0, 0});
  ClamshellGraspSettings s;
  const ClamshellGraspPlan contact = planClamshellGrasp(target, sand, {}, s);
  s.sink = 0.01;
  const ClamshellGraspPlan sunk = planClamshellGrasp(target, sand, {}, s);
  ASSERT_EQ(sunk.status, GraspPlanStatus::kOk);
  EXPECT_NEAR(sunk.lowered_to_z, contact.lowered_to_z - 0.01, 1e-12);
  EXPECT_NEAR(sunk.T_world_gripper.translation().z(), sunk.lowered_to_z, 1e-12);
  EXPECT_EQ(sunk.sand_contact, contact.sand_contact);
  const Eigen::Vector3d lo(-0.01, 0.030, -0.02), hi(0.01, 0.036, -0.0085);  // under the +y rim, in the sand
  s.sink = 0.015;
  const ClamshellGraspPlan beside = planClamshellGrasp(target, sand, {pebble("buried", lo, hi)}, s);
  EXPECT_EQ(beside.status, GraspPlanStatus::kOk) << beside.reason;
  EXPECT_EQ(beside.yaws_tried, 1);
  EXPECT_GT(pointsInJaws(beside, gridIn(lo, hi)), 0);  // the sunk jaws do reach it
  s.sink = s.jaw_radius;
  EXPECT_NE(s.validate(), "");
}

TEST(ClamshellGrasp, YawIsTheMainAxisHorizontalProjection) {
  const Heightfield sand = flatSand(0.0);
  const auto yawFor = [&](const Eigen::Vector3d& axis) {
    const ClamshellGraspPlan plan = planClamshellGrasp(targetAt({0, 0, 0.01}, axis), sand, {});
    EXPECT_EQ(plan.status, GraspPlanStatus::kOk);
    EXPECT_FALSE(plan.axis_too_steep);
    // The hinge (gripper x) is the axis' horizontal direction, up to sign.
    const Eigen::Vector3d h = Eigen::Vector3d(axis.x(), axis.y(), 0.0).normalized();
    EXPECT_NEAR(std::abs(plan.T_world_gripper.linear().col(0).dot(h)), 1.0, 1e-12);
    return plan.yaw;
  };
  EXPECT_NEAR(yawFor({1, 1, 0.5}), 45.0 * kDeg, 1e-12);
  EXPECT_NEAR(yawFor({-1, -1, 0.3}), 45.0 * kDeg, 1e-12);  // the sign of the axis does not matter
  EXPECT_NEAR(yawFor({1, -2, -0.4}), std::atan2(-2.0, 1.0), 1e-12);
  EXPECT_NEAR(yawFor({0, 1, 0}), 90.0 * kDeg, 1e-12);

  // Steeper than max_tilt (75 deg): no usable direction, yaw 0.
  const ClamshellGraspPlan steep = planClamshellGrasp(targetAt({0, 0, 0.01}, {0.1, 0.2, 1.0}), sand, {});
  EXPECT_EQ(steep.status, GraspPlanStatus::kOk);
  EXPECT_TRUE(steep.axis_too_steep);
  EXPECT_NEAR(steep.yaw, 0.0, 1e-12);
}

TEST(ClamshellGrasp, SlopedSandTheJawsTouchWithoutSinking) {
  const auto f = [](double x, double y) { return 0.2 * x + 0.05 * y; };
  const Heightfield sand = sandOf(f);
  const ClamshellGraspPlan plan = planClamshellGrasp(targetAt({0.0, 0.0, 0.02}, {1, 0.3, 0}), sand, {});
  ASSERT_EQ(plan.status, GraspPlanStatus::kOk);
  EXPECT_NEAR(plan.sand_contact.z(), f(plan.sand_contact.x(), plan.sand_contact.y()), 1e-6);
  double lowest_gap = 1.0;
  for (const TriangleMesh& jaw : clamshellJawMeshes(plan))
    for (const Eigen::Vector3f& v : jaw.vertices)
      lowest_gap = std::min(lowest_gap, static_cast<double>(v.z()) - f(v.x(), v.y()));
  EXPECT_NEAR(lowest_gap, 0.0, 1e-3);  // touching, not above nor below by more than 1 mm
  // On a slope rising towards +x the jaws touch on the uphill side.
  EXPECT_GT(plan.sand_contact.x(), 0.0);
}

TEST(ClamshellGrasp, NeighbourUnderTheJawsGivesAnotherYaw) {
  const Heightfield sand = flatSand(0.0);
  const GraspTarget target = targetAt({0, 0, 0.012}, {1, 0, 0});
  // A flat pebble on the +y side, right where the open jaw comes down at yaw 0.
  const Eigen::Vector3d lo(-0.01, 0.035, 0.0), hi(0.01, 0.075, 0.012);
  const std::vector<Obstacle> neighbours = {pebble("pebble", lo, hi)};
  const std::vector<Eigen::Vector3d> grid = gridIn(lo, hi);

  // Without the neighbour the nominal jaws would cut through it.
  const ClamshellGraspPlan free = planClamshellGrasp(target, sand, {});
  ASSERT_EQ(free.status, GraspPlanStatus::kOk);
  EXPECT_GT(pointsInJaws(free, grid), 0);

  const ClamshellGraspPlan plan = planClamshellGrasp(target, sand, neighbours);
  ASSERT_EQ(plan.status, GraspPlanStatus::kOk) << plan.reason;
  EXPECT_GT(plan.yaws_tried, 1);
  EXPECT_GT(std::abs(plan.yaw), 1e-6);
  EXPECT_NEAR(plan.nominal_yaw, 0.0, 1e-12);
  EXPECT_EQ(plan.blocking, std::vector<std::string>{"pebble"});
  // Every offset from +-15 to +-75 deg still brings a jaw (or its clearance) down on it; turned by
  // 90 deg, the last candidate, the jaws open along x.
  EXPECT_EQ(plan.yaws_tried, 12);
  EXPECT_NEAR(plan.yaw, 90.0 * kDeg, 1e-12);
  // The chosen jaws clear the pebble, at the final height and on the way down (every 2 mm up to 6 cm).
  for (double dz = 0.0; dz <= 0.06 + 1e-9; dz += 0.002) EXPECT_EQ(pointsInJaws(plan, grid, dz), 0) << "dz " << dz;
  // ... and no jaw vertex is inside the pebble.
  for (const TriangleMesh& jaw : clamshellJawMeshes(plan))
    for (const Eigen::Vector3f& v : jaw.vertices)
      EXPECT_FALSE((v.cast<double>().array() >= lo.array()).all() && (v.cast<double>().array() <= hi.array()).all());
  // With the default clearance the final jaws keep >= 5 mm: the pebble is outside even 4 mm out.
  EXPECT_EQ(pointsInJaws(plan, grid, 0.0, 0.004), 0);
}

TEST(ClamshellGrasp, TheClearanceIsKept) {
  // A low pebble (12 mm high) beside the +y jaw. Lowered onto flat sand the gripper centre stops at
  // r cos(45 deg) = 31.8 mm, so at the pebble's top the jaw's sphere reaches out to
  // y = sqrt(r^2 - 19.8 mm^2) = 40.4 mm: it passes 3.6 mm from the pebble's face at y = 44 mm.
  const Heightfield sand = flatSand(0.0);
  const GraspTarget target = targetAt({0, 0, 0.012}, {1, 0, 0});
  const std::vector<Obstacle> neighbours = {pebble("pebble", {-0.01, 0.044, 0.0}, {0.01, 0.08, 0.012})};
  ClamshellGraspSettings s;
  s.clearance = 0.005;
  const ClamshellGraspPlan wide = planClamshellGrasp(target, sand, neighbours, s);
  EXPECT_EQ(wide.blocking, std::vector<std::string>{"pebble"});
  EXPECT_GT(wide.yaws_tried, 1);
  s.clearance = 0.001;
  const ClamshellGraspPlan tight = planClamshellGrasp(target, sand, neighbours, s);
  ASSERT_EQ(tight.status, GraspPlanStatus::kOk);
  EXPECT_EQ(tight.yaws_tried, 1);
  EXPECT_NEAR(tight.yaw, 0.0, 1e-12);
  EXPECT_TRUE(tight.blocking.empty());
}

TEST(ClamshellGrasp, AnOverhangOnTheWayDownBlocks) {
  // A slab 10-11 cm above the target (a leaning rock's overhang): clear of the lowered jaws (their
  // top is at 31.8 + 45 mm) but in the way of the lowering, at every yaw.
  const Heightfield sand = flatSand(0.0);
  const GraspTarget target = targetAt({0, 0, 0.012}, {1, 0, 0});
  const std::vector<Obstacle> neighbours = {pebble("overhang", {-0.01, 0.0, 0.10}, {0.01, 0.03, 0.11})};
  const ClamshellGraspPlan plan = planClamshellGrasp(target, sand, neighbours);
  EXPECT_EQ(plan.status, GraspPlanStatus::kBlocked);
  EXPECT_EQ(plan.blocking, std::vector<std::string>{"overhang"});
  EXPECT_EQ(pointsInJaws(plan, gridIn({-0.01, 0.0, 0.10}, {0.01, 0.03, 0.11}), 0.0, 0.005), 0);  // not at the end
}

TEST(ClamshellGrasp, FarNeighbourDoesNotMatter) {
  const Heightfield sand = flatSand(0.0);
  const std::vector<Obstacle> neighbours = {pebble("far", {0.1, 0.1, 0.0}, {0.14, 0.13, 0.03})};
  const ClamshellGraspPlan plan = planClamshellGrasp(targetAt({0, 0, 0.012}, {1, 0, 0}), sand, neighbours);
  ASSERT_EQ(plan.status, GraspPlanStatus::kOk);
  EXPECT_EQ(plan.yaws_tried, 1);
  EXPECT_NEAR(plan.yaw, 0.0, 1e-12);
  EXPECT_TRUE(plan.blocking.empty());
}

TEST(ClamshellGrasp, NeighboursOnAllSidesBlock) {
  const Heightfield sand = flatSand(0.0);
  const std::vector<Obstacle> neighbours = {
      pebble("north", {-0.01, 0.035, 0.0}, {0.01, 0.075, 0.012}),
      pebble("south", {-0.01, -0.075, 0.0}, {0.01, -0.035, 0.012}),
      pebble("east", {0.035, -0.01, 0.0}, {0.075, 0.01, 0.012}),
      pebble("west", {-0.075, -0.01, 0.0}, {-0.035, 0.01, 0.012}),
  };
  const ClamshellGraspSettings s;
  const ClamshellGraspPlan plan = planClamshellGrasp(targetAt({0, 0, 0.012}, {1, 0, 0}), sand, neighbours, s);
  ASSERT_EQ(plan.status, GraspPlanStatus::kBlocked);
  EXPECT_EQ(plan.yaws_tried, 1 + static_cast<int>(s.yaw_candidates.size()));
  // The first orientation (hinge along x) comes down on north and south.
  EXPECT_TRUE(contains(plan.blocking, "north"));
  EXPECT_TRUE(contains(plan.blocking, "south"));
  for (const std::string id : {"north", "south", "east", "west"}) {
    EXPECT_TRUE(contains(plan.blocking_all, id)) << id;
    EXPECT_NE(plan.reason.find(id), std::string::npos) << plan.reason;
  }
  EXPECT_STREQ(toString(plan.status), "blocked");
  EXPECT_NEAR(plan.yaw, plan.nominal_yaw, 1e-12);
}

TEST(ClamshellGrasp, TooSmallAndTooLargeTargets) {
  const Heightfield sand = flatSand(0.0);
  const ClamshellGraspPlan small = planClamshellGrasp(targetAt({0, 0, 0.005}, {1, 0, 0}, 0.01), sand, {});
  EXPECT_EQ(small.status, GraspPlanStatus::kTooSmall);
  EXPECT_FALSE(small.reason.empty());
  EXPECT_EQ(small.yaws_tried, 0);
  const ClamshellGraspPlan large = planClamshellGrasp(targetAt({0, 0, 0.03}, {1, 0, 0}, 0.1), sand, {});
  EXPECT_EQ(large.status, GraspPlanStatus::kTooLarge);
  EXPECT_FALSE(large.reason.empty());
  // The bounds themselves are taken.
  EXPECT_EQ(planClamshellGrasp(targetAt({0, 0, 0.005}, {1, 0, 0}, 0.02), sand, {}).status, GraspPlanStatus::kOk);
  EXPECT_EQ(planClamshellGrasp(targetAt({0, 0, 0.005}, {1, 0, 0}, 0.08), sand, {}).status, GraspPlanStatus::kOk);
}

TEST(ClamshellGrasp, InvalidSettingsAndInputsThrow) {
  EXPECT_EQ(ClamshellGraspSettings{}.validate(), "");
  const Heightfield sand = flatSand(0.0);
  const GraspTarget target = targetAt({0, 0, 0.01}, {1, 0, 0});
  const std::vector<std::function<void(ClamshellGraspSettings&)>> breakers = {
      [](ClamshellGraspSettings& s) { s.jaw_radius = 0.0; },
      [](ClamshellGraspSettings& s) { s.open_angle = 0.0; },
      [](ClamshellGraspSettings& s) { s.open_angle = kClamshellPi; },
      [](ClamshellGraspSettings& s) { s.clearance = -0.001; },
      [](ClamshellGraspSettings& s) { s.max_tilt = 2.0; },
      [](ClamshellGraspSettings& s) { s.yaw_candidates = {std::nan("")}; },
      [](ClamshellGraspSettings& s) { s.min_size = 0.05, s.max_size = 0.04; },
      [](ClamshellGraspSettings& s) { s.min_size = 0.0; },
      [](ClamshellGraspSettings& s) { s.max_size = 0.1; },  // > 2 jaw_radius
      [](ClamshellGraspSettings& s) { s.rim_segments = 10; },
      [](ClamshellGraspSettings& s) { s.rings = 1; },
  };
  for (size_t i = 0; i < breakers.size(); ++i) {
    ClamshellGraspSettings s;
    breakers[i](s);
    EXPECT_NE(s.validate(), "") << i;
    EXPECT_THROW(planClamshellGrasp(target, sand, {}, s), std::invalid_argument) << i;
    EXPECT_THROW(clamshellJawMeshes(ClamshellGraspPlan{}, s), std::invalid_argument) << i;
  }
  EXPECT_THROW(planClamshellGrasp(targetAt({0, 0, 0}, {0, 0, 0}), sand, {}), std::invalid_argument);
  EXPECT_THROW(planClamshellGrasp(targetAt({std::nan(""), 0, 0}, {1, 0, 0}), sand, {}), std::invalid_argument);
  EXPECT_THROW(planClamshellGrasp(target, Heightfield{}, {}), std::invalid_argument);
  EXPECT_THROW(planClamshellGrasp(target, sand, {Obstacle{TriangleMesh{}, "empty"}}), std::invalid_argument);
}

TEST(ClamshellGrasp, Deterministic) {
  const Heightfield sand = sandOf([](double x, double y) { return 0.004 * std::sin(40.0 * x) * std::cos(30.0 * y); });
  const std::vector<Obstacle> neighbours = {pebble("pebble", {-0.01, 0.035, 0.0}, {0.01, 0.075, 0.012})};
  const GraspTarget target = targetAt({0.003, -0.002, 0.012}, {1, 0.1, 0.05});
  const ClamshellGraspPlan a = planClamshellGrasp(target, sand, neighbours);
  const ClamshellGraspPlan b = planClamshellGrasp(target, sand, neighbours);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.yaw, b.yaw);
  EXPECT_EQ(a.lowered_to_z, b.lowered_to_z);
  EXPECT_EQ(a.yaws_tried, b.yaws_tried);
  EXPECT_EQ(a.blocking, b.blocking);
  EXPECT_TRUE(a.T_world_gripper.matrix() == b.T_world_gripper.matrix());
}

}  // namespace
}  // namespace tactex::planning
