// FCL checks (collision.hpp) against distances worked out by hand on the canonical problems.

#include "problems.hpp"

#include <tactex/planning/collision.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace tactex::planning {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(Triangulation, EarClippingCoversAConcavePolygon) {
  const std::vector<Vec2> L = {{0, 0}, {0.16, 0}, {0.16, 0.06}, {0.06, 0.06}, {0.06, 0.16}, {0, 0.16}};
  const auto triangles = triangulatePolygon(L);
  ASSERT_EQ(triangles.size(), 4u);
  double area = 0.0;
  for (const auto& t : triangles) {
    const double a = signedArea({L[static_cast<size_t>(t[0])], L[static_cast<size_t>(t[1])], L[static_cast<size_t>(t[2])]});
    EXPECT_GT(a, 0.0);
    area += a;
  }
  EXPECT_NEAR(area, signedArea(L), 1e-12);
}

TEST(Triangulation, ConvexPiecesMergeTrianglesWhileConvex) {
  const std::vector<Vec2> L = {{0, 0}, {0.16, 0}, {0.16, 0.06}, {0.06, 0.06}, {0.06, 0.16}, {0, 0.16}};
  const auto pieces = convexPieces(L);
  EXPECT_EQ(pieces.size(), 2u);  // an L needs two
  double area = 0.0;
  for (const auto& p : pieces) {
    std::vector<Vec2> outline;
    for (const int v : p) outline.push_back(L[static_cast<size_t>(v)]);
    area += signedArea(outline);
  }
  EXPECT_NEAR(area, signedArea(L), 1e-12);
  // A rectangle with extra vertices along its sides: one piece.
  const std::vector<Vec2> rectangle = {{0, 0}, {0.05, 0}, {0.1, 0}, {0.1, 0.03}, {0.1, 0.06}, {0.05, 0.06}, {0, 0.06}, {0, 0.03}};
  EXPECT_EQ(convexPieces(rectangle).size(), 1u);
}

TEST(SceneCollision, DistancesToTheTableEdgeAWallAndOverlaps) {
  const PlanningProblem empty = test::emptyTable({0.0, 0.05});
  const SceneCollision free_table(empty);
  // The 10 x 6 cm box at (0, 0.05): its top edge (y = 0.08) is 0.32 m from the table's (y = 0.4); the
  // footprint, from points thinned on a 4 mm grid, lies up to 2 mm inside the true outline.
  EXPECT_NEAR(free_table.signedDistance({0.0, 0.05, 0.0}), 0.32, 2e-3);
  // Turned by 90 deg it reaches y = 0.10: 0.30 m.
  EXPECT_NEAR(free_table.signedDistance({0.0, 0.05, 90.0 * kDeg}), 0.30, 2e-3);
  // Moved so that it hangs 2 cm over the +x edge: negative.
  EXPECT_LT(free_table.signedDistance({0.57, 0.05, 0.0}), 0.0);

  const SceneCollision walled(test::wallOnOneSide());  // points along x = 0.09
  EXPECT_NEAR(walled.signedDistance({0.0, 0.05, 0.0}), 0.04, 2e-3);
  EXPECT_NEAR(walled.signedDistance({0.02, 0.05, 0.0}), 0.02, 2e-3);
  EXPECT_LT(walled.signedDistance({0.06, 0.05, 0.0}), 0.0);  // the wall runs through the box
  EXPECT_TRUE(walled.admissible({0.0, 0.05, 0.0}, 0.01));
  EXPECT_FALSE(walled.admissible({0.035, 0.05, 0.0}, 0.01));
  // Reach: the base is at (0, -0.55), 0.25 .. 0.85 m.
  EXPECT_FALSE(walled.admissible({-0.5, 0.3, 0.0}, 0.0));
  EXPECT_GT(walled.queries(), 0);
  EXPECT_EQ(walled.objectPieces(), 1u);  // a box: one convex piece
}

TEST(SceneCollision, PathsThroughAWallAreNotFreeAroundItAre) {
  const SceneCollision walled(test::wallOnOneSide());
  size_t bad = 99;
  EXPECT_FALSE(walled.pathFree({{0.0, 0.05, 0.0}, {0.2, 0.05, 0.0}}, 0.005, 0.005, &bad));
  EXPECT_EQ(bad, 0u);
  EXPECT_TRUE(walled.pathFree({{0.0, 0.05, 0.0}, {-0.1, 0.05, 0.0}, {-0.1, 0.1, 30.0 * kDeg}}, 0.005, 0.005));
}

TEST(SceneCollision, ConvexPolygonsSuchAsFingers) {
  const SceneCollision walled(test::wallOnOneSide());
  // An 8 mm square finger centred 2 cm left of the wall: 1.6 cm from it.
  EXPECT_NEAR(walled.polygonDistance(test::rectanglePolygon({0.07, 0.0}, 0.008, 0.008)), 0.016, 1e-3);
  EXPECT_LT(walled.polygonDistance(test::rectanglePolygon({0.09, 0.0}, 0.008, 0.008)), 0.0);
}

}  // namespace
}  // namespace tactex::planning
