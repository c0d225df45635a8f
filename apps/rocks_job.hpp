#pragma once
// tactex rocks --scene S --out D [--seed K] --stage perception (rock sampling issue, part I): one
// capture of a terrain scene by the paper's range sensor, its features (Sec. 2) and the automatic
// selection of starting points (Sec. 5); pictures of each step and summary.json, the selection scored
// against the scene's ground truth. notebooks_docs/rocks.md.

#include <cstdint>
#include <optional>
#include <string>

namespace tactex {

struct RocksOptions {
  std::string scene;                  // terrain scene (tactex-scene/2)
  std::string out;                    // output folder (replaced when complete)
  std::optional<std::uint64_t> seed;  // overrides the scene's seed (sand, rocks, sensor noise)
  std::string stage = "perception";   // how far the cycle goes
  bool pictures = true;
  std::string validate() const;
};

struct RocksSummary {
  int rocks = 0, graspable = 0;          // in the scene; graspable: 2-8 cm, buried <= 30 %, seen
  int starts = 0, starts_on_rocks = 0;   // selected starting points, and those on a rock's pixels
  int graspable_found = 0;               // graspable rocks holding at least one starting point
  double features_s = 0.0, selection_s = 0.0, wall_time_s = 0.0;
};

/// Throws InputError naming the file for a missing or malformed scene; nothing is written then.
RocksSummary runRocks(const RocksOptions& options);

}  // namespace tactex
