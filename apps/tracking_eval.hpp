#pragma once
// tactex eval-tracking: the change-set / tracking / segmentation figures of the change sets issue,
// over scripted pushes of the default scene and of YCB objects, several seeds, Kinect noise.

#include <tactex/perception/scene_tracker.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tactex {

struct TrackingEvalOptions {
  int seeds = 3;               // sensor-noise seeds (0 .. seeds-1, plus `seed`)
  std::uint64_t seed = 0;      // first seed
  int pushes = 6;              // scripted pushes per object
  int frames = 5;              // static frames per state
  std::string data_dir;        // TACTEX_DATA_DIR: YCB objects are evaluated when it is set
  bool default_scene = true;   // the embedded default scene's objects, one after another
  bool ycb = true;             // each YCB object alone on the table
  bool color_variant = true;   // also score the thesis's colour changes (use_color on)
  std::string work;            // keep the captures here, one per run ("" = a temporary folder, removed)
  perception::SceneTrackerSettings tracker;
  std::string validate() const;
};

/// Simulates, tracks and prints the figures (per object and pooled). Returns 0.
int evaluateTracking(const TrackingEvalOptions& options);

/// `base` (its table, camera, robot) with its objects replaced by the YCB object `name` of
/// `data_dir`/objects/ycb alone, near the table's centre; source "lone NAME". InputError when the
/// mesh cannot be loaded.
Scene loneYcbScene(const Scene& base, const std::string& data_dir, const std::string& name);

}  // namespace tactex
