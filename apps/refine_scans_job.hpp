#pragma once
// tactex refine-scans DIR --out D: registers a folder of range scans with no initial guess (the
// refinement issue; perception/scan_registration.hpp) and writes D/summary.json and D/merged.ply.
// The scans are those a `bun.conf` in DIR lists (Stanford format, in its order; the first defines
// the frame), else every .ply file in DIR sorted by name. bun.conf's poses are read only to score.

#include <tactex/perception/scan_registration.hpp>
#include <tactex/solvers/multiview_refinement.hpp>

#include <string>

namespace tactex {

struct RefineScansOptions {
  std::string folder;  // the scans
  std::string out;     // output folder (replaced when complete)
  perception::ScanRegistrationSettings registration;
};

struct ScanScore {
  std::string file;
  bool registered = false;
  bool scored = false;  // bun.conf gave its pose
  double sequential_rot_deg = 0.0, sequential_trans_m = 0.0;  // vs bun.conf, relative to the first scan,
  double refined_rot_deg = 0.0, refined_trans_m = 0.0;        // translation at the scan's centroid
};

/// How well a set of poses makes the scans agree: point-to-plane residuals over the overlap graph's
/// pairs (solvers::pairResiduals, the joint refinement's gate and sources), pooled over the pairs.
/// Computed for the sequential, refined and reference (bun.conf) poses when every scan is registered
/// and scored: it tells whether the reference itself is as consistent as the poses scored against it.
struct PoseConsistency {
  bool computed = false;
  double sequential_rmse = 0.0, refined_rmse = 0.0, reference_rmse = 0.0;  // m
  size_t sequential_correspondences = 0, refined_correspondences = 0, reference_correspondences = 0;
  std::vector<solvers::PairReport> sequential, refined, reference;  // per pair
};

struct RefineScansSummary {
  perception::ScanRegistrationResult result;
  std::vector<ScanScore> scans;
  PoseConsistency consistency;
  double seconds_total = 0.0;  // reading included
};

/// Throws InputError naming the file for a missing folder, an unreadable scan list or scan.
RefineScansSummary refineScans(const RefineScansOptions& options);

}  // namespace tactex
