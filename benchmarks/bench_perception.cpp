// Perception on one 640 x 480 state of the default scene (simulated Kinect), single thread:
// the noisy-pixel filter over 10 frames, and support plane + candidates + initial push on the
// filtered frame (from the back-projection on).
//
//   build/benchmarks/tactex_bench_perception

#include <tactex/perception/candidates.hpp>
#include <tactex/perception/initial_push.hpp>
#include <tactex/perception/noisy_pixels.hpp>
#include <tactex/sim/rgbd_sensor.hpp>
#include <tactex_test/fixtures.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>

namespace {

using namespace tactex;

struct State {
  Scene scene = test::defaultScene();
  std::vector<RgbdFrame> frames;
  std::vector<const RgbdFrame*> pointers;
  State() {
    sim::RgbdSensorSettings settings;
    settings.seed = 11;
    sim::RgbdSensor sensor(scene, settings);
    for (int k = 0; k < 10; ++k) frames.push_back(sensor.render(k));
    for (const RgbdFrame& f : frames) pointers.push_back(&f);
  }
};

const State& state10() {
  static const State s;
  return s;
}

void BM_NoisyPixelFilter10Frames(benchmark::State& bench) {
  const State& s = state10();
  for (auto _ : bench) {
    perception::DepthStatistics stats = perception::filterNoisyPixels(s.pointers);
    benchmark::DoNotOptimize(stats.reliable.data.data());
  }
}

void BM_PlaneCandidatesInitialPush(benchmark::State& bench) {
  const State& s = state10();
  const perception::DepthStatistics stats = perception::filterNoisyPixels(s.pointers);
  const RgbdFrame mean = perception::reliableMeanFrame(stats, s.frames[0]);
  size_t candidates = 0;
  for (auto _ : bench) {
    const OrganizedCloud cloud = toCameraCloud(mean, s.scene.camera);
    const perception::PlaneFitResult plane = perception::fitSupportPlane(cloud);
    perception::CandidateResult found = perception::findCandidates(cloud, plane.plane, {}, nullptr, &plane.inliers);
    perception::markReachable(found, s.scene.camera.T_world_camera, s.scene.robot);
    const perception::InitialPushResult push =
        perception::initialPush(cloud, plane.plane, found, s.scene.camera.T_world_camera);
    candidates = found.candidates.size();
    benchmark::DoNotOptimize(push.action.contact.data());
  }
  bench.counters["candidates"] = static_cast<double>(candidates);
}

double minimum(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

BENCHMARK(BM_NoisyPixelFilter10Frames)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", minimum);
BENCHMARK(BM_PlaneCandidatesInitialPush)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", minimum);

}  // namespace

BENCHMARK_MAIN();
