// The rock paper's perception, single thread: the superquadric fit (Sec. 3.2), features + selection +
// contours on one range image (Sec. 2, 5, 3.1) and, at the end, one step of the whole cycle without
// physics (perception, measured sand, grasp plans).
//
// Superquadric fit of a rock seen from above (rock paper Sec. 3.2, Eq. (5)-(6)):
//
//   OMP_NUM_THREADS=1 build/benchmarks/tactex_bench_rocks
//
// The rock: a 5 x 4 x 3 cm superquadric (semi-axes 25, 20, 15 mm, e = (0.8, 0.6)) resting on sand
// (north-south axis tilted 0.15 rad from vertical, turned 0.4 rad about it); 2,000 points drawn from
// its visible top (outward normal with a positive world z, about half the surface) exactly on the
// surface, plus Gaussian noise of 0.5 mm per coordinate. Timed: fitSuperquadric (moment starts,
// Levenberg-Marquardt, statistics). Cases: both error functions with the defaults (three starts,
// analytic Jacobian), one start only, and Ceres' automatic differentiation instead of the analytic
// Jacobian. Counters: iterations over all starts, starts, RMS radial distance of the fitted points
// (mm, includes the noise) and the mean |radial distance| of 1,000 noise-free held-out points of the
// true visible top to the fitted surface (surface_err_mm: how well the seen surface is recovered).

#include <tactex/solvers/superquadric_fit.hpp>

#include <tactex/experiments/rock_cycle.hpp>
#include <tactex/models/mesh.hpp>
#include <tactex/models/terrain_io.hpp>
#include <tactex/perception/rock_contour.hpp>
#include <tactex/sim/range_sensor.hpp>
#include <tactex_test/fixtures.hpp>

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

using namespace tactex;

solvers::Superquadric rock() {
  solvers::Superquadric sq;
  sq.a = Eigen::Vector3d(0.025, 0.020, 0.015);
  sq.e = Eigen::Vector2d(0.8, 0.6);
  sq.T_world_sq.translate(Eigen::Vector3d(0.35, -0.05, 0.012))
      .rotate(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()))
      .rotate(Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitX()));
  return sq;
}

/// `count` points of the visible top of `sq` (seeded), on the exact surface, plus `sigma` noise.
std::vector<Eigen::Vector3d> visibleTop(const solvers::Superquadric& sq, size_t count, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const TriangleMesh mesh = makeSuperquadric(sq.a, sq.e, 64, 96);
  const double spacing = std::sqrt(0.5 * surfaceArea(mesh) / (1.5 * static_cast<double>(count)));
  std::vector<Eigen::Vector3d> points = sampleSurface(
      mesh, sq.T_world_sq, spacing, rng,
      [](const Eigen::Vector3d&, const Eigen::Vector3d&, const Eigen::Vector3d&, const Eigen::Vector3d& n) {
        return n.z() > 0.0;
      });
  std::shuffle(points.begin(), points.end(), rng);
  points.resize(std::min(points.size(), count));
  std::normal_distribution<double> noise(0.0, sigma);
  for (Eigen::Vector3d& p : points) {
    const Eigen::Vector3d P = sq.T_world_sq.inverse() * p;
    p = sq.T_world_sq * (P * std::pow(solvers::insideOutside(sq, p), -0.5 * sq.e[0]));
    if (sigma > 0.0) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  return points;
}

void BM_FitRock(benchmark::State& bench, solvers::SuperquadricError error, bool all_starts, bool analytic) {
  const solvers::Superquadric truth = rock();
  const std::vector<Eigen::Vector3d> points = visibleTop(truth, 2000, 0.0005, 1);
  const std::vector<Eigen::Vector3d> held_out = visibleTop(truth, 1000, 0.0, 2);
  solvers::SuperquadricFitSettings settings;
  settings.error = error;
  settings.all_axis_starts = all_starts;
  settings.analytic_jacobian = analytic;
  solvers::SuperquadricFit fit;
  for (auto _ : bench) {
    fit = solvers::fitSuperquadric(points, settings);
    benchmark::DoNotOptimize(fit.superquadric.a.data());
  }
  double surface = 0.0;
  for (const Eigen::Vector3d& p : held_out) surface += std::abs(solvers::radialDistance(fit.superquadric, p));
  bench.counters["points"] = static_cast<double>(fit.points);
  bench.counters["iterations"] = fit.iterations;
  bench.counters["starts"] = fit.starts;
  bench.counters["rms_radial_mm"] = 1e3 * fit.rms_radial_distance;
  bench.counters["surface_err_mm"] = 1e3 * surface / static_cast<double>(held_out.size());
  bench.counters["ok"] = fit.status == solvers::SuperquadricFitStatus::kOk ? 1.0 : 0.0;
}

const auto kPaper = solvers::SuperquadricError::kPaper;
const auto kSolina = solvers::SuperquadricError::kSolinaBajcsy;
const auto kRadial = solvers::SuperquadricError::kRadial;

BENCHMARK_CAPTURE(BM_FitRock, paper, kPaper, true, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitRock, solina_bajcsy, kSolina, true, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitRock, radial, kRadial, true, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitRock, paper_one_start, kPaper, false, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitRock, solina_bajcsy_one_start, kSolina, false, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitRock, paper_autodiff, kPaper, true, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitRock, solina_bajcsy_autodiff, kSolina, true, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitRock, radial_autodiff, kRadial, true, false)->Unit(benchmark::kMillisecond);

// ---- Features, selection and contours on one range image (the issue's <= 0.3 s per image) --------
// The default terrain (configs/scenes/rocks.yaml, seed 0: 8 rocks) captured once by the simulated
// sensor; timed: extractRockFeatures, selectObjects and growContour from every starting point.

const sim::RangeCapture& terrainCapture(RangeSensorGeometry* geometry = nullptr) {
  static const TerrainScene scene = loadTerrainScene(test::sourcePath("configs/scenes/rocks.yaml"));
  static const sim::RangeSensor sensor(scene);
  static const sim::RangeCapture capture = sensor.capture(0);
  if (geometry) *geometry = sensor.geometry();
  return capture;
}

void BM_RockFeatures(benchmark::State& bench) {
  RangeSensorGeometry g;
  const sim::RangeCapture& c = terrainCapture(&g);
  for (auto _ : bench) benchmark::DoNotOptimize(perception::extractRockFeatures(c.image, g).regions.data());
}

void BM_RockSelection(benchmark::State& bench) {
  RangeSensorGeometry g;
  const sim::RangeCapture& c = terrainCapture(&g);
  size_t starts = 0;
  for (auto _ : bench) starts = perception::selectObjects(c.image, g).starts.size();
  bench.counters["starts"] = static_cast<double>(starts);
}

void BM_RockFeaturesSelectionContours(benchmark::State& bench) {
  RangeSensorGeometry g;
  const sim::RangeCapture& c = terrainCapture(&g);
  size_t pixels = 0, contours = 0;
  for (auto _ : bench) {
    const perception::RockFeatures f = perception::extractRockFeatures(c.image, g);
    const perception::ObjectSelection s = perception::selectObjects(c.image, g);
    pixels = 0, contours = s.starts.size();
    for (const perception::StartPoint& p : s.starts) pixels += perception::growContour(c.image, f, g, p).points.size();
  }
  bench.counters["contours"] = static_cast<double>(contours);
  bench.counters["region_pixels"] = static_cast<double>(pixels);
}

BENCHMARK(BM_RockFeatures)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RockSelection)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RockFeaturesSelectionContours)->Unit(benchmark::kMillisecond);

// ---- One step of the whole cycle without physics (the issue's <= 1 s per rock) ------------------
// What the cycle computes between a capture and a grasp, on the default terrain's first capture:
// perceiveRocks (features, selection, contours, fits; with the surface model also skeletons and
// deformable surfaces), sandFromRange and planGrasps (models, obstacles, a plan for every detection).
// The cycle runs this once per grasp, so its time is the time per rock; the simulated sensor and the
// MuJoCo grasp (physics, ~1 s per grasp) are not in it: BM_RangeCapture times the sensor.

void BM_RockCycleStep(benchmark::State& bench, experiments::RockModel model) {
  RangeSensorGeometry g;
  const sim::RangeCapture& c = terrainCapture(&g);
  experiments::RockCycleSettings settings;
  settings.model = model;
  settings.perception.surfaces = model == experiments::RockModel::kSurface;
  size_t detections = 0, planned = 0;
  for (auto _ : bench) {
    const experiments::RockPerceptionResult r = experiments::perceiveRocks(c.image, g, settings.perception);
    const Heightfield sand = experiments::sandFromRange(c.image, r.detections, settings.sand);
    const std::vector<experiments::GraspCandidate> candidates = experiments::planGrasps(r, sand, settings);
    detections = r.detections.size();
    planned = static_cast<size_t>(std::count_if(candidates.begin(), candidates.end(), [](const experiments::GraspCandidate& k) {
      return k.has_model && k.plan.status == planning::GraspPlanStatus::kOk;
    }));
  }
  bench.counters["detections"] = static_cast<double>(detections);
  bench.counters["plans_ok"] = static_cast<double>(planned);
}

void BM_RangeCapture(benchmark::State& bench) {
  static const TerrainScene scene = loadTerrainScene(test::sourcePath("configs/scenes/rocks.yaml"));
  static const sim::RangeSensor sensor(scene);
  std::uint64_t frame = 0;
  for (auto _ : bench) benchmark::DoNotOptimize(sensor.capture(frame++).image.z.data.data());
}

BENCHMARK_CAPTURE(BM_RockCycleStep, superquadric, experiments::RockModel::kSuperquadric)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RockCycleStep, surface, experiments::RockModel::kSurface)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RangeCapture)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
