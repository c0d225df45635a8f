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

}  // namespace tactex
