#pragma once
// `tactex plan TRACK_DIR --model ID --out D`: the planning issue's view of one tracked model. From a
// `tactex track` folder (track.json, models/ID.ply) and its capture's last state: the model's
// footprint on the support plane, the other models and the scene's other points above the plane as
// obstacles, the table outline from the plane's inliers, the robot's reach (with --scene), both
// planners and the push geometry. Writes D/plan.json and D/plan.png (thesis Fig. 4.1/4.2 style).

#include <tactex/planning/potential.hpp>

#include <string>

namespace tactex {

struct PlanOptions {
  std::string track;       // a `tactex track` output folder
  std::string model;       // a model id of its track.json
  std::string out;         // output folder (replaced when complete)
  std::string scene;       // optional scene file: the robot's base and reach (world frame)
  planning::PlannerSettings planner;  // config section `planner` (kind: the one whose plan gives the pushes)
  std::string validate() const;
};

struct PlanSummary {
  std::string astar_status, nlopt_status;
  double astar_seconds = 0.0, nlopt_seconds = 0.0;
  int actions = 0;
};

PlanSummary planFromTrack(const PlanOptions& options);

}  // namespace tactex
