#pragma once
// What the scene adds to a planning problem (thesis Sec. 4.1, planning issue part 3), from one
// organized view: the points above the support that are obstacles, and the support's outline.
// The object's own points and its current candidate segment are not obstacles (or the start would
// be inadmissible): every connected region of above-plane pixels that the object's projection
// touches is left out whole.

#include <tactex/models/point_cloud.hpp>
#include <tactex/models/pose.hpp>

#include <vector>

namespace tactex::planning {

struct SceneObstacleSettings {
  double support_margin = 0.008;  // m: points this close to the plane are support, not obstacles
  double max_height = 0.5;        // m: points higher above the plane are not on it
  double own_distance = 0.015;    // m: regions within this (in the plane) of the object's points are its own
  double support_tolerance = 0.01;  // m: points this close to the plane outline the support
};

struct SceneObstacles {
  std::vector<Vec2> points;   // obstacle points, plane frame
  std::vector<Vec2> support;  // the support's outline (convex hull of its points), counter-clockwise
};

/// `cloud` in the reference frame of `T_ref_plane` (NaN where not valid), `own` the object's points
/// in the plane frame.
SceneObstacles sceneObstacles(const OrganizedCloud& cloud, const Isometry3& T_ref_plane, const std::vector<Vec2>& own,
                              const SceneObstacleSettings& settings = {});

}  // namespace tactex::planning
