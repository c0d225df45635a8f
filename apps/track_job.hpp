#pragma once
// tactex track: follows whatever moved between the states of a capture (thesis Ch. 3) and writes
// per state the change sets, the segmentation, the object models and track.json with the scores
// where the capture has ground truth.

#include <tactex/models/scene.hpp>
#include <tactex/perception/scene_tracker.hpp>

#include <string>
#include <vector>

namespace tactex {

struct TrackOptions {
  std::string capture;      // capture folder
  std::string out;          // output folder (replaced when complete)
  std::string scene;        // optional scene file: true centroids for the tracking error
  bool grabcut = true;      // also refine the projected masks with GrabCut and score both
  bool pictures = true;     // write the per-state pictures
  perception::SceneTrackerSettings tracker;
  std::string validate() const;
};

/// One model's figures over the capture (ground-truth parts negative / empty when unknown).
struct TrackedModelSummary {
  std::string id, truth;          // perception's id, the matched true id ("" when unknown)
  bool movable = true, symmetric = false;
  int pushes = 0;                 // transitions in which it moved
  int tracked = 0;                // of those with tracking status ok
  std::vector<double> translation_errors, rotation_errors_deg;  // per tracked push, m / deg
  double final_recall = -1, final_false_positive_rate = -1, final_iou = -1;   // projected mask, last state
  double final_recall_grabcut = -1, final_false_positive_rate_grabcut = -1, final_iou_grabcut = -1;
  size_t partial_labelled = 0, partial_correct = 0, partial_truth = 0;  // partial masks, summed over states
};

struct TrackSummary {
  int states = 0;
  std::vector<perception::StepReport> steps;
  std::vector<TrackedModelSummary> models;
  double seconds_total = 0.0;
};

/// Runs scene perception and the tracker over every state of the capture; writes options.out/
/// (track.json, models/*.ply, changes_stateNNN.png, segmentation_stateNNN.png) unless out is empty.
TrackSummary trackCapture(const TrackOptions& options);
/// The same with the scene given (options.scene is then ignored); `scene` may be null.
TrackSummary trackCapture(const TrackOptions& options, const Scene* scene);

}  // namespace tactex
