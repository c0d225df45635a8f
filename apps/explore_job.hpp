#pragma once
// `tactex explore`: the exploration loop on a simulated scene (or a replayed capture), writing the
// run's outputs (experiments/explore_output.hpp) into one folder, published whole.

#include <tactex/experiments/explore_output.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace tactex {

struct ExploreOptions {
  std::string scene;                 // scene file; "" = the embedded default scene
  std::string out;                   // output folder (replaced when complete)
  std::string config;                // YAML configuration; "" = the built-in defaults (configs/explore/default.yaml)
  std::optional<std::uint64_t> seed; // overrides the configuration's seed
  std::string planner;               // overrides planner.kind when set
  std::string replay;                // a capture to replay instead of simulating (the scene gives the robot)
  std::string ycb;                   // explore this YCB object alone on the default table (needs data_dir)
  std::string data_dir;              // TACTEX_DATA_DIR: objects/ycb
  bool pictures = true;
  std::string validate() const;
};

struct ExploreSummary {
  experiments::ExploreResult result;
  experiments::ExploreScores scores;
};

/// Loads the scene and configuration, runs the exploration and writes its outputs.
ExploreSummary runExplore(const ExploreOptions& options);

/// The same on a scene already loaded (`scene_name` in the summary) with settings already made.
ExploreSummary runExplore(const Scene& scene, const std::string& scene_name, const experiments::ExploreSettings& settings,
                          const ExploreOptions& options);

}  // namespace tactex
