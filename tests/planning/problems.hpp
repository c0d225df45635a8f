#pragma once
// Canonical planning problems shared by the planners' tests (plane frame = the default scene's
// world xy): the default 1.2 x 0.8 m table and robot reach, and a 10 x 6 cm box's footprint.

#include <tactex/models/footprint.hpp>
#include <tactex/models/scene.hpp>
#include <tactex/planning/problem.hpp>

#include <cmath>
#include <vector>

namespace tactex::planning::test {

inline std::vector<Vec2> rectanglePolygon(const Vec2& centre, double w, double h, double theta = 0.0) {
  const std::vector<Vec2> corners = {{-w / 2, -h / 2}, {w / 2, -h / 2}, {w / 2, h / 2}, {-w / 2, h / 2}};
  return transformPolygon(corners, Vec2::Zero(), theta, centre);
}

/// Points filling a w x h rectangle at 2.5 mm: what a model's projection looks like.
inline std::vector<Vec2> rectanglePoints(const Vec2& centre, double w, double h, double theta = 0.0) {
  std::vector<Vec2> points;
  for (double x = -w / 2; x <= w / 2 + 1e-9; x += 0.0025)
    for (double y = -h / 2; y <= h / 2 + 1e-9; y += 0.0025) points.emplace_back(x, y);
  return transformPolygon(points, Vec2::Zero(), theta, centre);
}

/// Points along the segment a-b every 5 mm (an obstacle wall seen from above).
inline std::vector<Vec2> wall(const Vec2& a, const Vec2& b) {
  std::vector<Vec2> points;
  const int n = static_cast<int>(std::ceil((b - a).norm() / 0.005));
  for (int i = 0; i <= n; ++i) points.push_back(a + (b - a) * (static_cast<double>(i) / n));
  return points;
}

/// The empty default table with a 10 x 6 cm box at `at`.
inline PlanningProblem emptyTable(const Vec2& at = {0.0, 0.05}, double theta = 0.0) {
  PlanningProblem p;
  p.object = computeFootprint(rectanglePoints(at, 0.10, 0.06, theta));
  p.table = rectanglePolygon({0.0, 0.0}, 1.2, 0.8);
  p.reach = {{0.0, -0.55}, 0.25, 0.85};
  return p;
}

/// A wall 4 cm to the box's right, all along the table.
inline PlanningProblem wallOnOneSide() {
  PlanningProblem p = emptyTable();
  p.obstacle_points = wall({0.09, -0.4}, {0.09, 0.4});
  return p;
}

/// The box in a pocket 11 cm wide (the box is 6 cm wide and needs 1 cm of clearance on each side,
/// plus the raster's cells) closed on three sides, open towards -x.
inline PlanningProblem narrowPassage() {
  PlanningProblem p = emptyTable({0.0, 0.05});
  for (const auto& w : {wall({-0.09, 0.105}, {0.09, 0.105}), wall({-0.09, -0.005}, {0.09, -0.005}),
                        wall({0.09, -0.005}, {0.09, 0.105})})
    p.obstacle_points.insert(p.obstacle_points.end(), w.begin(), w.end());
  return p;
}

/// The box at the edge of the reach: everything farther from the base than 3 cm beyond it is out.
inline PlanningProblem goalRegionOutOfReach() {
  PlanningProblem p = emptyTable({0.0, 0.05});
  p.reach.max = (p.object.centre - p.reach.base).norm() + 0.03;
  return p;
}

/// A 10 x 6 cm box boxed in by walls 2.2 cm beyond its long sides and 2.2 cm beyond its ends, centred
/// on a 1 cm grid cell: with 1 cm clearance, a 1 cm grid and 90 deg theta steps (cannotMoveSettings)
/// no other configuration is admissible.
inline PlanningProblem cannotMove() {
  const Vec2 c(0.005, 0.005);
  PlanningProblem p = emptyTable(c);
  for (const auto& w : {wall(c + Vec2(-0.072, -0.052), c + Vec2(0.072, -0.052)), wall(c + Vec2(-0.072, 0.052), c + Vec2(0.072, 0.052)),
                        wall(c + Vec2(-0.072, -0.052), c + Vec2(-0.072, 0.052)), wall(c + Vec2(0.072, -0.052), c + Vec2(0.072, 0.052))})
    p.obstacle_points.insert(p.obstacle_points.end(), w.begin(), w.end());
  return p;
}

/// Points filling a convex polygon at 2.5 mm.
inline std::vector<Vec2> fillPolygon(const std::vector<Vec2>& polygon) {
  Vec2 lo = polygon.front(), hi = lo;
  for (const Vec2& p : polygon) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  std::vector<Vec2> points;
  for (double x = lo.x(); x <= hi.x(); x += 0.0025)
    for (double y = lo.y(); y <= hi.y(); y += 0.0025)
      if (pointInPolygon(polygon, {x, y})) points.emplace_back(x, y);
  return points;
}

/// Object `target` of a simulator scene with the others as known footprints (an oracle problem:
/// footprints from the true meshes; the plane frame is the world's xy).
inline PlanningProblem sceneProblem(const Scene& scene, size_t target) {
  PlanningProblem p;
  p.object = computeFootprint(fillPolygon(footprint(scene.objects.at(target).mesh, scene.objects[target].T_world_object)));
  for (size_t i = 0; i < scene.objects.size(); ++i)
    if (i != target) p.obstacle_polygons.push_back(footprint(scene.objects[i].mesh, scene.objects[i].T_world_object));
  p.table = rectanglePolygon({0.0, 0.0}, scene.table.size.x(), scene.table.size.y());
  p.reach = {scene.robot.base, scene.robot.reach_min, scene.robot.reach_max};
  return p;
}

}  // namespace tactex::planning::test
