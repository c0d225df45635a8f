// One push step of the change-set tracker at 640 x 480, single thread (issue "Change sets"): change
// sets, tracking (C- -> Q and the C+ -> P check), the model update and the projection of the model
// into the new state. The default scene (simulated Kinect, 5 frames per state) with the can moved by
// a known planar motion: once as a first push (a new model), once as a second push of a known model
// (change sets enlarged with the earlier view).
//
//   OMP_NUM_THREADS=1 build/benchmarks/tactex_bench_tracking --benchmark_repetitions=5 [--glibc-default-memory]
//
// The benchmark keeps freed heap memory mapped (glibc: no trimming, blocks up to 32 MiB from the
// heap). Each iteration rebuilds the tracker, and with glibc's default policy the heap freed with
// the last one goes back to the kernel, so the timed step would take a page fault per 4 KiB of every
// image it allocates. In `tactex` the tracker lives through the run and its steps reuse the heap:
// `tactex eval-tracking` measured the same in-run step median (11.0 ms) with either policy. So the
// kept policy times what the tool runs; --glibc-default-memory times the cold step.

#include <tactex/perception/scene_tracker.hpp>
#include <tactex/sim/rgbd_sensor.hpp>
#include <tactex_test/fixtures.hpp>

#include <benchmark/benchmark.h>
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <iostream>
#include <optional>
#include <vector>

namespace {

using namespace tactex;

struct States {
  Scene scene = test::defaultScene();
  std::vector<perception::Observation> views;  // the can at rest, moved once, moved twice
  States() {
    sim::RgbdSensorSettings settings;
    settings.seed = 5;
    sim::RgbdSensor sensor(scene, settings);
    std::vector<Isometry3> poses;
    for (const SceneObject& o : scene.objects) poses.push_back(o.T_world_object);
    size_t can = 0;
    while (scene.objects[can].id != "can") ++can;
    const std::vector<Pose2> motions = {{0.0, 0.0, 0.0}, {0.06, 0.0, 0.15}, {0.06, 0.05, 0.3}};
    std::uint64_t frame = 0;
    for (size_t s = 0; s < motions.size(); ++s) {
      poses[can] = fromPose2(motions[s], 0.0) * scene.objects[can].T_world_object;
      sensor.setObjectPoses(poses);
      std::vector<RgbdFrame> frames;
      for (int k = 0; k < 5; ++k) frames.push_back(sensor.render(frame++));
      std::vector<const RgbdFrame*> pointers;
      for (const RgbdFrame& f : frames) pointers.push_back(&f);
      views.push_back(perception::observe(pointers, scene.camera, static_cast<int>(s)));
    }
  }
};

const States& states() {
  static const States s;
  return s;
}

/// Times tracker.step(views[last]) plus the projection of the moved model, after the earlier steps.
void pushStep(benchmark::State& bench, size_t last) {
  const States& s = states();
  size_t moved = 0, minus = 0;
  double change_ms = 0.0, tracking_ms = 0.0, model_ms = 0.0, projection_ms = 0.0;
  // The tracker and the step's report live across iterations, so that freeing them (the previous
  // iteration's) happens while the timer is paused: a push step does not destroy the tracker.
  std::optional<perception::SceneTracker> tracker;
  std::optional<perception::StepReport> last_report;
  for (auto _ : bench) {
    bench.PauseTiming();
    tracker.reset();
    last_report.reset();
    tracker.emplace(s.scene.camera);
    tracker->start(s.views[0]);
    for (size_t k = 1; k < last; ++k) tracker->step(s.views[k]);
    perception::Observation next = s.views[last];
    bench.ResumeTiming();
    const perception::StepReport& report = last_report.emplace(tracker->step(std::move(next)));
    if (report.outcome == perception::StepOutcome::kMoved) {
      const perception::ObjectModel* model = nullptr;
      for (const perception::ObjectModel& m : tracker->models())
        if (m.id() == report.model) model = &m;
      const auto t0 = std::chrono::steady_clock::now();
      const perception::ProjectedMask mask = tracker->projectedMask(*model, static_cast<int>(last));
      projection_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      benchmark::DoNotOptimize(mask.pixels);
      change_ms += report.seconds_change_sets * 1e3;
      tracking_ms += report.seconds_tracking * 1e3;
      model_ms += report.seconds_model * 1e3;
      moved += report.tracking.status == perception::TrackingStatus::kOk;
      minus = report.minus;
    }
  }
  bench.counters["tracked_ok"] = benchmark::Counter(static_cast<double>(moved), benchmark::Counter::kAvgIterations);
  bench.counters["C-"] = static_cast<double>(minus);
  // Where the time goes, ms per step (the rest of the step: attributing the change to a model).
  bench.counters["change_sets_ms"] = benchmark::Counter(change_ms, benchmark::Counter::kAvgIterations);
  bench.counters["tracking_ms"] = benchmark::Counter(tracking_ms, benchmark::Counter::kAvgIterations);
  bench.counters["model_ms"] = benchmark::Counter(model_ms, benchmark::Counter::kAvgIterations);
  bench.counters["projection_ms"] = benchmark::Counter(projection_ms, benchmark::Counter::kAvgIterations);
}

/// Freed heap memory stays mapped in the process (see the header); false if glibc refused.
bool keepFreedMemory() {
  // 32 MiB is glibc's largest mmap threshold on 64-bit systems; setting either value also turns off
  // glibc's own adjustment of both as blocks are freed.
  return mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024) == 1 && mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024) == 1;
}

void BM_PushStepFirstPush(benchmark::State& bench) { pushStep(bench, 1); }
void BM_PushStepSecondPush(benchmark::State& bench) { pushStep(bench, 2); }

}  // namespace

BENCHMARK(BM_PushStepFirstPush)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", [](const std::vector<double>& v) {
  return *std::min_element(v.begin(), v.end());
});
BENCHMARK(BM_PushStepSecondPush)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", [](const std::vector<double>& v) {
  return *std::min_element(v.begin(), v.end());
});
int main(int argc, char** argv) {
  bool keep = true;
  std::vector<char*> args;
  for (int k = 0; k < argc; ++k) {
    if (std::strcmp(argv[k], "--glibc-default-memory") == 0) keep = false;
    else args.push_back(argv[k]);
  }
  if (keep && !keepFreedMemory()) {
    std::cerr << "tactex_bench_tracking: glibc refused to keep freed memory (mallopt)\n";
    return 1;
  }
  benchmark::AddCustomContext("freed_memory", keep ? "kept (a warm heap, as in a tactex run)" : "glibc default (a cold step)");
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
