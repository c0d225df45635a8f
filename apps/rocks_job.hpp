#pragma once
// tactex rocks --scene S --out D [--seed K] [--model superquadric|surface] [--stage perception|cycle]
// (rock sampling issues): the paper's range sensor over a simulated terrain, the perception chain
// (experiments/rock_perception.hpp: features, selection, contours, superquadrics or deformable
// surfaces) and, for the cycle, clam-shell grasps one rock after another in MuJoCo, sensing again
// after each (experiments/rock_cycle.hpp, sim/rock_site.hpp). Writes the paper's pictures, a
// contact sheet of the grasps and summary.json, scored against the scene's ground truth.
// notebooks_docs/rocks.md.

#include <tactex/experiments/rock_perception.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tactex {

struct RocksOptions {
  std::string scene;                  // terrain scene (tactex-scene/2)
  std::string out;                    // output folder (replaced when complete)
  std::optional<std::uint64_t> seed;  // overrides the scene's seed (sand, rocks, sensor noise)
  std::string stage = "cycle";        // perception: the first capture's perception only; cycle: grasp
                                      // one rock after another, sensing again after each (part II)
  int terrains = 1;                   // > 1: that many terrains, seeds seed, seed + 1, ... (pooled scores)
  std::string model = "superquadric";  // or surface: deformable surfaces too (rock paper Sec. 4)
  std::string fit_error = "solina-bajcsy";  // the superquadric's error function: paper, solina-bajcsy or radial
  int footprint_stride = experiments::RockPerceptionSettings{}.footprint_stride;  // RockPerceptionSettings
  bool enclose_points = experiments::RockPerceptionSettings{}.fit.enclose_points;  // SuperquadricFitSettings
  bool pictures = true;
  std::string validate() const;
};

struct RocksSummary {
  int rocks = 0, graspable = 0, graspable_detected = 0;
  int starts = 0, detections = 0, detections_matched = 0;
  double recall = 0.0, precision = 0.0, contour_iou_median = 0.0;
  double size_error_median = 0.0, center_error_median = 0.0;  // fraction, m
  double size_error_full_view_median = 0.0;  // the fit to the true exposed part's vertices (DetectionScore::size_error_full_view)
  double perception_s = 0.0, wall_time_s = 0.0;               // features + selection + contours + fits
  // Per detection, for pooling over terrains: IoU (detections on a rock), size and centre errors (matched, fitted).
  std::vector<double> ious, size_errors, size_errors_full_view, center_errors, surface_distances;
  double surface_distance_median = -1.0;  // m (-1: no surfaces)
  // The cycle (stage cycle): perception_s then sums every capture's perception.
  int grasp_graspable = 0, grasp_attempted = 0, grasp_succeeded = 0;  // rocks (ground truth)
  int grasps = 0, holding = 0, lifted_rocks = 0;  // grasps executed, came up holding, rocks lifted in all
  double planning_s = 0.0, physics_wall_s = 0.0, physics_sim_s = 0.0;
};

/// Throws InputError naming the file for a missing or malformed scene; nothing is written then. With
/// terrains > 1, D/terrains/seed_K/ holds each terrain's outputs and D/summary.json the pooled scores.
RocksSummary runRocks(const RocksOptions& options);

}  // namespace tactex
