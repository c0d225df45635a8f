// Sweep files and their trials: grid and list modes, seeds that depend on a trial's own key only,
// shards that cover a sweep once, strict reading, and the inputs a trial runs with.

#include <tactex/experiments/sweep.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/terrain_io.hpp>

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <map>
#include <set>

namespace tactex::experiments {
namespace {

const std::string kScene = "tests/fixtures/scenes/good/one_box.yaml";

SweepSpec sweep(const std::string& body) {
  return parseSweep("base: {scene: " + kScene + "}\n" + body, "sweep.yaml", TACTEX_SOURCE_DIR);
}

std::string errorOf(const std::string& yaml) {
  return test::inputError([&] { parseSweep(yaml, "sweep.yaml", TACTEX_SOURCE_DIR); });
}

TEST(Sweep, AGridIsEveryCombinationTimesTheRepetitions) {
  const SweepSpec s = sweep("parameters:\n  config.planner.xi1: [0.25, 0.5, 0.75]\n  scene.sensor.noise: [none, kinect]\nrepetitions: 2\nseed: 1\n");
  const std::vector<Trial> t = sweepTrials(s);
  ASSERT_EQ(t.size(), 12u);
  EXPECT_EQ(t[0].key, "config.planner.xi1=0.25 scene.sensor.noise=none rep=0");
  EXPECT_EQ(t[1].key, "config.planner.xi1=0.25 scene.sensor.noise=none rep=1");
  EXPECT_EQ(t[2].key, "config.planner.xi1=0.25 scene.sensor.noise=kinect rep=0");
  std::set<std::string> ids;
  std::set<std::uint64_t> seeds;
  for (const Trial& x : t) ids.insert(x.id), seeds.insert(x.seed);
  EXPECT_EQ(ids.size(), 12u);
  EXPECT_EQ(seeds.size(), 12u);
  EXPECT_EQ(t[0].id.size(), 16u);
}

TEST(Sweep, ListModeZipsTheParameters) {
  const std::vector<Trial> t = sweepTrials(sweep("mode: list\nparameters:\n  config.planner.xi1: [0.25, 0.5]\n  config.planner.xi2: [1, 2]\n"));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[1].key, "config.planner.xi1=0.5 config.planner.xi2=2 rep=0");
  EXPECT_NE(errorOf("base: {}\nmode: list\nparameters: {config.planner.xi1: [1, 2], config.planner.xi2: [1]}\n")
                .find("list mode needs lists of equal length"),
            std::string::npos);
}

TEST(Sweep, AddingAValueKeepsEveryOtherTrialsSeed) {
  const std::vector<Trial> a = sweepTrials(sweep("parameters: {config.planner.xi1: [0.25, 0.5]}\nrepetitions: 2\nseed: 3\n"));
  const std::vector<Trial> b = sweepTrials(sweep("parameters: {config.planner.xi1: [0.1, 0.25, 0.5]}\nrepetitions: 2\nseed: 3\n"));
  std::map<std::string, std::pair<std::string, std::uint64_t>> by_key;
  for (const Trial& t : b) by_key[t.key] = {t.id, t.seed};
  for (const Trial& t : a) {
    ASSERT_TRUE(by_key.count(t.key)) << t.key;
    EXPECT_EQ(by_key[t.key].first, t.id);
    EXPECT_EQ(by_key[t.key].second, t.seed);
  }
  // Another sweep seed gives other trial seeds, the same ids.
  const std::vector<Trial> c = sweepTrials(sweep("parameters: {config.planner.xi1: [0.25, 0.5]}\nrepetitions: 2\nseed: 4\n"));
  EXPECT_EQ(c[0].id, a[0].id);
  EXPECT_NE(c[0].seed, a[0].seed);
}

TEST(Sweep, ShardsCoverTheSweepOnce) {
  const std::vector<Trial> all = sweepTrials(sweep("parameters: {config.planner.xi1: [1, 2, 3, 4, 5]}\nrepetitions: 2\n"));
  std::multiset<std::string> seen;
  for (int i = 0; i < 3; ++i)
    for (const Trial& t : shardTrials(all, i, 3)) seen.insert(t.id);
  EXPECT_EQ(seen.size(), all.size());
  for (const Trial& t : all) EXPECT_EQ(seen.count(t.id), 1u);
  EXPECT_THROW(shardTrials(all, 3, 3), std::invalid_argument);
}

TEST(Sweep, BadSweepsAreOneLineErrors) {
  EXPECT_NE(errorOf("base: {}\nrepetition: 2\n").find("sweep.yaml:2: repetition: unknown key"), std::string::npos)
      << errorOf("base: {}\nrepetition: 2\n");
  EXPECT_NE(errorOf("parameters: {config.planner.xi1: []}\n").find("expected a non-empty list"), std::string::npos);
  EXPECT_NE(errorOf("parameters: {planner.xi1: [1]}\n").find("must start with config., scene. or generator."), std::string::npos);
  EXPECT_NE(errorOf("parameters: {generator.num_objects: [1]}\n").find("the sweep has no base.generator"), std::string::npos);
  EXPECT_NE(errorOf("base: {command: simulate}\n").find("cannot be swept (explore, push-test, noise-test, inspect, rocks)"), std::string::npos);
  EXPECT_NE(errorOf("base: {command: push-test, pushes: 0}\n").find("base.pushes: expected an integer >= 1"), std::string::npos);
  EXPECT_EQ(parseSweep("base: {command: push-test, pushes: 4}\n", "s.yaml", ".").pushes, 4);
  EXPECT_NE(errorOf("repetitions: 0\n").find("repetitions: expected an integer >= 1"), std::string::npos);
  EXPECT_NE(errorOf("parameters: [1,\n").find("malformed YAML"), std::string::npos);
  EXPECT_NE(test::inputError([] { loadSweep("/nonexistent/sweep.yaml"); }).find("/nonexistent/sweep.yaml"), std::string::npos);
}

TEST(Sweep, ATrialRunsTheBaseFilesWithItsValuesAndItsSeed) {
  const SweepSpec s = sweep("parameters:\n  config.planner.xi1: [0.75]\n  scene.sensor.noise: [none]\n  config.explore.max_pushes: [3]\nseed: 2\n");
  const Trial t = sweepTrials(s).front();
  const TrialInputs in = trialInputs(s, t, {});
  EXPECT_DOUBLE_EQ(in.settings.planning.planner.xi1, 0.75);
  EXPECT_EQ(in.settings.explore.max_pushes, 3);
  EXPECT_EQ(in.settings.seed, t.seed);
  EXPECT_EQ(in.scene.sensor.noise, SensorSpec::Noise::kNone);
  EXPECT_EQ(in.scene.objects.size(), 1u);
  // A value the strict readers reject names the trial and the key.
  const SweepSpec bad = sweep("parameters: {config.planner.bogus: [1]}\n");
  const std::string e = test::inputError([&] { trialInputs(bad, sweepTrials(bad).front(), {}); });
  EXPECT_NE(e.find("planner.bogus: unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("trial config.planner.bogus=1 rep=0"), std::string::npos) << e;
}

TEST(Sweep, AGeneratorDrawsEachTrialsObjectsFromItsSeed) {
  const SweepSpec s = parseSweep("base: {scene: " + kScene + ", generator: {objects_from: [procedural], min_gap: 0.04}}\n"
                                 "parameters: {generator.num_objects: [0, 3]}\nrepetitions: 2\nseed: 9\n",
                                 "sweep.yaml", TACTEX_SOURCE_DIR);
  const std::vector<Trial> t = sweepTrials(s);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_TRUE(trialInputs(s, t[0], {}).scene.objects.empty());
  const Scene a = trialInputs(s, t[2], {}).scene, a2 = trialInputs(s, t[2], {}).scene, b = trialInputs(s, t[3], {}).scene;
  ASSERT_EQ(a.objects.size(), 3u);
  ASSERT_EQ(b.objects.size(), 3u);
  EXPECT_TRUE(a.objects[0].T_world_object.isApprox(a2.objects[0].T_world_object)) << "the same trial, the same scene";
  EXPECT_FALSE(a.objects[0].T_world_object.isApprox(b.objects[0].T_world_object)) << "another repetition, another scene";
  const SweepSpec bad = parseSweep("base: {scene: " + kScene + ", generator: {objects_from: [ycb]}}\n", "sweep.yaml", TACTEX_SOURCE_DIR);
  EXPECT_NE(test::inputError([&] { trialInputs(bad, sweepTrials(bad).front(), {}); }).find("ycb needs TACTEX_DATA_DIR"), std::string::npos);
  const SweepSpec unknown = parseSweep("base: {scene: " + kScene + ", generator: {count: 3}}\n", "sweep.yaml", TACTEX_SOURCE_DIR);
  EXPECT_NE(test::inputError([&] { trialInputs(unknown, sweepTrials(unknown).front(), {}); }).find("generator.count: unknown key"),
            std::string::npos);
}

TEST(Sweep, ARockSweepChangesTheTerrainSceneAndItsSeed) {
  const std::string terrain = test::sourcePath("configs/scenes/rocks.yaml");
  const SweepSpec s = parseSweep("base: {scene: " + terrain + ", command: rocks, model: surface}\n"
                                 "parameters: {scene.range_sensor.noise: [0.0, 0.001]}\nrepetitions: 2\n",
                                 "sweep.yaml", TACTEX_SOURCE_DIR);
  EXPECT_EQ(s.model, "surface");
  const std::vector<Trial> trials = sweepTrials(s);
  ASSERT_EQ(trials.size(), 4u);
  const TrialInputs in = trialInputs(s, trials.back(), {});
  EXPECT_EQ(in.settings.seed, trials.back().seed);
  const TerrainScene scene = parseTerrainScene(in.terrain_yaml, "trial", in.settings.seed);
  EXPECT_DOUBLE_EQ(scene.sensor.noise, std::stod(trials.back().values.front().second));
  const auto bad = [&](const std::string& yaml) { return test::inputError([&] { parseSweep(yaml, "sweep.yaml", TACTEX_SOURCE_DIR); }); };
  EXPECT_NE(bad("base: {command: rocks}\n").find("rocks needs a terrain scene"), std::string::npos);
  EXPECT_NE(bad("base: {scene: " + terrain + ", command: rocks}\nparameters: {config.seed: [1]}\n").find("scene. keys only"),
            std::string::npos);
  EXPECT_NE(bad("base: {scene: " + terrain + ", command: rocks, model: mesh}\n").find("superquadric or surface"), std::string::npos);
  // A value the terrain reader refuses fails the trial's inputs, naming the key.
  const SweepSpec wrong = parseSweep("base: {scene: " + terrain + ", command: rocks}\nparameters: {scene.terrain.cell: [-1]}\n",
                                     "sweep.yaml", TACTEX_SOURCE_DIR);
  EXPECT_NE(test::inputError([&] { trialInputs(wrong, sweepTrials(wrong).front(), {}); }).find("terrain.cell"), std::string::npos);
}

TEST(Sweep, TheShippedSweepsReadAndEveryTrialFits) {
  const std::vector<std::string> files = test::yamlFiles(test::sourcePath("configs/sweeps"));
  ASSERT_FALSE(files.empty());
  for (const std::string& f : files) {
    const SweepSpec s = loadSweep(f);
    const std::vector<Trial> trials = sweepTrials(s);
    EXPECT_FALSE(trials.empty()) << f;
    EXPECT_NO_THROW(trialInputs(s, trials.back(), {})) << f;
  }
}

TEST(Sweep, TheExperimentPresetsSweepsReadFullAndSmall) {
  // configs/experiments/NAME.yaml: `sweep`, and `small` replacing some of its keys (tactex experiment).
  const std::string folder = test::sourcePath("configs/experiments");
  const std::vector<std::string> presets = test::yamlFiles(folder);
  ASSERT_GE(presets.size(), 5u);
  for (const std::string& f : presets) {
    const YAML::Node doc = YAML::LoadFile(f);
    ASSERT_TRUE(doc["sweep"] && doc["table"]) << f;
    for (const bool small : {false, true}) {
      YAML::Node sweep = YAML::Clone(doc["sweep"]);
      if (small && doc["small"])
        for (const auto& item : doc["small"]) sweep[item.first.as<std::string>()] = item.second;
      YAML::Emitter e;
      e << sweep;
      const SweepSpec spec = parseSweep(e.c_str(), f, folder);
      const std::vector<Trial> trials = sweepTrials(spec);
      EXPECT_FALSE(trials.empty()) << f;
      EXPECT_NO_THROW(trialInputs(spec, trials.back(), {})) << f << (small ? " (small)" : "");
      if (small) {
        EXPECT_LE(trials.size(), 8u) << f << ": --small is for a quick check";
      }
    }
  }
}

}  // namespace
}  // namespace tactex::experiments
