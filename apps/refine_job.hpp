#pragma once
// tactex refine CAPTURE --out D (refinement issue): change sets, tracking, merging and the multi-view
// refinement over any recorded capture, with no simulator (experiments/capture_refinement.hpp).
// Writes what `tactex explore` writes (models/, masks/, overlays/, trace.jsonl, report.html,
// summary.json with the same keys), scored against the capture's ground truth where it has some.

#include "explore_job.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace tactex {

struct RefineOptions {
  std::string capture;                // the capture folder
  std::string out;                    // output folder (replaced when complete)
  std::string config;                 // YAML configuration (its filter, perception, tracking and refine sections)
  std::string scene;                  // optional scene file: the true meshes score the models (Chamfer, completeness)
  std::optional<std::uint64_t> seed;  // overrides the configuration's seed
  bool refine = true;                 // false: tracking and merging only (refine.enabled off)
  bool pictures = true;
  std::string validate() const;
};

/// Throws InputError naming the file: a missing or malformed capture, a missing frame file, a bad
/// configuration or scene. Nothing is written then.
ExploreSummary runRefine(const RefineOptions& options);

}  // namespace tactex
