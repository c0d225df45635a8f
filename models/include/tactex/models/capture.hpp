#pragma once
// The capture format (tactex-capture/1): what sensing writes and offline refinement reads.
// Specification: notebooks_docs/capture-format.md; schema: schemas/tactex-capture-1.schema.json.
//
//   capture.yaml   format, camera {width, height, fx, fy, cx, cy, depth_scale}, T_world_camera
//                  (optional), frames [{index, state, depth, color, mask?, time}], actions
//                  [{after_state, type, ...}], objects [{id, mask_value, symmetric}],
//                  ground_truth {poses {ID: [[x y z qx qy qz qw] per state]}}
//   depth/*.png    16-bit PNG, depth / depth_scale (millimetres by default), 0 = no measurement
//   color/*.png    8-bit RGB PNG
//   masks/*.png    16-bit PNG instance mask values (0 = background)

#include <tactex/models/camera.hpp>
#include <tactex/models/pose.hpp>
#include <tactex/models/rgbd_frame.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace tactex {

inline constexpr const char* kCaptureFormat = "tactex-capture/1";

struct CaptureFrameInfo {
  int index = 0;          // 0, 1, 2, ... in file order
  int state = 0;          // scene state the frame shows (changes only through an action)
  std::string depth;      // path relative to the capture folder
  std::string color;      // relative path, "" when the capture has no colour
  std::string mask;       // relative path, "" when there is no ground-truth mask
  double time = 0.0;      // s
};

/// What moved the scene between state `after_state` and `after_state + 1`, as generic numbers and
/// text; pushes map to and from it with toCaptureAction / fromCaptureAction (action_io.hpp).
struct CaptureAction {
  int after_state = 0;
  std::string type;                                   // e.g. "translate"
  std::map<std::string, std::vector<double>> numbers;  // SI units
  std::map<std::string, std::string> text;
};

struct CaptureObject {
  std::string id;
  std::uint16_t mask_value = 0;
  bool symmetric = false;
};

struct Capture {
  std::string root;  // folder holding capture.yaml (set by readCapture)
  Intrinsics intrinsics;
  double depth_scale = 0.001;                // m per depth unit
  std::optional<Isometry3> T_world_camera;   // unknown for some real data
  std::vector<CaptureFrameInfo> frames;
  std::vector<CaptureAction> actions;
  std::vector<CaptureObject> objects;        // ground truth, simulation only
  std::map<std::string, std::vector<PoseVector>> ground_truth_poses;  // id -> pose per state

  int stateCount() const;  // 1 + largest frame state; 0 without frames
  /// Indices into `frames` of the frames of one state, in order.
  std::vector<size_t> framesOfState(int state) const;
  PinholeCamera camera() const;  // identity T_world_camera when unknown
};

/// Reads and checks capture.yaml in `folder` (or the file itself): format version, keys and types,
/// frame files present. Throws InputError "PATH: problem" on any defect.
Capture readCapture(const std::string& folder);

/// Loads frame i: depth (status kValid where > 0, else kNoMeasurement), colour and mask when present.
/// Throws InputError naming the image file when it is missing, unreadable, of the wrong size or of
/// the wrong bit depth / channel count.
RgbdFrame loadFrame(const Capture& capture, size_t i);

/// Writes a capture into a staging folder beside `folder`; commit() renames it into place (replacing
/// an earlier capture there), so a reader never sees half a capture. Without commit() the
/// destructor removes the staging folder.
class CaptureWriter {
 public:
  CaptureWriter(const std::string& folder, const Intrinsics& intrinsics,
                std::optional<Isometry3> T_world_camera, double depth_scale = 0.001);
  ~CaptureWriter();
  CaptureWriter(const CaptureWriter&) = delete;
  CaptureWriter& operator=(const CaptureWriter&) = delete;

  /// Appends a frame of `state`; writes depth, colour (if any) and mask (if any) PNGs now.
  /// Throws std::invalid_argument when the frame's size differs from the intrinsics.
  void addFrame(const RgbdFrame& frame, int state);
  void addAction(const CaptureAction& action);
  void setObjects(const std::vector<CaptureObject>& objects);
  void setGroundTruthPoses(const std::map<std::string, std::vector<PoseVector>>& poses);

  /// Folder where extra outputs (e.g. preview/) may be written before commit().
  const std::string& stagingFolder() const { return staging_; }
  /// Writes capture.yaml and renames the staging folder to the final folder.
  void commit();

 private:
  std::string folder_;
  std::string staging_;
  Capture capture_;
  bool committed_ = false;
};

}  // namespace tactex
