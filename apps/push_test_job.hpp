#pragma once
// `tactex push-test`: planning and execution alone (planning issue). Each movable object's model is
// an ORACLE: its true mesh surface where it faces the camera, sampled (no sensor noise, no
// occlusion by other objects), so the footprint is what a good model would give; the other objects
// are known footprints (their true meshes). N planned pushes per object are executed in the
// simulator, and the planned and executed motions compared.

#include <tactex/models/scene.hpp>
#include <tactex/planning/potential.hpp>
#include <tactex/planning/push_geometry.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tactex {

struct PushTestOptions {
  std::string out;                    // output folder (push_test.json; replaced atomically)
  int pushes = 3;                     // planned pushes per movable object (each: translate, then rotate)
  std::uint64_t seed = 0;             // the oracle's surface samples
  planning::PlannerSettings planner;  // config section `planner`
  double sample_spacing = 0.003;      // m: oracle surface samples about this far apart
  std::string validate() const;
};

struct PushRecord {
  std::string scene;                  // the scene's source (file, or "lone NAME" for a YCB object)
  std::string object;
  int round = 0;                      // which planned push of this object
  std::string type;                   // translate | rotate
  std::string status;                 // the executed push's status, or why it was not executed
  double planned_m = 0.0, executed_m = 0.0;        // translation of the footprint's centre
  double planned_deg = 0.0, executed_deg = 0.0;    // rotation about the vertical
  double error = 0.0;                 // translate: |executed - planned| (m); rotate: |turn error| (deg)
  double unwanted = 0.0;              // translate: |rotation| (deg); rotate: |centre translation| (m)
  double gripper_clearance_m = 0.0;   // FCL: fingers to the obstacles along the path
  bool executed = false;
};

struct PushTestSummary {
  std::vector<PushRecord> pushes;
  double translate_median_error_m = 0.0, translate_median_unwanted_rot_deg = 0.0;
  double rotate_median_error_deg = 0.0, rotate_median_unwanted_trans_m = 0.0;
  int collisions = 0;                 // pushes that touched a static object
  int out_of_reach = 0;               // pushes after which the object's centre left the reach
  int planned = 0, executed = 0;
  int simulation_failures = 0;        // pushes on which MuJoCo diverged or flung the object over 0.5 m (the world was rebuilt, that
                                      // object's remaining pushes skipped)
  double seconds_planning = 0.0, seconds_physics = 0.0;
};

PushTestSummary runPushTest(const Scene& scene, const PushTestOptions& options);
/// The same over several scenes, one after the other, into one summary (push_test.json).
PushTestSummary runPushTest(const std::vector<Scene>& scenes, const PushTestOptions& options);

}  // namespace tactex
