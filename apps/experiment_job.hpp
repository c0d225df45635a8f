#pragma once
// tactex experiment NAME [--small] --out D (experiment-runner issue): the thesis's experiments as
// presets, configs/experiments/NAME.yaml. A preset is a sweep (run with `tactex sweep run` into D,
// merged into D/results.csv and D/steps.csv), the shrunken sweep --small uses, and the table it
// summarises: rows grouped by some columns, each metric's count, mean, standard deviation and
// median, written to D/table.csv and printed beside what the thesis reports.

#include <string>
#include <vector>

namespace tactex {

struct ExperimentOptions {
  std::string name;         // the preset (configs/experiments/NAME.yaml), or a path to a preset file
  std::string out;          // the experiment's folder
  std::string presets;      // folder of presets (default: the source tree's configs/experiments)
  bool small = false;       // the preset's `small` sweep
  int jobs = 1;
  std::string self;         // this executable (sweep workers)
  std::string validate() const;
};

/// The names of the presets in `folder`, sorted.
std::vector<std::string> experimentNames(const std::string& folder);

/// Runs the preset's sweep (trials already done are skipped), merges it and writes D/table.csv.
/// Returns the exit code: 0, or 3 when trials failed (the table then holds the others). Throws
/// InputError naming the preset file for a bad preset.
int runExperiment(const ExperimentOptions& options);

}  // namespace tactex
