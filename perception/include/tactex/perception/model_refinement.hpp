#pragma once
// Multi-view refinement of one object's poses (refinement issue): instead of the chain of pairwise
// tracking estimates, every pose of the object is solved together (solvers/multiview_refinement.hpp)
// from the change sets of all its transitions, and the model is rebuilt from the refined poses
// (thesis Eq. 3.2 replayed).
//
//   views   one per pose of the object: the states between two of its transitions see it standing
//           still, so they are one view. Its points are the change sets that show the object there:
//           C+ of the transition that brought it (camera frame of that state) and C- of the one
//           that took it away, those where the object's surface is near-planar (max_curvature),
//           with the normal of that plane;
//   gauge   the first view (the object before it was first moved: the model frame obj_0);
//   priors  each tracked transition's motion, with the tracking ICP's information J^T W J normalised
//           to one correspondence and scaled by 1 / prior_sigma^2. Untracked transitions give no
//           prior: only overlap can tie the views on their two sides.
//   turns   before the solve, at every link between views that a relocalized or untracked transition
//           spans, a global search over the turn about the support's normal (turn_search.hpp): the
//           chain after a link taken the wrong way round turns back before the local solve starts.

#include <tactex/models/image.hpp>
#include <tactex/perception/object_model.hpp>
#include <tactex/perception/observation.hpp>
#include <tactex/perception/turn_search.hpp>
#include <tactex/solvers/multiview_refinement.hpp>

#include <string>
#include <vector>

namespace tactex::perception {

/// The multi-view settings for change sets: a gate wide enough for the drift of a chain of pushes,
/// sigma and loss at the depth noise after five frames.
solvers::MultiViewSettings modelRefinementDefaults();

struct ModelRefinementSettings {
  solvers::MultiViewSettings multiview = modelRefinementDefaults();
  double prior_sigma = 0.001;  // m: a tracking estimate's information is its ICP's J^T W J normalised to
                               // one correspondence, / prior_sigma^2 (one registration's residuals share
                               // their errors: n of them are not n times as sure)
  double fallback_rotation_sigma_deg = 1.0;  // deg ... a tracked transition without an information
  double fallback_translation_sigma = 0.002;  // m ... matrix gets this diagonal one
  int min_view_points = 50;   // views with fewer points are left out (their states keep their tracked
                              // pose relative to the nearest view kept before them)
  bool whole_views = true;           // SceneTracker::refineModel: views are the object's projected masks
                                     // (where the observed depth is within mask_depth_tolerance of the
  double mask_depth_tolerance = 0.01;  // model's, m), not only its change sets (refineModelPoses' masks)
  int edge_margin = 0;               // px: points this close to the border of their mask are left out (the
                                     // curvature test already drops silhouettes; small objects need their edges)
  int normal_window = 2;             // px: a point's normal is the PCA of the object's points in this
                                     // window (2 r + 1)^2 ...
  double normal_max_distance = 0.01; // m ... within this of it;
  double max_curvature = 0.2;        // a point whose window is less planar (smallest eigenvalue over their
                                     // sum; 1/3 is isotropic) is left out: corners, silhouettes' mixed pixels
                                     // (0.08 also dropped a box's edges and a mug's handle, which hold its turn)
  TurnSearchSettings turn_search;    // at weak links (relocalized or untracked), when a support normal is given
  std::string validate() const;  // "" when usable
};

enum class ModelRefinementStatus {
  kOk,            // refined (solvers status ok or not converged: see multiview)
  kTooFewViews,   // fewer than two views: nothing to refine, poses unchanged
  kDisconnected,  // some views share nothing with the first: those keep their sequential poses
  kFailed,        // the solver failed: poses unchanged
};
const char* toString(ModelRefinementStatus status);

/// The turn search at one weak link (see turn_search.hpp).
struct LinkTurnSearch {
  int state = 0;  // the first state after the link (the state of the view after it)
  TurnSearchResult search;
};

struct ModelRefinementResult {
  ModelRefinementStatus status = ModelRefinementStatus::kTooFewViews;
  std::vector<Isometry3> T_camera_obj_sequential;  // per state 0 .. lastState(), as tracked
  std::vector<Isometry3> T_camera_obj_refined;     // per state, refined (= sequential where not refined)
  std::vector<int> view_states;                    // per view: the state whose camera frame it is in
  std::vector<size_t> view_points;                 // per view: change-set points kept (locally planar)
  std::vector<bool> view_connected;
  int priors = 0;                                  // tracked transitions used as priors
  std::vector<LinkTurnSearch> turn_searches;       // one per weak link searched, in chain order
  solvers::MultiViewResult multiview;              // pairs, costs, iterations of the solve
  double seconds = 0.0;
};

/// Refines `model`'s poses from its change sets; `observations` are the tracker's views of every
/// state. `object_masks` (per state; an empty image: none), when given, replace the change sets of
/// the views whose state has one: the object's whole visible surface there (e.g. its projected mask
/// where the view agrees with the model), not only what changed. Throws std::invalid_argument on
/// misuse (settings that fail validate(), too few observations for the model's states, masks of
/// another size). `support_normal_camera` is the support's normal in the camera frame (the object's
/// vertical in obj_0, the camera frame of its first state); zero: no turn search.
ModelRefinementResult refineModelPoses(const ObjectModel& model, const std::vector<Observation>& observations,
                                       const ModelRefinementSettings& settings = {},
                                       const std::vector<Image<std::uint8_t>>* object_masks = nullptr,
                                       const Eigen::Vector3d& support_normal_camera = Eigen::Vector3d::Zero());

/// The model built again (Eq. 3.2) from its transitions with the pose chain `T_camera_obj` (one per
/// state 0 .. lastState()): each transition's motion becomes T_camera_obj(s + 1) T_camera_obj(s)^-1,
/// its points, normals and colours are taken from `observations`; the tracked flags, the movable
/// flag and the information matrices are kept. Throws std::invalid_argument when the chain or the
/// observations do not cover the model's states, or the model holds points no transition made.
ObjectModel rebuildModel(const ObjectModel& model, const std::vector<Isometry3>& T_camera_obj,
                         const std::vector<Observation>& observations);

}  // namespace tactex::perception
