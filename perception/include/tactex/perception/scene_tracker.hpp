#pragma once
// Following whatever moved between the states of a static camera (thesis Ch. 3): per transition the
// change sets, which object they belong to, its motion, the model update (Eq. 3.2), and masks by
// projection (Sec. 3.4). Used by `tactex track` and by exploration; works on any capture.

#include <tactex/perception/candidates.hpp>
#include <tactex/perception/change_sets.hpp>
#include <tactex/perception/color_border.hpp>
#include <tactex/perception/hole_fill.hpp>
#include <tactex/perception/model_refinement.hpp>
#include <tactex/perception/object_model.hpp>
#include <tactex/perception/projection.hpp>
#include <tactex/perception/support_plane.hpp>
#include <tactex/perception/tracking.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace tactex::perception {

struct SceneTrackerSettings {  // one config fans out to the steps
  ObservationSettings observation;
  PlaneFitSettings plane;
  CandidateSettings candidates;
  ChangeSetSettings change_sets;
  TrackingSettings tracking;
  ObjectModelSettings model;
  ProjectionSettings projection;  // splats are at least model.voxel wide
  bool fill_to_support = true;    // segmentation masks (projectedMask) add columns from the rim of
                                  // each model's footprint down to the plane (supportColumns): the
                                  // lower sides the camera never measured, for objects standing on
                                  // the support. Tracking does not use them
  bool fill_by_color = true;  // ... and where depth cannot decide (the object's foot at the support's
                              // height, unmeasured strips along its silhouette), a column pixel whose
                              // colour is nearer the object's just above than the support's around
  HoleFillSettings hole_fill;  // segmentation masks' enclosed holes filled where the view shows the object's
                               // surface (fillEnclosedHoles); tracking does not use them
  ColorBorderSettings color_border;  // segmentation masks' borders settled by the colour image
                                     // (settleBorderByColor); tracking does not use them
  double support_margin = 0.008;  // m: points this close to the plane are support, never matched by ICP
  bool unmeasured_is_far = true;  // a pixel no frame of a view measured, whose ray passes beyond the
                                  // support (nothing in range, not a shadow): the other view's point
                                  // there above the plane (by support_margin) is the closer one, in C+
                                  // (appeared) or C- (vanished); see step
  int min_moved_pixels = 150;     // fewer changed pixels on any object: nothing moved
  int min_component_pixels = 12;  // changed regions (8-connected) smaller than this are flicker
  double max_motion = 0.2;        // m: changed regions farther than this from the object's are not its motion
  double max_push_distance = 0.05;  // m: a push this close to an object's points was aimed at it
  bool enlarge_change_sets = true;  // thesis end of Sec. 3.2: C- and C+ are enlarged with the views of
  int enlarge_below = 1000000;      // earlier states when either has fewer pixels than this (default:
                                    // always, the thesis's "maximise the change set sizes") ...
  int enlarge_states = 3;           // ... using the best of the views of the last this many states
  bool initial_from_previous = false;  // start ICP from the object's previous motion, then identity (else identity only)
  double max_tilt_deg = 30.0;  // deg: a motion that tilts the plane's normal more than this is inconsistent
                               // with an object pushed on its support (a box's 90 / 120 deg symmetric flip)
  double max_free_space = 0.1;    // a motion that puts more than this fraction of the model's points where
                                  // the new view sees through them (observed depth farther by
                                  // free_space_margin at every pixel within free_space_lateral) is
                                  // inconsistent: a box turned by a quarter too much matches its change
                                  // sets but not the view; >= 1 off
  double free_space_margin = 0.01;  // m, at least; tau(z) of the change sets when larger
  double free_space_lateral = 0.006;  // m: a model this far off (drift) does not count along its silhouette
  int free_space_min_points = 100;  // models with fewer points are not tested
  double free_space_grazing_deg = 15.0;  // deg: model points whose normal is within this of perpendicular to
                                        // their camera ray are not tested (a face seen edge-on: its few
                                        // pixels measure what lies behind it); 0: every point
  bool split_motions = false;  // a new model whose change sets no single motion explains is tried as two
  double split_distance = 0.005;  // m: change-set points the estimate carries this close to the other view
                                  // are the first object, the rest the second (see SceneTracker::step);
  double split_min_explained = 0.7;  // the two motions must carry this share of the change-set points onto
  double split_min_gain = 0.2;       // the other view's surface, and this much more than the one motion
  double model_support_margin = 0.004;  // m: change-set points this close to the plane are not added to the
                                       // model (the table at the object's foot: mixed pixels, noise); 0 off
  bool split_parts = false;  // a known model whose change-set motion the view contradicts on part of it
                             // only (two touching objects modelled as one until a push moved one of
                             // them) is split: the part the view sees through where the motion puts
                             // it, and finds where it stood, becomes a model of its own (see step).
                             // Off: it also split the potted meat can (one object) in scripted pushes
  bool other_motions = true;  // a push that also moved another known model (at least min_moved_pixels of
                              // its projected mask turned farther: it left them) reports it, keeps its
                              // pixels out of the pushed model and registers it apart (see step)
  bool relocalize = true;  // an inconsistent or unconverged motion is recovered, when it can be, by
                           // registering the whole model to the new view (see SceneTracker::step) ...
  double relocalize_max_free_space = 0.03;  // ... accepted when the view sees through at most this
                                            // fraction of the model; ...
  double relocalize_tie = 0.05;  // ... of the hypotheses whose score (fitness less free space: the share
                                 // of the model the view explains less the share it contradicts) is
                                 // within this of the best (the view cannot tell them apart: a
                                 // near-symmetric mug), the smallest turn is kept; ...
  double relocalize_turn_cost = 0.1;  // ... the score less this per half turn of the motion: a push turns
                                      // an object by tens of degrees, and a box's half-turned twin that
                                      // explained 0.09 more of a model than its true, 2 degree, motion
                                      // (the tabletop's cereal box, one 9 cm push) is not kept
  double relocalize_min_fitness = 0.0;  // a hypothesis registered with a lower fitness is not accepted (on top
                                        // of tracking.min_fitness); 0: that alone
  double relocalize_placed_max_distance = 0.03;  // m: the hypotheses placed where the object now shows itself
                                                // (onto C+, and the half turns of accepted ones) are registered
                                                // from this correspondence distance down (wider coarse stages
                                                // skipped): they start within a few cm, and a wide gate lets the
                                                // side the view shows but the model lacks pull them off the true
                                                // turn (a potted meat can, 34 deg, ended at 15-27); 0: every stage
  std::string validate() const;
};

enum class StepOutcome {
  kMoved,          // one object moved and was tracked (see tracking.status)
  kNothingMoved,   // no change set: a pushed object is marked not movable
};
const char* toString(StepOutcome outcome);

/// A registration of the whole model that the view accepts (relocalization, see SceneTracker::step).
struct RelocalizationHypothesis {
  double free_space = 0.0;  // fraction of the model the view sees through
  double turn = 0.0;        // rad, the rotation angle of its motion
  double fitness = 1.0;     // fraction of the model's registered points with a correspondence in the view
};
/// The hypothesis relocalization keeps: of those whose score is within `tie` of the best (alike to
/// the view), the smallest turn; -1 when there is none. The score is the fitness less the free space,
/// less `turn_cost` per half turn (|turn| / pi). The fitness counts: a box's half-turned twin that
/// hides the model's measured side behind the faces the view shows is seen through nowhere, but
/// explains less of the model than the true pose. The turn cost is a prior on the push: where the
/// twin still explains a little more (a model whose registration at the true pose fell short), the
/// half turn costs more than that.
int pickRelocalization(const std::vector<RelocalizationHypothesis>& accepted, double tie, double turn_cost = 0.0);

struct StepReport {
  int from_state = 0;                 // transition from_state -> from_state + 1
  StepOutcome outcome = StepOutcome::kNothingMoved;
  std::string model;                  // id of the moved (or pushed, not movable) model; "" if none
  bool new_model = false;             // the model was created by this step
  ChangeSets change_sets;             // as first computed (with the model's old mask)
  size_t minus = 0, plus = 0;         // change-set sizes used (after enlargement)
  int enlarged_with = -1;             // state whose view enlarged the change sets, -1 if none
  TrackingResult tracking;
  double tilt_deg = 0.0;              // angle by which the motion turns the support's normal
  double free_space = 0.0;            // fraction of the moved model's points the new view sees through (-1: not tested)
  bool relocalized = false;           // the motion came from registering the whole model (recovery)
  struct OtherMotion {                // another known model the same push moved (other_motions)
    std::string model;
    size_t minus = 0;                 // its changed pixels: where it stood and stands no more
    bool tracked = false;             // registered to the new view; else its model restarts (unknown motion)
    Isometry3 T_motion = Isometry3::Identity();  // camera frame, when tracked
    double free_space = -1.0;         // of the registration, when tracked
  };
  std::vector<OtherMotion> also_moved;
  std::string split_model;            // two objects in one: the second's new model ("" none), split off by
                                      // two motions (split_motions) or as the part that stood still (split_parts) ...
  TrackingResult split_tracking;      // ... and its motion
  std::array<double, 2> split_explained{{-1.0, -1.0}};  // tried: share of change-set points one / two motions explain
  double seconds_change_sets = 0.0, seconds_tracking = 0.0, seconds_model = 0.0, seconds_total = 0.0;
};

class SceneTracker {
 public:
  explicit SceneTracker(const PinholeCamera& camera, const SceneTrackerSettings& settings = {});

  /// The first state: support plane and candidates. Returns the plane fit (status not ok: later
  /// steps still run, without excluding the support from ICP).
  const PlaneFitResult& start(Observation first);

  /// The next state, after a push. `pushed_camera` is where the robot pushed (camera frame, m) when
  /// known: if nothing moved, the object there is marked not movable.
  StepReport step(Observation next, const std::optional<Eigen::Vector3d>& pushed_camera = std::nullopt);

  /// Multi-view refinement of model `id` (perception/model_refinement.hpp), its views the
  /// surfaceMask of each state (settings.whole_views) or its change sets; when it refined anything (status ok or disconnected) the model is rebuilt from the refined
  /// poses in place, so that masks, later tracking and outputs use them. Throws std::out_of_range
  /// for an unknown id, std::invalid_argument on misuse (see refineModelPoses).
  ModelRefinementResult refineModel(const std::string& id, const ModelRefinementSettings& settings = {});

  const std::vector<ObjectModel>& models() const { return models_; }
  const std::vector<Observation>& observations() const { return observations_; }
  const PlaneFitResult& plane() const { return plane_; }
  const CandidateResult& candidates() const { return candidates_; }  // of the first state

  /// The model's mask in `state` by projection (thesis Sec. 3.4), occlusion-tested against that view;
  /// with fill_to_support, completed below the model down to the support (fillToSupport); with
  /// hole_fill.enabled, its enclosed holes filled where the view shows the object (fillEnclosedHoles); with
  /// color_border.enabled, its border settled on the view's colour image (settleBorderByColor). The
  /// segmentation: tracking itself uses what the model holds only.
  ProjectedMask projectedMask(const ObjectModel& model, int state) const;
  /// The pixels of the view of `state` that see the object's surface where the pose chain puts it:
  /// foreground, reliable, and within `depth_tolerance` (m) of the projected model's depth at some
  /// pixel within 2 px (the splats' holes closed).
  Image<std::uint8_t> surfaceMask(const ObjectModel& model, int state, double depth_tolerance) const;
  /// The change sets alone: C+ of (state - 1 -> state) and C- of (state -> state + 1), as stored.
  Image<std::uint8_t> partialMask(const ObjectModel& model, int state) const;
  /// Per pixel of the view of `state`: 1 where the point is not the support (plane + margin) and reliable.
  const std::vector<std::uint8_t>& foreground(int state) const { return foreground_.at(static_cast<size_t>(state)); }

 private:
  std::vector<std::uint8_t> foregroundOf(const Observation& view) const;
  /// Keeps the change-set pixels that belong to one object (the changed regions around the largest
  /// one, or the one most on `old_mask`, within max_motion of it). Uses change_flags_ as workspace.
  void keepObjectChanges(ChangeSets& c, const Observation& P, const Observation& Q, const Image<std::uint8_t>* old_mask);
  void markNotMovable(const Eigen::Vector3d& pushed_camera, int state, StepReport& report);
  /// Points (object frame) projected at T_camera_obj into `view`, occlusion-tested against its depth.
  ProjectedMask projectAt(const std::vector<Eigen::Vector3f>& points_obj, const Isometry3& T_camera_obj,
                          const Observation& view) const;
  /// The projection of the model's points alone (no fill): what tracking and refinement use.
  ProjectedMask heldMask(const ObjectModel& model, int state) const;
  /// Adds to `out` (the projection of points_obj into `view`) the pixels of the support columns under
  /// the model (supportColumns) that the view does not contradict.
  void fillToSupport(ProjectedMask& out, const std::vector<Eigen::Vector3f>& points_obj, const Isometry3& T_camera_obj,
                     const Observation& view) const;
  struct Relocalization {
    bool ok = false;
    solvers::IcpResult registration;  // T_target_source: the motion (camera frame)
    double free_space = -1.0, tilt_deg = 0.0;
  };
  Relocalization relocalize(const ObjectModel& model, int n, const Observation& Q, const std::vector<std::uint8_t>& use_Q,
                            const std::vector<std::uint32_t>& plus, const Isometry3& estimate) const;

  PinholeCamera camera_;
  SceneTrackerSettings settings_;
  std::vector<Observation> observations_;
  std::vector<std::vector<std::uint8_t>> foreground_;
  std::vector<size_t> measured_;  // per state: the reliable pixels of its view
  PlaneFitResult plane_;
  std::vector<std::uint8_t> beyond_support_;  // per pixel: its ray misses the support's measured extent
  CandidateResult candidates_;
  std::vector<ObjectModel> models_;
  std::vector<int> moved_model_;  // per transition: index of the model that moved, -1 none, -2 several
  int next_id_ = 0;
  // Per pixel, zero between calls: keepObjectChanges' workspace, kept so that a step touches only the
  // changed pixels instead of clearing (and first touching) whole-image masks.
  std::vector<std::uint8_t> change_flags_;
};

}  // namespace tactex::perception
