// One 10 cm translational push, simulated by MuJoCo (approach, push at push_speed, lift, retract,
// settle): in the default scene (the can pushed through its centre), and with a lone YCB cracker box
// (its collision_vhacd.obj pieces; needs TACTEX_DATA_DIR) to compare with bare MuJoCo's ~270x real
// time on one box. Counters: realtime_factor = simulated s / wall s of execute(), steps_per_second,
// and the push's status as the label.
//
// Every iteration builds a fresh PhysicsWorld with the timer paused: each push then starts from the
// same state (pushing back and forth would drift the object a little each time), and building the
// model and letting it settle is not part of a push.
//
//   build/benchmarks/tactex_bench_physics

#include <tactex/sim/physics.hpp>
#include <tactex_test/fixtures.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <functional>
#include <optional>

namespace {

using namespace tactex;

/// A 10 cm push along `direction` through the object's centre of mass, the fingers meeting it
/// `depth` behind that centre, at `height` m.
PushAction push(const SceneObject& object, const Eigen::Vector2d& direction, double depth, double height) {
  const Vec3 centre = object.T_world_object * massProperties(object.mesh, object.mass).center;
  PushAction a;
  a.type = PushAction::Type::kTranslate;
  a.direction = direction;
  a.contact = centre.head<2>() - depth * a.direction;
  a.distance = 0.10;
  a.height = height;
  a.target = object.id;
  return a;
}

/// The default scene's can (radius 3.3 cm, 12 cm tall), pushed low along +y (nothing in its way):
/// the two fingers straddle it and meet it sqrt((R + r)^2 - o^2) behind its axis (o = gap / 2 + r,
/// r the finger radius).
std::optional<std::pair<Scene, PushAction>> canPush(benchmark::State&) {
  Scene scene = test::defaultScene();
  const SceneObject& can = *scene.find("can");
  const GripperSpec& g = scene.robot.gripper;
  const double R = can.shape.radius, r = g.finger_radius, o = g.finger_gap / 2 + r;
  PushAction a = push(can, {0.0, 1.0}, std::sqrt((R + r) * (R + r) - o * o) - r, 0.03);
  return std::make_pair(std::move(scene), std::move(a));
}

/// A lone YCB cracker box at the table centre pushed along +x (its 6.2 cm thickness) on its broad
/// (16 x 21 cm) face, at 0.4 of its height: low enough that it slides.
std::optional<std::pair<Scene, PushAction>> crackerBoxPush(benchmark::State& state) {
  const auto data = test::dataDir();
  if (!data) {
    state.SkipWithError("TACTEX_DATA_DIR is not set: the YCB cracker box needs the shared data");
    return std::nullopt;
  }
  Scene scene = test::loneYcbScene(*data, "YcbCrackerBox");
  const SceneObject& box = scene.objects[0];
  TriangleMesh collision;
  for (const TriangleMesh& piece : box.convex_pieces) append(collision, piece);
  const double depth = massProperties(box.mesh, box.mass).center.x() - bounds(collision).min.x();
  PushAction a = push(box, {1.0, 0.0}, depth, 0.4 * bounds(box.mesh).extent().z());
  return std::make_pair(std::move(scene), std::move(a));
}

void runPushes(benchmark::State& state,
               const std::function<std::optional<std::pair<Scene, PushAction>>(benchmark::State&)>& setup) {
  const auto job = setup(state);
  if (!job) return;
  const auto& [scene, action] = *job;
  double simulated = 0.0, wall = 0.0;
  long steps = 0;
  sim::PushOutcome last;
  for (auto _ : state) {
    state.PauseTiming();
    std::optional<sim::PhysicsWorld> world;
    world.emplace(scene);  // builds the model and lets it settle: not timed
    state.ResumeTiming();
    const sim::PushOutcome out = world->execute(action);
    state.PauseTiming();
    world.reset();  // nor is freeing it
    state.ResumeTiming();
    simulated += out.simulated_seconds;
    wall += out.wall_seconds;
    steps += out.steps;
    last = out;
  }
  if (last.poses_after.empty()) return;
  const double n = static_cast<double>(state.iterations());
  state.counters["realtime_factor"] = simulated / wall;
  state.counters["steps_per_second"] = static_cast<double>(steps) / wall;
  state.counters["simulated_s"] = simulated / n;
  state.counters["steps"] = static_cast<double>(steps) / n;
  // How far the pushed object's centre of mass went, a check that the push did what it says.
  size_t target = 0;
  while (scene.objects[target].id != action.target) ++target;
  const SceneObject& object = scene.objects[target];
  const Vec3 c = massProperties(object.mesh, object.mass).center;
  state.counters["moved_mm"] = 1000 * (last.poses_after[target] * c - last.poses_before[target] * c).head<2>().norm();
  state.SetLabel(std::string("status=") + toString(last.status) + " dt=" +
                 std::to_string(std::lround(sim::PhysicsSettings{}.timestep * 1e6)) + "us");
}

void BM_PushDefaultScene(benchmark::State& state) { runPushes(state, canPush); }
void BM_PushLoneCrackerBox(benchmark::State& state) { runPushes(state, crackerBoxPush); }

BENCHMARK(BM_PushDefaultScene)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_PushLoneCrackerBox)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
