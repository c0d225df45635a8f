#pragma once
// What `tactex explore` writes (exploration issue), into a folder that is published whole:
//   models/ID.ply          points, normals, colours (the model's own frame obj_0)
//   masks/STATE_ID.png     the model's projected mask in every state (0 / 255)
//   overlays/              change sets per push, segmentation per state, the planned pushes
//   capture/               the run as a capture (written while it runs)
//   trace.jsonl            one record per push
//   report.html            one self-contained page: the scene, segmentations, model views, errors
//   summary.json           the contract of schemas/summary.schema.json
// Ground truth (the capture's masks and poses, the true meshes) is read here only, to score.

#include <tactex/experiments/explorer.hpp>
#include <tactex/models/scene.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tactex::experiments {

/// What a run knows beyond the loop's result.
struct ExploreRunInfo {
  std::string scene;                           // the scene's name (file, or "... (embedded)")
  std::uint64_t seed = 0;
  const std::vector<SceneObject>* true_objects = nullptr;  // true meshes (simulation), for model accuracy
  std::optional<Eigen::Vector2d> table_size;   // m, the true table (centred at the world origin), for the plane error
  bool pictures = true;                        // overlays/
  std::string capture;                         // the capture holding the ground truth; "" = FOLDER/capture
};

/// The headline figures of summary.json (NaN where there is no ground truth).
struct ObjectScore {
  std::string id, true_id;
  bool movable = true;
  std::string stop_reason;
  int pushes = 0;
  double recall = NAN, false_positive_rate = NAN, iou = NAN;
  double recall_grabcut = NAN, false_positive_rate_grabcut = NAN;  // the last mask refined by GrabCut
  double chamfer_mean_m = NAN, chamfer_p95_m = NAN, completeness = NAN;
  size_t points = 0;
  // Pose chain errors from state 0, median over the states after the first push (pose_error):
  double sequential_trans_m = NAN, sequential_rot_deg = NAN;  // as tracked
  double refined_trans_m = NAN, refined_rot_deg = NAN;        // after the multi-view refinement (refine.enabled)
};

struct ExploreScores {
  std::vector<ObjectScore> objects;
  std::vector<std::string> unmatched_true_objects;
  double translate_push_error_median_m = NAN;  // |executed - planned| centre motion, translational pushes
  double rotate_push_error_median_deg = NAN;   // |executed - planned| turn, rotational pushes
  double tracking_error_median_m = NAN, tracking_error_median_deg = NAN;
  double plane_angle_error_deg = NAN, plane_distance_error_m = NAN;
};

/// Scores the run against the capture's ground truth (info.capture, by default `folder`/capture)
/// and writes everything else into `folder`.
ExploreScores writeExploreOutputs(const std::string& folder, const ExploreResult& result, const ExploreSettings& settings,
                                  const ExploreRunInfo& info);

}  // namespace tactex::experiments
