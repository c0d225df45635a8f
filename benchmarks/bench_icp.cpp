// Point-to-plane ICP on the Stanford bunny pair bun045 -> bun000 ($TACTEX_DATA_DIR/real/bunny): ours
// against PCL's and (when built with it) Open3D's, single thread.
//
//   OMP_NUM_THREADS=1 TACTEX_DATA_DIR=... build/benchmarks/tactex_bench_icp --benchmark_repetitions=10
//       --benchmark_enable_random_interleaving=true
//
// (Interleaved repetitions: on a shared machine whose speed drifts over a minute, cases run one
// after the other compare different machines.)
//
// Same inputs for all three (tests/solvers/stanford_bunny.hpp): both scans voxel-downsampled at 2 mm
// (~7k points each), our PCA normals (1 cm, <= 30 neighbours) on the target, the start 3 deg / 4 mm
// off the bun.conf truth, gates 1 cm then 5 mm, at most 30 iterations per stage. Timed: building the
// target's search structure and both stages (PCL builds its kd-tree once in setInputTarget, Open3D
// once per stage inside RegistrationICP; we build ours once). Not timed: loading, downsampling,
// normals, copying into each library's point type. What differs:
//  - Ours: Gauss-Newton on the exact SE(3) increment with Tukey weights (scale = gate / 3), exact
//    kd-tree nearest neighbours in float (a partner is searched again only once its point has left
//    the ball in which it provably stays the nearest, and the search climbs from the last partner's
//    leaf, or in the first pass from the previous point's); stops when an update is below 1e-5 m and
//    1e-5 rad (10 um, 0.0006 deg: far below the errors measured; the library's defaults, 1e-6, take
//    two more iterations for changes in the 6th digit: case ours_default_tolerances), or when two
//    updates cancel.
//  - PCL 1.13 IterativeClosestPointWithNormals<PointNormal, PointNormal, double>: the linearised
//    point-to-plane least squares (small-angle, TransformationEstimationPointToPlaneLLS), no robust
//    loss, FLANN kd-tree; it also receives our source normals (its point type carries them; the
//    non-symmetric objective does not use them). Stops on transformation epsilon 1e-12 m^2 /
//    rotation epsilon cos(1e-6) or on relative MSE change < 1e-5 (its default).
//  - Open3D 0.16 RegistrationICP with TransformationEstimationPointToPlane (no robust kernel,
//    linearised small-angle solve), its KDTreeFlann; stops on relative fitness and RMSE change
//    < 1e-6 (its default criteria).
// Counters: rotation error (deg) and translation error at the source centroid (mm) against
// bun.conf, and for ours the iterations over both stages.

#include <tactex/solvers/icp.hpp>
#include <tactex_test/fixtures.hpp>

#include "stanford_bunny.hpp"

#include <benchmark/benchmark.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

#ifdef TACTEX_BENCH_OPEN3D
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <vector>

namespace {

using namespace tactex;

constexpr int kMaxIterations = 30;
const std::vector<double> kGates = {0.01, 0.005};  // m

const test::BunnyPair& pair() {
  static const test::BunnyPair p = test::loadBunnyPair(*test::dataDir());
  return p;
}

void report(benchmark::State& bench, const Isometry3& T_target_source) {
  const test::BunnyPair::Error e = pair().error(T_target_source);
  bench.counters["rot_deg"] = e.rotation_deg;
  bench.counters["trans_mm"] = e.translation_mm;
}

void BM_IcpOurs(benchmark::State& bench, double tolerance, double relative_cost) {
  const test::BunnyPair& p = pair();
  solvers::IcpSettings settings;
  settings.metric = solvers::IcpMetric::kPointToPlane;
  settings.loss = solvers::RobustLoss::kTukey;
  settings.max_iterations = kMaxIterations;
  settings.translation_tolerance = tolerance;  // m
  settings.rotation_tolerance = tolerance;     // rad
  settings.relative_cost_tolerance = relative_cost;  // 0: off
  solvers::IcpResult result;
  for (auto _ : bench) {
    const solvers::NearestNeighborTarget target(p.target, p.target_normals, static_cast<float>(kGates.front()));
    result = solvers::alignIcpMultiScale(p.source, target, p.T_initial, kGates, settings);
    benchmark::DoNotOptimize(result.T_target_source.data());
  }
  report(bench, result.T_target_source);
  bench.counters["iterations"] = result.iterations;
  bench.counters["ok"] = result.status == solvers::IcpStatus::kOk ? 1.0 : 0.0;
}

pcl::PointCloud<pcl::PointNormal>::Ptr toPcl(const std::vector<Eigen::Vector3f>& points,
                                             const std::vector<Eigen::Vector3f>& normals) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  cloud->reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    pcl::PointNormal q;
    q.x = points[i].x();
    q.y = points[i].y();
    q.z = points[i].z();
    q.normal_x = normals[i].x();
    q.normal_y = normals[i].y();
    q.normal_z = normals[i].z();
    q.curvature = 0.0f;
    cloud->push_back(q);
  }
  return cloud;
}

void BM_IcpPcl(benchmark::State& bench) {
  const test::BunnyPair& p = pair();
  // PCL rejects NaN normals only partly: drop target points without one (none for this pair).
  std::vector<Eigen::Vector3f> target_points, target_normals;
  for (size_t i = 0; i < p.target.size(); ++i)
    if (p.target_normals[i].allFinite()) {
      target_points.push_back(p.target[i]);
      target_normals.push_back(p.target_normals[i]);
    }
  std::vector<Eigen::Vector3f> source_normals = p.source_normals;
  for (auto& n : source_normals)
    if (!n.allFinite()) n = Eigen::Vector3f::UnitZ();  // unused by the non-symmetric objective
  const auto source = toPcl(p.source, source_normals);
  const auto target = toPcl(target_points, target_normals);
  Eigen::Matrix4d T = p.T_initial.matrix();
  for (auto _ : bench) {
    pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal, double> icp;
    icp.setInputSource(source);
    icp.setInputTarget(target);
    icp.setMaximumIterations(kMaxIterations);
    icp.setTransformationEpsilon(1e-12);
    icp.setTransformationRotationEpsilon(std::cos(1e-6));
    T = p.T_initial.matrix();
    pcl::PointCloud<pcl::PointNormal> aligned;
    for (const double gate : kGates) {
      icp.setMaxCorrespondenceDistance(gate);
      icp.align(aligned, T);
      T = icp.getFinalTransformation();
    }
    benchmark::DoNotOptimize(T.data());
  }
  Isometry3 T_target_source;
  T_target_source.matrix() = T;
  report(bench, T_target_source);
}

#ifdef TACTEX_BENCH_OPEN3D
void BM_IcpOpen3d(benchmark::State& bench) {
  namespace reg = open3d::pipelines::registration;
  const test::BunnyPair& p = pair();
  open3d::geometry::PointCloud source, target;
  for (const auto& q : p.source) source.points_.push_back(q.cast<double>());
  for (size_t i = 0; i < p.target.size(); ++i) {
    if (!p.target_normals[i].allFinite()) continue;
    target.points_.push_back(p.target[i].cast<double>());
    target.normals_.push_back(p.target_normals[i].cast<double>());
  }
  Eigen::Matrix4d T = p.T_initial.matrix();
  for (auto _ : bench) {
    T = p.T_initial.matrix();
    for (const double gate : kGates) {
      const reg::RegistrationResult r =
          reg::RegistrationICP(source, target, gate, T, reg::TransformationEstimationPointToPlane(),
                               reg::ICPConvergenceCriteria(1e-6, 1e-6, kMaxIterations));
      T = r.transformation_;
    }
    benchmark::DoNotOptimize(T.data());
  }
  Isometry3 T_target_source;
  T_target_source.matrix() = T;
  report(bench, T_target_source);
}
#endif

double minimum(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

}  // namespace

int main(int argc, char** argv) {
  const auto data = tactex::test::dataDir();
  if (!data || !std::ifstream(*data + "/real/bunny/bun.conf")) {
    std::printf("tactex_bench_icp: TACTEX_DATA_DIR is not set (or has no real/bunny/bun.conf): skipping, "
                "the benchmark needs the Stanford bunny scans of the shared data\n");
    return 0;
  }
  benchmark::RegisterBenchmark("IcpPointToPlane/ours", BM_IcpOurs, 1e-5, 0.0)
      ->Unit(benchmark::kMillisecond)
      ->ComputeStatistics("min", minimum);
  // Also stopping once the pairs' mean squared residual changes by under 1 % (what tracking uses).
  benchmark::RegisterBenchmark("IcpPointToPlane/ours_relative_cost_1pc", BM_IcpOurs, 1e-5, 1e-2)
      ->Unit(benchmark::kMillisecond)
      ->ComputeStatistics("min", minimum);
  benchmark::RegisterBenchmark("IcpPointToPlane/ours_default_tolerances", BM_IcpOurs, 1e-6, 0.0)
      ->Unit(benchmark::kMillisecond)
      ->ComputeStatistics("min", minimum);
  benchmark::RegisterBenchmark("IcpPointToPlane/pcl", BM_IcpPcl)
      ->Unit(benchmark::kMillisecond)
      ->ComputeStatistics("min", minimum);
#ifdef TACTEX_BENCH_OPEN3D
  benchmark::RegisterBenchmark("IcpPointToPlane/open3d", BM_IcpOpen3d)
      ->Unit(benchmark::kMillisecond)
      ->ComputeStatistics("min", minimum);
#else
  std::printf("tactex_bench_icp: built without Open3D (libopen3d-dev not found): no Open3D case\n");
#endif
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
