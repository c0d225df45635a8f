// Planning one push on the default scene (configs/scenes/tabletop.yaml: a 1.2 x 0.8 m table), each
// movable object in turn with the others as known footprints, at the default resolution (1 cm,
// 10 deg): the potential field alone, and field + A* / field + NLopt (the targets: <= 100 ms
// each). Counters: the goal's potential and the planner's expansions / evaluations.
//
//   build/benchmarks/tactex_bench_planning --benchmark_repetitions=5

#include <tactex/planning/astar.hpp>
#include <tactex/planning/nlopt_planner.hpp>
#include <tactex_test/fixtures.hpp>

#include "problems.hpp"

#include <benchmark/benchmark.h>

namespace {

using namespace tactex;
using namespace tactex::planning;

const Scene& scene() {
  static const Scene s = tactex::test::defaultScene();
  return s;
}

void BM_Field(benchmark::State& bench, size_t target) {
  const PlanningProblem p = planning::test::sceneProblem(scene(), target);
  for (auto _ : bench) {
    const PotentialField field(p, PlannerSettings{});
    benchmark::DoNotOptimize(field.minimum());
  }
}

void BM_Plan(benchmark::State& bench, size_t target, const char* kind) {
  const PlanningProblem p = planning::test::sceneProblem(scene(), target);
  PlannerSettings s;
  s.kind = kind;
  const auto planner = makePlanner(s);
  const SceneCollision collision(p);  // built once per scene: the planners' FCL side
  PlanResult r;
  for (auto _ : bench) {
    const PotentialField field(p, s);
    r = planner->plan(field, collision);
    benchmark::DoNotOptimize(r.goal.x);
  }
  bench.counters["ok"] = r.status == PlanStatus::kOk ? 1.0 : 0.0;
  bench.counters["goal_U"] = r.goal_potential;
  bench.counters["iterations"] = static_cast<double>(r.iterations);
  bench.counters["path_free"] = r.path_free ? 1.0 : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  for (size_t i = 0; i < scene().objects.size(); ++i) {
    if (scene().objects[i].is_static) continue;
    const std::string id = scene().objects[i].id;
    benchmark::RegisterBenchmark(("PotentialField/" + id).c_str(), BM_Field, i)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("FieldAndAStar/" + id).c_str(), BM_Plan, i, "astar")->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("FieldAndNlopt/" + id).c_str(), BM_Plan, i, "nlopt")->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
