#include <tactex/perception/scan_registration.hpp>

#include <tactex/solvers/correspondence.hpp>
#include <tactex/solvers/icp.hpp>
#include <tactex/solvers/normals.hpp>

#include <pcl/features/fpfh.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace tactex::perception {

solvers::MultiViewSettings scanRefinementDefaults() {
  solvers::MultiViewSettings s;
  s.max_correspondence_distance = 0.0015;  // m
  s.loss_scale = 0.0003;                   // m
  s.max_points_per_view = 6000;
  return s;
}

std::string ScanRegistrationSettings::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(voxel) || !positive(normal_radius) || !positive(feature_voxel) || !positive(feature_normal_radius) ||
      !positive(feature_radius) || !positive(ransac_inlier_distance) || !positive(max_edge_rmse))
    return "voxel, radii, ransac_inlier_distance and max_edge_rmse must be positive";
  if (normal_neighbors < 3) return "normal_neighbors must be at least 3";
  if (!sensor.allFinite()) return "sensor must be finite";
  if (ransac_iterations < 1 || ransac_randomness < 1) return "ransac_iterations and ransac_randomness must be at least 1";
  if (!(ransac_similarity >= 0.0 && ransac_similarity < 1.0)) return "ransac_similarity must be in [0, 1)";
  if (!(ransac_inlier_fraction >= 0.0 && ransac_inlier_fraction <= 1.0)) return "ransac_inlier_fraction must be in [0, 1]";
  if (icp_distances.empty()) return "icp_distances must not be empty";
  for (const double d : icp_distances)
    if (!positive(d)) return "icp_distances must be positive";
  if (!(min_overlap > 0.0 && min_overlap <= 1.0)) return "min_overlap must be in (0, 1]";
  if (const std::string r = refinement.validate(); !r.empty()) return "refinement: " + r;
  return "";
}

const char* toString(ScanRegistrationStatus status) {
  switch (status) {
    case ScanRegistrationStatus::kOk:
      return "ok";
    case ScanRegistrationStatus::kPartlyRegistered:
      return "partly registered";
    case ScanRegistrationStatus::kTooFewScans:
      return "too few scans";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;
using Cloud = pcl::PointCloud<pcl::PointNormal>;
using Features = pcl::PointCloud<pcl::FPFHSignature33>;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Points with finite normals as a PCL cloud.
Cloud::Ptr toPcl(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals) {
  auto cloud = std::make_shared<Cloud>();
  for (size_t k = 0; k < points.size(); ++k) {
    if (!points[k].allFinite() || !normals[k].allFinite()) continue;
    pcl::PointNormal p;
    p.x = points[k].x(), p.y = points[k].y(), p.z = points[k].z();
    p.normal_x = normals[k].x(), p.normal_y = normals[k].y(), p.normal_z = normals[k].z();
    p.curvature = 0.0f;
    cloud->push_back(p);
  }
  return cloud;
}

struct Prepared {
  std::vector<Eigen::Vector3f> points, normals;  // downsampled at `voxel`
  Cloud::Ptr keypoints;                          // at feature_voxel, with normals
  Features::Ptr features;
  std::unique_ptr<solvers::NearestNeighborTarget> target;
};

Prepared prepare(const ScanInput& scan, const ScanRegistrationSettings& s) {
  Prepared p;
  const Eigen::Vector3f sensor = s.sensor.cast<float>();
  p.points = solvers::voxelDownsample(scan.points, static_cast<float>(s.voxel));
  p.normals = solvers::estimateNormals(p.points, static_cast<float>(s.normal_radius), s.normal_neighbors, sensor);
  const std::vector<Eigen::Vector3f> coarse = solvers::voxelDownsample(scan.points, static_cast<float>(s.feature_voxel));
  const std::vector<Eigen::Vector3f> coarse_normals =
      solvers::estimateNormals(coarse, static_cast<float>(s.feature_normal_radius), s.normal_neighbors, sensor);
  p.keypoints = toPcl(coarse, coarse_normals);
  p.features = std::make_shared<Features>();
  if (!p.keypoints->empty()) {
    pcl::FPFHEstimation<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> fpfh;
    fpfh.setInputCloud(p.keypoints);
    fpfh.setInputNormals(p.keypoints);
    fpfh.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointNormal>>());
    fpfh.setRadiusSearch(s.feature_radius);
    fpfh.compute(*p.features);
  }
  const double gate = *std::max_element(s.icp_distances.begin(), s.icp_distances.end());
  p.target = std::make_unique<solvers::NearestNeighborTarget>(p.points, p.normals, static_cast<float>(gate));
  return p;
}

/// Coarse T_i_j (scan j onto scan i) by RANSAC over FPFH matches; false when none reaches the
/// inlier fraction.
bool coarse(const Prepared& i, const Prepared& j, const ScanRegistrationSettings& s, unsigned seed, ScanEdge& edge) {
  if (i.keypoints->size() < 3 || j.keypoints->size() < 3) return false;
  pcl::SampleConsensusPrerejective<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> align;
  align.setInputSource(j.keypoints);
  align.setSourceFeatures(j.features);
  align.setInputTarget(i.keypoints);
  align.setTargetFeatures(i.features);
  align.setMaximumIterations(s.ransac_iterations);
  align.setNumberOfSamples(3);
  align.setCorrespondenceRandomness(s.ransac_randomness);
  align.setSimilarityThreshold(static_cast<float>(s.ransac_similarity));
  align.setMaxCorrespondenceDistance(s.ransac_inlier_distance);
  align.setInlierFraction(static_cast<float>(s.ransac_inlier_fraction));
  // PCL's sample consensus draws with std::rand: seeded per pair, so a run is reproducible.
  std::srand(seed);
  Cloud aligned;
  align.align(aligned);
  edge.coarse_inliers = static_cast<double>(align.getInliers().size()) / static_cast<double>(j.keypoints->size());
  if (!align.hasConverged()) return false;
  edge.T_i_j.matrix() = align.getFinalTransformation().cast<double>();
  return edge.T_i_j.matrix().allFinite();
}

/// ICP of scan j onto scan i from edge.T_i_j; fills fitness, rmse and whether it is an edge.
void refinePair(const Prepared& i, const Prepared& j, const ScanRegistrationSettings& s, ScanEdge& edge) {
  solvers::IcpSettings icp;  // point-to-plane, Tukey, 1e-6 tolerances (the defaults)
  icp.max_iterations = 50;
  icp.min_correspondences = 50;
  const solvers::IcpResult r = solvers::alignIcpMultiScale(j.points, *i.target, edge.T_i_j, s.icp_distances, icp);
  if (r.status == solvers::IcpStatus::kDiverged || r.status == solvers::IcpStatus::kTooFewPoints) return;
  edge.T_i_j = r.T_target_source;
  edge.fitness = r.fitness;
  edge.rmse = r.inlier_rmse;
  edge.accepted = r.fitness >= s.min_overlap && r.inlier_rmse <= s.max_edge_rmse;
}

}  // namespace

ScanRegistrationResult registerScans(const std::vector<ScanInput>& scans, const ScanRegistrationSettings& settings) {
  const auto t0 = Clock::now();
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("registerScans: " + problem);
  ScanRegistrationResult result;
  const size_t n = scans.size();
  result.registered.assign(n, false);
  result.T_first_scan_sequential.assign(n, Isometry3::Identity());
  result.T_first_scan_refined.assign(n, Isometry3::Identity());

  auto t = Clock::now();
  std::vector<Prepared> prepared;
  prepared.reserve(n);
  for (const ScanInput& scan : scans) prepared.push_back(prepare(scan, settings));
  for (const Prepared& p : prepared) {
    result.points.push_back(p.points);
    result.normals.push_back(p.normals);
  }
  result.seconds_features = since(t);
  size_t with_points = 0;
  for (const Prepared& p : prepared) with_points += p.points.empty() ? 0 : 1;
  if (n == 0 || prepared[0].points.empty() || with_points < 2) {
    if (n > 0 && !prepared[0].points.empty()) result.registered[0] = true;
    result.status = ScanRegistrationStatus::kTooFewScans;
    result.seconds_total = since(t0);
    return result;
  }

  // 2-3. Every pair: coarse, then ICP.
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      ScanEdge edge;
      edge.i = static_cast<int>(i), edge.j = static_cast<int>(j);
      t = Clock::now();
      const auto seed = static_cast<unsigned>((settings.seed * 1000003u + i * 1009u + j) & 0x7fffffffu);
      edge.coarse_found = coarse(prepared[i], prepared[j], settings, seed, edge);
      result.seconds_coarse += since(t);
      t = Clock::now();
      if (edge.coarse_found) refinePair(prepared[i], prepared[j], settings, edge);
      result.seconds_icp += since(t);
      result.edges.push_back(edge);
    }

  // 4. The maximum-overlap spanning tree from the first scan (Prim), poses chained along it.
  result.registered[0] = true;
  for (;;) {
    int best = -1;
    for (size_t e = 0; e < result.edges.size(); ++e) {
      const ScanEdge& edge = result.edges[e];
      if (!edge.accepted || result.registered[static_cast<size_t>(edge.i)] == result.registered[static_cast<size_t>(edge.j)]) continue;
      if (best < 0 || edge.fitness > result.edges[static_cast<size_t>(best)].fitness) best = static_cast<int>(e);
    }
    if (best < 0) break;
    ScanEdge& edge = result.edges[static_cast<size_t>(best)];
    edge.in_tree = true;
    if (result.registered[static_cast<size_t>(edge.i)]) {
      result.T_first_scan_sequential[static_cast<size_t>(edge.j)] = result.T_first_scan_sequential[static_cast<size_t>(edge.i)] * edge.T_i_j;
      result.registered[static_cast<size_t>(edge.j)] = true;
    } else {
      result.T_first_scan_sequential[static_cast<size_t>(edge.i)] =
          result.T_first_scan_sequential[static_cast<size_t>(edge.j)] * edge.T_i_j.inverse();
      result.registered[static_cast<size_t>(edge.i)] = true;
    }
  }

  // 5. The joint refinement over the registered scans, every pair a candidate.
  t = Clock::now();
  std::vector<int> index;  // refinement view -> scan
  std::vector<solvers::RefinementView> views;
  std::vector<Isometry3> initial;
  for (size_t k = 0; k < n; ++k) {
    if (!result.registered[k]) continue;
    index.push_back(static_cast<int>(k));
    views.push_back({prepared[k].points, prepared[k].normals});
    initial.push_back(result.T_first_scan_sequential[k]);
  }
  solvers::MultiViewSettings refinement = settings.refinement;
  refinement.fixed_view = 0;  // the first scan (always registered, first in `views`)
  // Candidate pairs: the overlap graph's edges (tree and loop closures); pairs that overlap by a
  // sliver (opposite views meeting at their silhouettes) would only add grazing, biased matches.
  std::vector<int> view_of(n, -1);
  for (size_t v = 0; v < index.size(); ++v) view_of[static_cast<size_t>(index[v])] = static_cast<int>(v);
  std::vector<std::pair<int, int>> graph;
  for (const ScanEdge& e : result.edges)
    if (e.accepted && view_of[static_cast<size_t>(e.i)] >= 0 && view_of[static_cast<size_t>(e.j)] >= 0)
      graph.emplace_back(view_of[static_cast<size_t>(e.i)], view_of[static_cast<size_t>(e.j)]);
  result.refinement = solvers::refineMultiView(views, initial, {}, refinement, &graph);
  for (size_t v = 0; v < index.size(); ++v) {
    const auto k = static_cast<size_t>(index[v]);
    const bool usable = result.refinement.status != solvers::RefinementStatus::kFailed && result.refinement.connected[v];
    result.T_first_scan_refined[k] = usable ? result.refinement.T_world_view[v] : result.T_first_scan_sequential[k];
  }
  result.seconds_refinement = since(t);
  const bool all = std::all_of(result.registered.begin(), result.registered.end(), [](bool r) { return r; });
  result.status = all ? ScanRegistrationStatus::kOk : ScanRegistrationStatus::kPartlyRegistered;
  result.seconds_total = since(t0);
  return result;
}

}  // namespace tactex::perception
