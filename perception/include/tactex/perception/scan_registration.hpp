#pragma once
// Registration of a set of range scans with no initial guess (refinement issue, `tactex refine-scans`):
//   1. each scan downsampled, normals (PCA, turned towards the scan's sensor);
//   2. coarse global registration of every pair: FPFH features (Rusu et al. 2009) matched under
//      PCL's SampleConsensusPrerejective (Buch et al. 2013);
//   3. pairwise point-to-plane ICP from the coarse estimate; a pair whose ICP converges with enough
//      overlap (fitness) and a small residual is an edge of the overlap graph;
//   4. sequential poses chained along the graph's maximum-overlap spanning tree from the first scan;
//   5. the joint multi-view refinement (solvers/multiview_refinement.hpp) over every pair of the
//      registered scans (loop closures included).
// Scans that no edge ties to the first one are reported unregistered, not guessed.

#include <tactex/solvers/multiview_refinement.hpp>

#include <tactex/models/pose.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace tactex::perception {

/// The joint refinement's settings for range scans: the pairs start within a few tenths of a
/// millimetre (pairwise ICP), so a tight gate (1.5 mm) and loss (0.3 mm) keep the silhouettes'
/// grazing matches out; 6000 source points per scan.
solvers::MultiViewSettings scanRefinementDefaults();

struct ScanRegistrationSettings {
  double voxel = 0.002;                  // m: scans are downsampled to this for ICP and refinement
  double normal_radius = 0.01;           // m: PCA neighbourhood of the normals
  int normal_neighbors = 30;             // at most this many neighbours
  Eigen::Vector3d sensor = Eigen::Vector3d(0.0, 0.0, 1.0);  // m, in every scan's frame: normals are
                                         // turned towards it (the Stanford scans' scanner side; a
                                         // camera-frame cloud would use the origin)
  double feature_voxel = 0.005;          // m: keypoint spacing of the coarse registration
  double feature_normal_radius = 0.012;  // m
  double feature_radius = 0.025;         // m: FPFH support
  int ransac_iterations = 4000;          // SampleConsensusPrerejective iterations per pair (~1 ms each
                                         // on the bunny's ~1500 keypoints)
  int ransac_randomness = 5;             // each sample picks among this many nearest features
  double ransac_similarity = 0.9;        // edge-length similarity of the prerejection (0..1)
  double ransac_inlier_distance = 0.0075;  // m
  double ransac_inlier_fraction = 0.2;   // of the source keypoints, for a coarse estimate to count
  std::vector<double> icp_distances = {0.01, 0.005, 0.0025};  // m: pairwise ICP gates, coarse to fine
  double min_overlap = 0.3;              // fitness (source points within the last gate) for an edge
  double max_edge_rmse = 0.0015;         // m: point-to-plane RMS residual of an edge at most
  solvers::MultiViewSettings refinement = scanRefinementDefaults();  // the joint refinement (its
                                         // candidate pairs are the overlap graph's edges; the first
                                         // scan is its fixed view)
  std::uint64_t seed = 0;                // the RANSAC's random choices
  std::string validate() const;          // "" when usable
};

struct ScanInput {
  std::string name;
  std::vector<Eigen::Vector3f> points;  // m, the scan's own frame
};

/// One pair's pairwise registration (T_i_j maps scan j into scan i).
struct ScanEdge {
  int i = 0, j = 0;
  bool coarse_found = false;      // the RANSAC reached its inlier fraction
  double coarse_inliers = 0.0;    // fraction of j's keypoints
  Isometry3 T_i_j = Isometry3::Identity();
  double fitness = 0.0;           // after ICP
  double rmse = 0.0;              // m
  bool accepted = false;          // an edge of the overlap graph
  bool in_tree = false;           // used by the sequential chain
};

enum class ScanRegistrationStatus {
  kOk,              // every scan registered
  kPartlyRegistered,  // some scans overlap nothing that ties them to the first: unregistered
  kTooFewScans,     // fewer than two scans with points
};
const char* toString(ScanRegistrationStatus status);

struct ScanRegistrationResult {
  ScanRegistrationStatus status = ScanRegistrationStatus::kTooFewScans;
  std::vector<bool> registered;                      // per scan
  std::vector<Isometry3> T_first_scan_sequential;    // per scan (identity where unregistered)
  std::vector<Isometry3> T_first_scan_refined;       // per scan (identity where unregistered)
  std::vector<ScanEdge> edges;                       // every pair tried
  solvers::MultiViewResult refinement;
  std::vector<std::vector<Eigen::Vector3f>> points, normals;  // per scan as registered (downsampled)
  double seconds_features = 0.0, seconds_coarse = 0.0, seconds_icp = 0.0, seconds_refinement = 0.0, seconds_total = 0.0;
};

/// Registers `scans` (the first one defines the frame). Settings that fail validate() throw
/// std::invalid_argument; scans without points are unregistered.
ScanRegistrationResult registerScans(const std::vector<ScanInput>& scans, const ScanRegistrationSettings& settings = {});

}  // namespace tactex::perception
