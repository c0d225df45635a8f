#pragma once
// Importers: users' real data into the capture format (notebooks_docs/capture-format.md).

#include <string>
#include <vector>

namespace tactex {

struct ImportOptions {
  std::string out;                   // capture folder (replaced atomically)
  bool same_state = false;           // all files are frames of one state (else one state per file)
  double frame_period = 1.0 / 30.0;  // s between frames

  std::string validate() const;
};

struct ImportSummary {
  int frames = 0;
  int states = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // px, estimated from the first cloud
};

/// Organized .pcd clouds (camera frame): intrinsics estimated from the first (all must agree within
/// 0.5 px), depth from z, colour when present. No T_world_camera (unknown for real data).
ImportSummary importPcd(const std::vector<std::string>& files, const ImportOptions& options);

/// A PCL grabber recording in `folder`: for each STEM_depth.tiff (16-bit depth, sorted by name) its
/// STEM_rgb.tiff and STEM.xml (<depth> focal_length_x/y, principal_point_x/y,
/// z_multiplication_factor). All frames must share the intrinsics. No T_world_camera.
ImportSummary importTiff(const std::string& folder, const ImportOptions& options);

}  // namespace tactex
