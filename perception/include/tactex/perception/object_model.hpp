#pragma once
// The 3D model of one object built from change sets (thesis Sec. 3.2, Eq. 3.1-3.2):
// O_n = T O_(n-1) u T C- u C+. The model is stored in its own frame "obj_0", the camera frame of the
// state it was first seen moving from, so that inserting never re-transforms old points; the pose
// chain T_camera_obj (per state) says where it stood. Each state's change sets are kept, so a later
// refinement can re-solve all poses together.

#include <tactex/models/image.hpp>
#include <tactex/models/pose.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace tactex::perception {

struct ObjectModelSettings {
  double voxel = 0.002;  // m: points closer than a voxel merge (running mean of position, normal, colour)
  std::string validate() const;
};

/// The change sets of one transition (state -> state + 1), as the model holds them.
struct ModelTransition {
  int from_state = 0;
  std::vector<std::uint32_t> minus_pixels;  // C-, pixels of the old view
  std::vector<std::uint32_t> plus_pixels;   // C+, pixels of the new view
  std::vector<Eigen::Vector3f> minus;       // C- points, camera frame of the old view
  std::vector<Eigen::Vector3f> plus;        // C+ points, camera frame of the new view
  Isometry3 T_motion = Isometry3::Identity();  // camera frame: old object points -> new
  bool tracked = false;                     // T_motion came from a tracking result with status ok
  bool relocalized = false;                 // ... found by relocalization (the whole model registered to the
                                            // new view, SceneTracker::relocalize), not by tracking from near
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();  // of T_motion: the tracking
                                            // ICP's J^T W J (rotation first, left twist in the new view's
                                            // frame, m^2 per m^2 of residual); zero when unknown
};

class ObjectModel {
 public:
  explicit ObjectModel(std::string id, int first_state, const ObjectModelSettings& settings = {});

  const std::string& id() const { return id_; }
  const ObjectModelSettings& settings() const { return settings_; }
  int firstState() const { return first_state_; }
  int lastState() const { return first_state_ + static_cast<int>(T_camera_obj_.size()) - 1; }
  bool knowsState(int state) const { return state >= first_state_ && state <= lastState(); }
  /// Pose of the model in the camera frame at `state` (identity at firstState()); throws
  /// std::out_of_range for states it does not know.
  const Isometry3& T_camera_obj(int state) const;

  /// Thesis Eq. (3.2) for the transition state -> state + 1 (state must be lastState()): the model
  /// moves with `T_motion` (camera frame), C- moves with it, C+ is added as seen; when the transition
  /// is not `tracked`, the motion is unknown: the points so far are archived as a segment (they still
  /// describe the states up to from_state), the pose chain moves by the best estimate and the model
  /// restarts from C+ alone, so wrong poses never mix two images of the object. Points with a NaN
  /// coordinate are skipped; normals and colours may be empty or one per point.
  void addTransition(ModelTransition transition, const std::vector<Eigen::Vector3f>& minus_normals,
                     const std::vector<Eigen::Vector3f>& plus_normals, const std::vector<Rgb8>& minus_colors,
                     const std::vector<Rgb8>& plus_colors);
  /// A push that moved nothing: the pose chain grows by identity, nothing is added.
  void addStillState();

  /// Inserts points given in the camera frame of `state` (voxel deduplication).
  void insert(int state, const std::vector<Eigen::Vector3f>& points_camera, const std::vector<Eigen::Vector3f>& normals_camera,
              const std::vector<Rgb8>& colors);

  /// The points that describe the object in `state`: the current ones, or those of an earlier
  /// segment (see addTransition) for the states before its restart.
  const std::vector<Eigen::Vector3f>& pointsAt(int state) const;
  int segmentStart() const { return segment_start_; }  // first state of the current points
  size_t segments() const { return archived_.size() + 1; }

  // Model points in the obj_0 frame (one per occupied voxel).
  const std::vector<Eigen::Vector3f>& points() const { return points_; }
  const std::vector<Eigen::Vector3f>& normals() const { return normals_; }  // unit, or NaN
  const std::vector<Rgb8>& colors() const { return colors_; }
  const std::vector<std::uint32_t>& weights() const { return weights_; }  // observations merged per point
  size_t size() const { return points_.size(); }
  const std::vector<ModelTransition>& transitions() const { return transitions_; }

  /// Two objects in one model (touching objects that moved together until a push moved one of
  /// them): moves the points with take[i] (i over points()) into a new model `id` with this model's
  /// first state, pose chain and movability; every transition's change-set points and every earlier
  /// segment's points go to the part whose points are nearer (obj_0 frame; farther than
  /// `max_distance` from both: dropped). Throws std::invalid_argument when take has the wrong size.
  ObjectModel splitOff(const std::vector<bool>& take, std::string id, double max_distance = 0.02);

  /// false once a push aimed at it produced no change set (blocked, too heavy or fixed).
  bool movable = true;

 private:
  std::string id_;
  int first_state_;
  ObjectModelSettings settings_;
  std::vector<Isometry3> T_camera_obj_;  // per state from first_state_
  std::vector<Eigen::Vector3f> points_, normals_;
  std::vector<Eigen::Vector3f> sum_points_, sum_normals_;
  std::vector<Eigen::Vector3f> sum_colors_;
  std::vector<std::uint32_t> color_weights_;  // observations with a colour merged per point
  std::vector<Rgb8> colors_;
  std::vector<std::uint32_t> weights_;
  std::unordered_map<std::uint64_t, std::uint32_t> voxel_index_;
  std::vector<ModelTransition> transitions_;
  struct Segment {
    int first_state = 0, last_state = 0;
    std::vector<Eigen::Vector3f> points;
  };
  std::vector<Segment> archived_;
  int segment_start_ = 0;
  void restart(int state);
  void keepPoints(const std::vector<bool>& keep);  // the current points with keep[i], index rebuilt
};

}  // namespace tactex::perception
