#pragma once
// Exact collision checks for push planning with FCL (signed distances by libccd's GJK / EPA): what the
// potential field's raster approximates. Footprints are extruded to prisms of one common height, so
// 3D distances between them are the 2D distances on the plane.
//  - the object: its concave hull, simplified by 1 mm (simplifyPolygon), cut into convex pieces
//    (convexPieces), one prism each;
//  - obstacles: the obstacle points (thinned on a 5 mm grid) as points, the other footprints as the
//    prisms of their convex hulls (conservative; simplified by 1 mm), the outside of the table (its convex hull) as one
//    large box beyond each edge.
// The robot's reach is checked analytically, as in the field.

#include <tactex/planning/problem.hpp>

#include <array>
#include <memory>
#include <vector>

namespace tactex::planning {

class SceneCollision {
 public:
  /// Throws std::invalid_argument when the problem fails validate().
  explicit SceneCollision(const PlanningProblem& problem);
  ~SceneCollision();
  SceneCollision(const SceneCollision&) = delete;
  SceneCollision& operator=(const SceneCollision&) = delete;

  /// Signed distance (m) of the object's footprint placed at c to the nearest obstacle: the gap when
  /// apart, minus a penetration depth when overlapping (of the first overlapping pair found).
  double signedDistance(const Configuration& c) const;
  /// Signed distance of any convex polygon (plane frame, e.g. a gripper finger's outline) to the
  /// obstacles (the object itself is not one).
  double polygonDistance(const std::vector<Vec2>& convex_polygon) const;
  bool inReach(const Configuration& c) const;
  const Reach& reach() const;
  /// Clear by `margin` (m) and in reach.
  bool admissible(const Configuration& c, double margin) const { return inReach(c) && signedDistance(c) >= margin; }
  /// Every configuration along the path (linearly between its points, sampled every `step` m of
  /// motion, the turn counted at the footprint's radius) admissible; `first_bad` gets the index of
  /// the segment that is not.
  bool pathFree(const std::vector<Configuration>& path, double margin, double step, size_t* first_bad = nullptr) const;

  size_t objectPieces() const;  // convex pieces of the object's hull
  size_t obstacles() const;     // collision objects standing for obstacles
  long queries() const { return queries_; }  // signedDistance calls so far

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  mutable long queries_ = 0;
};

/// Triangles (index triples, counter-clockwise) of a simple counter-clockwise polygon, by ear clipping.
std::vector<std::array<int, 3>> triangulatePolygon(const std::vector<Vec2>& polygon);

/// Convex pieces (vertex index lists, counter-clockwise) covering a simple counter-clockwise polygon:
/// its ear-clipping triangles merged across every diagonal whose removal keeps the union convex
/// (Hertel and Mehlhorn; at most four times the fewest pieces possible). A rectangle is one piece.
std::vector<std::vector<int>> convexPieces(const std::vector<Vec2>& polygon);

}  // namespace tactex::planning
