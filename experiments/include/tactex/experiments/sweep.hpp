#pragma once
// Parameter sweeps (experiment-runner issue): a sweep file names a base scene and configuration and
// the parameters to vary; its trials are the grid (or the zip) of their values times the
// repetitions. Contract: schemas/sweep.schema.json; notebooks_docs/sweeps.md.
//
//   base:
//     scene: ../scenes/tabletop.yaml    # paths relative to the sweep file; left out: the embedded scene
//     generator: {num_objects: 4, objects_from: [procedural, ycb]}   # optional: random objects on
//                                       # the scene's table (models/scene_generator.hpp), seeded per trial
//     config: ../explore/default.yaml   # left out: the built-in defaults
//     command: explore                  # or push-test (with base.pushes: N per object), noise-test,
//                                       # inspect (scene perception of the first state), rocks
//   parameters:                         # dotted keys; the first word says which file they change
//     config.planner.theta_star_deg: [15, 30, 45]
//     scene.sensor.noise: [none, kinect]
//     generator.num_objects: [0, 2, 4]  # with base.generator
//   mode: grid                          # or list: the i-th values of every parameter together
//   repetitions: 3
//   seed: 1
//
// A trial's seed derives from the sweep seed and the trial's key (its values and repetition), so
// adding a value to a parameter never reshuffles the other trials.

#include <tactex/experiments/explore_settings.hpp>
#include <tactex/models/scene.hpp>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace tactex::experiments {

struct SweepParameter {
  std::string key;                  // "config.planner.xi1", "scene.sensor.noise"
  std::vector<std::string> values;  // YAML scalars as written ("0.5", "kinect")
};

struct SweepSpec {
  std::string source;          // the sweep file (for messages)
  std::string scene;           // absolute path; "" = the embedded default scene
  std::string config;          // absolute path; "" = the built-in defaults
  std::string command = "explore";  // or push-test (planning and execution with oracle models), noise-test
                                    // (the noisy-pixel filter on a still scene), inspect (scene perception of
                                    // the first state: plane, candidates, initial push), or rocks (a terrain
                                    // scene's rock perception, notebooks_docs/rocks.md)
  int pushes = 3;              // push-test: planned pushes per movable object (base.pushes)
  std::string model = "superquadric";  // rocks: superquadric or surface (base.model)
  std::string generator;       // base.generator as YAML ("" none): keys of SceneGeneratorSettings,
                               // objects_from: [procedural, ycb] (ycb: TACTEX_DATA_DIR/objects/ycb)
  std::vector<SweepParameter> parameters;  // in file order
  enum class Mode { kGrid, kList } mode = Mode::kGrid;
  int repetitions = 1;
  std::uint64_t seed = 0;
};

/// Reads a sweep strictly; relative paths are resolved against `base_dir`. Throws InputError
/// "NAME:LINE: key: problem" (unknown keys, empty value lists, lists of unequal length in list mode,
/// parameters of a file the sweep cannot change, commands it cannot run).
SweepSpec parseSweep(const std::string& yaml_text, const std::string& name, const std::string& base_dir);
SweepSpec loadSweep(const std::string& path);

struct Trial {
  std::string key;   // "config.planner.xi1=0.5 scene.sensor.noise=none rep=0": stable, human-readable
  std::string id;    // 16 hex digits of the key's hash: the trial's folder name
  std::vector<std::pair<std::string, std::string>> values;  // parameter key -> value, in file order
  int repetition = 0;
  std::uint64_t seed = 0;  // from the sweep seed and the key
};

/// Every trial of the sweep, in order (grid: the last parameter varies fastest; repetitions
/// innermost).
std::vector<Trial> sweepTrials(const SweepSpec& spec);

/// The `index`-th of `count` disjoint slices (every count-th trial from index): shards of one sweep
/// cover it exactly once. Throws std::invalid_argument unless 0 <= index < count.
std::vector<Trial> shardTrials(const std::vector<Trial>& trials, int index, int count);

/// What trials need from outside the sweep file.
struct TrialContext {
  std::string embedded_scene_yaml;  // the scene when the sweep names none
  std::string data_dir;             // TACTEX_DATA_DIR, for a generator drawing YCB objects
};

/// What one trial runs: the base scene and configuration with the trial's values set (and, with a
/// generator, the scene's objects drawn from the trial's seed), its seed in the configuration.
/// Throws InputError naming the sweep, the trial and the problem when a value does not fit
/// (unknown key, wrong type: the strict scene, configuration and generator readers decide).
struct TrialInputs {
  Scene scene;              // explore, push-test, noise-test, inspect
  std::string scene_name;
  ExploreSettings settings;
  std::string terrain_yaml;  // rocks: the terrain scene with the trial's values, checked by the
                             // terrain reader; the trial's seed is settings.seed
};
TrialInputs trialInputs(const SweepSpec& spec, const Trial& trial, const TrialContext& context);

}  // namespace tactex::experiments
