#pragma once
// The exploration configuration (exploration issue): one struct per YAML section, the same structs
// the modules use. configs/explore/default.yaml lists every key with its default.
//
//   filter:     perception::ObservationSettings (noisy-pixel filter, normals)
//   perception: support plane, candidates, the initial push
//   tracking:   change sets, ICP tracking, models, projection (perception::SceneTrackerSettings)
//   planner:    planning::PlannerSettings, with `push` (push geometry) and `footprint`
//   explore:    frames per state, budgets, the stopping rule
//   refine:     multi-view refinement of each object's poses when it is done (perception::ModelRefinementSettings)

#include <tactex/perception/initial_push.hpp>
#include <tactex/perception/scene_perception.hpp>
#include <tactex/perception/scene_tracker.hpp>
#include <tactex/planning/footprint.hpp>
#include <tactex/planning/potential.hpp>
#include <tactex/planning/push_geometry.hpp>
#include <tactex/planning/scene_problem.hpp>
#include <tactex/planning/turn_response.hpp>

#include <cstdint>
#include <string>

namespace tactex::experiments {

struct PerceptionSection {
  perception::PlaneFitSettings plane;
  perception::CandidateSettings candidates;
  perception::InitialPushSettings initial_push;
};

struct PlanningSection {
  planning::PlannerSettings planner;
  planning::PushGeometrySettings push;  // finger size and gap come from the manipulator's robot spec
  planning::FootprintSettings footprint;
  planning::SceneObstacleSettings obstacles;
  double height_fraction = 0.35;  // of the object's height above the support: where the fingers push ...
  double min_height = 0.015;      // m ... at least this ...
  double max_height = 0.05;       // m ... and at most this, and at most tip_fraction of half the
  double tip_fraction = 0.8;      // footprint's depth along the push (perception::InitialPushSettings)
  double max_rotation_shift = 0.05;  // m: a rotational push whose quasi-static centre of rotation would
                                     // carry the footprint's centre farther turns by less
  double rotation_shift_slack = 1.5;  // the turned centre, its quasi-static shift taken this many times
                                      // over, must stay in reach (turns drag 1.3-1.4x farther)
  planning::TurnResponseSettings turn_response;  // arcs scaled by how far the object turned for
                                                 // earlier ones (per object and finger count)
};

struct ExploreLoopSettings {
  int frames = 5;                  // static frames sensed per state (thesis Sec. 3.3)
  int max_pushes = 16;             // per object, the initial push included
  int max_objects = 20;            // objects explored at most (a guard against a loop that never ends)
  int max_stuck_pushes = 2;        // consecutive plans whose pushes moved nothing tracked end the object
                                   // ("stuck") ...
  int max_landings = 4;            // ... not counting up to this many whose fingers landed on the object
                                   // (the footprint then grows by where they landed)
  // The stopping rule (thesis Ch. 5: until the object is fully known). Either test ends an object;
  // a non-positive value turns that test off.
  double stop_rotation_deg = 360.0;  // cumulative perceived rotation about the support's normal
  int growth_window = 3;             // pushes ...
  double min_growth = 0.02;          // ... over which the model must grow by more than this fraction
  double known_overlap = 0.3;        // a candidate this much on the projected mask of a model explored (or
                                     // found not movable) is that model
  double tried_distance = 0.03;      // m: a candidate this close to one that could not be pushed is it
  int min_model_points = 300;        // a model split off by a push (tracking.split_motions) is explored when this large
  std::string validate() const;
};

struct RefineSection {
  bool enabled = true;  // multi-view refinement of an object's poses when its exploration ends, the model
                        // rebuilt from them (perception/model_refinement.hpp)
  perception::ModelRefinementSettings model;
  std::string validate() const;
};

/// The tracker's defaults for exploration: masks also drop pixels where the view sees past the model
/// (ProjectionSettings::see_through_tolerance 1.5 cm).
perception::SceneTrackerSettings defaultTracking();

struct ExploreSettings {
  std::uint64_t seed = 0;  // every random choice (sensor noise, RANSAC) flows from it
  perception::ObservationSettings filter;
  PerceptionSection perception;
  perception::SceneTrackerSettings tracking = defaultTracking();  // its observation, plane and candidates come
                                                                  // from the sections above
  PlanningSection planning;                   // YAML section `planner`
  ExploreLoopSettings explore;
  RefineSection refine;

  /// The tracker's settings with the filter and perception sections fanned out into it.
  perception::SceneTrackerSettings trackerSettings() const;
  /// Scene perception alone (filter, support plane with the seed, candidates): what `inspect` runs.
  perception::ScenePerceptionSettings scenePerceptionSettings() const;
  std::string validate() const;  // "" when usable, else "section.key: problem"
};

/// Reads a configuration strictly: unknown keys, wrong types and invalid values are InputErrors
/// "NAME:LINE: section.key: problem". Keys left out keep their defaults.
ExploreSettings parseExploreSettings(const std::string& yaml_text, const std::string& name);
ExploreSettings loadExploreSettings(const std::string& path);

/// The effective configuration as JSON text (every key, the same names as the YAML).
std::string exploreSettingsJson(const ExploreSettings& settings);

}  // namespace tactex::experiments
