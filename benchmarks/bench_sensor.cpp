// One 640 x 480 frame of the simulated RGB-D sensor, single-threaded (Embree device threads=1):
// the whole frame (depth + shadow + noise + colour + mask) beside the bare primary + shadow packet
// rays of the same scene. Every iteration moves the objects and draws a new seed, so nothing of a
// static scene can be cached. Scenes: the default scene, and the default scene plus 6 YCB meshes
// (needs TACTEX_DATA_DIR).
//
//   build/benchmarks/tactex_bench_sensor [--benchmark_repetitions=5]

#include <tactex/sim/rgbd_sensor.hpp>
#include <tactex_test/fixtures.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>

namespace {

using namespace tactex;

/// Scene poses jittered by a few millimetres and degrees, different every call.
class PoseJitter {
 public:
  explicit PoseJitter(const Scene& scene) : scene_(scene), rng_(12345) {}
  std::vector<Isometry3> next() {
    std::uniform_real_distribution<double> offset(-0.003, 0.003), angle(-0.02, 0.02);
    std::vector<Isometry3> poses;
    for (const SceneObject& object : scene_.objects) {
      Isometry3 T = object.T_world_object;
      T.translation() += Vec3(offset(rng_), offset(rng_), 0.0);
      T.linear() = Eigen::AngleAxisd(angle(rng_), Vec3::UnitZ()).toRotationMatrix() * T.linear();
      poses.push_back(T);
    }
    return poses;
  }

 private:
  const Scene& scene_;
  std::mt19937_64 rng_;
};

std::optional<Scene> benchScene(bool with_ycb, benchmark::State& state) {
  if (!with_ycb) return test::defaultScene();
  const auto data = test::dataDir();
  if (!data) {
    state.SkipWithError("TACTEX_DATA_DIR is not set: the YCB scene needs the shared data");
    return std::nullopt;
  }
  return test::defaultSceneWithYcb(*data, 6);
}

size_t triangleCount(const Scene& scene) {
  size_t n = 12;  // the table slab
  for (const SceneObject& o : scene.objects) n += o.mesh.triangles.size();
  return n;
}

void BM_FullFrame(benchmark::State& state) {
  const auto scene = benchScene(state.range(0) != 0, state);
  if (!scene) return;
  sim::RgbdSensorSettings settings;
  settings.build_threads = 1;
  sim::RgbdSensor sensor(*scene, settings);
  PoseJitter jitter(*scene);
  std::uint64_t seed = 0;
  RgbdFrame frame;  // buffers reused from frame to frame, as in a sensor loop
  for (auto _ : state) {
    sensor.setObjectPoses(jitter.next());
    sensor.setSeed(++seed);
    sensor.render(seed, 0.0, frame);
    benchmark::DoNotOptimize(frame.depth.data.data());
  }
  state.counters["triangles"] = static_cast<double>(triangleCount(*scene));
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_PacketRaysOnly(benchmark::State& state) {
  const auto scene = benchScene(state.range(0) != 0, state);
  if (!scene) return;
  sim::RayCasterSettings settings;
  settings.build_threads = 1;
  sim::RayCaster caster(*scene, settings);
  PoseJitter jitter(*scene);
  sim::RayHits hits;
  for (auto _ : state) {
    caster.setObjectPoses(jitter.next());
    caster.trace(scene->camera, scene->sensor.baseline, hits);
    benchmark::DoNotOptimize(hits.data.data());
  }
  state.counters["triangles"] = static_cast<double>(triangleCount(*scene));
}

// This kind of shared machine varies by up to 2x from run to run; with --benchmark_repetitions the
// minimum is the figure that tracks the code, the median the one a user sees.
double minimum(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

BENCHMARK(BM_FullFrame)->ArgName("ycb")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", minimum);
BENCHMARK(BM_PacketRaysOnly)->ArgName("ycb")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", minimum);

}  // namespace

BENCHMARK_MAIN();
