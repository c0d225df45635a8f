#pragma once
// What a push planner is given (thesis Sec. 4.1): the object's footprint at its current pose, what
// else stands on the support, the support's outline and the robot's reach, all in the support
// plane's frame (planeFrame()). Built from points and models by the caller; planning never asks the
// simulator.

#include <tactex/planning/footprint.hpp>

#include <string>
#include <vector>

namespace tactex::planning {

/// Where the robot can push: an annulus about its base on the plane.
struct Reach {
  Vec2 base = Vec2::Zero();  // m, plane frame
  double min = 0.0;          // m: no closer to the base than this ...
  double max = 1.0;          // m: ... and no farther
};

struct PlanningProblem {
  Footprint object;                     // the object to push, at its current pose (status ok)
  std::vector<Vec2> obstacle_points;    // points above the support that are not this object's (its
                                        // model and its current candidate segment left out)
  std::vector<std::vector<Vec2>> obstacle_polygons;  // other known models' footprints (hulls)
  std::vector<Vec2> table;              // the support's outline, counter-clockwise (m)
  Reach reach;
  std::string validate() const;         // "" when usable
};

/// A configuration c = (x, y, theta) (thesis Eq. 4.1): the footprint's centre at (x, y) (m, plane
/// frame), turned by theta (rad) from its current orientation (theta = 0: no rotation).
struct Configuration {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

}  // namespace tactex::planning
