#pragma once
// 2D footprints of objects on the table (world xy, metres): convex hulls and the tests the scene
// checks need (overlap between objects, containment in the table rectangle).

#include <tactex/models/mesh.hpp>
#include <tactex/models/pose.hpp>

#include <vector>

namespace tactex {

/// A convex polygon, counter-clockwise, without repeated or collinear points (m).
using Polygon2 = std::vector<Vec2>;

/// Convex hull of points (Andrew's monotone chain), counter-clockwise. Fewer than 3 points come
/// back when the points are all equal (1) or collinear (2, the extreme ones).
Polygon2 convexHull(std::vector<Vec2> points);

/// Footprint of a mesh posed at T_world_mesh: convex hull of its vertices' world xy.
Polygon2 footprint(const TriangleMesh& mesh, const Isometry3& T_world_mesh);

/// True when convex polygons a and b overlap by more than `tolerance` (m) along every separating-axis
/// candidate (separating-axis test); polygons that merely touch do not intersect.
bool convexPolygonsIntersect(const Polygon2& a, const Polygon2& b, double tolerance = 1e-4);

/// Smallest distance (m) between convex polygons a and b; 0 when they intersect.
double polygonDistance(const Polygon2& a, const Polygon2& b);

/// True when p lies in the axis-aligned rectangle [min, max], allowing `tolerance` (m) outside it.
bool pointInRectangle(const Vec2& p, const Vec2& min, const Vec2& max, double tolerance = 1e-4);

/// True when every vertex of the polygon lies in the rectangle (so, being convex, all of it does).
bool polygonInRectangle(const Polygon2& polygon, const Vec2& min, const Vec2& max, double tolerance = 1e-4);

}  // namespace tactex
