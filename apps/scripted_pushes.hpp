#pragma once
// Scripted pushes for evaluation: aimed at where an object truly is (the simulator's state), in the
// free direction that is least like the pushes before. Not a planner (that is the planning issue):
// evaluation needs pushes that move one object at a time, far enough for change sets.

#include <tactex/models/push_action.hpp>
#include <tactex/models/scene.hpp>

#include <optional>
#include <string>
#include <vector>

namespace tactex {

struct ScriptedPushSettings {
  int directions = 12;            // candidate directions, evenly spaced
  double distance_factor = 0.8;   // push distance = factor * the object's extent along the push ...
  double min_distance = 0.05;     // m ... clamped to [min, max]
  double max_distance = 0.10;     // m
  double min_clearance = 0.025;   // m: to other objects and the table edge after the push, and for the gripper
  double height_fraction = 0.35;  // of the object's height: where the fingers push (clamped 0.015..0.05 m)
  double lateral_offset = 0.2;    // of the half-width: contacts alternate this far off centre (turns the object)
  double min_depth_per_height = 0.5;  // the object's extent along the push, per unit of its height, at
                                      // least this (else it tips); the table edge must also be a quarter of its height away
  std::string validate() const;
};

/// The k-th push of `target` (k counts this object's pushes; `previous` are their directions), or
/// nullopt when no direction has the clearance. Directions within 1 deg of one in `excluded` (pushes
/// that did not move the object: the robot could not make them) are not tried.
std::optional<PushAction> scriptedPush(const Scene& scene, const std::vector<Isometry3>& T_world_objects,
                                       size_t target, int k, const std::vector<Eigen::Vector2d>& previous,
                                       const ScriptedPushSettings& settings = {},
                                       const std::vector<Eigen::Vector2d>& excluded = {});

}  // namespace tactex
