// tactex experiment: the presets are listed; a preset runs its sweep, merges it and writes its
// table (count, mean, std, median per group and metric) with the thesis's figures printed beside;
// a re-run reuses finished trials; unknown presets and bad presets are one-line errors.

#include "csv_table.hpp"
#include "run_tactex.hpp"

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <vector>

namespace fs = std::filesystem;

namespace tactex {
namespace {

TEST(Experiment, ThePresetsAreListed) {
  const CommandResult run = tactex("experiment --list");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* name : {"model_quality", "parameters", "planners", "segmentation", "table_plane"})
    EXPECT_NE(run.output.find(name), std::string::npos) << name;
}

TEST(Experiment, APresetRunsItsSweepAndWritesItsTable) {
  const fs::path dir = test::scratchFolder("experiment_preset");
  const std::string scene = test::sourcePath("tests/fixtures/scenes/good/one_box.yaml");
  test::writeText((dir / "tiny.yaml").string(),
                  "title: tiny\nsweep:\n  base: {scene: " + scene + "}\n  parameters: {config.explore.max_pushes: [3, 2]}\n"
                  "  repetitions: 2\n  seed: 1\nsmall:\n  parameters: {config.explore.max_pushes: [2]}\n  repetitions: 2\n"
                  "table:\n  from: results\n  one_per: trial\n  group_by: [config.explore.max_pushes]\n"
                  "  metrics: [objects.segmentation.recall, objects.pushes]\nthesis:\n  objects.segmentation.recall: 95 % after six pushes\n");
  const std::string command = "experiment " + (dir / "tiny.yaml").string() + " --small --jobs 2 --out " + (dir / "out").string();
  CommandResult run = tactex(command);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("thesis, objects.segmentation.recall: 95 % after six pushes"), std::string::npos) << run.output;
  const test::CsvTable table = test::readCsvTable(dir / "out" / "table_small.csv");
  ASSERT_EQ(table.rows.size(), 1u);  // the one group of --small
  ASSERT_GE(table.columns.size(), 2u);
  EXPECT_EQ(table.columns[0], "config.explore.max_pushes");
  EXPECT_EQ(table.columns[1], "objects.segmentation.recall.n");
  const auto& row = table.rows[0];
  EXPECT_EQ(row.at("config.explore.max_pushes"), "2");
  EXPECT_EQ(row.at("objects.segmentation.recall.n"), "2");  // two repetitions, one row each
  const double recall = std::stod(row.at("objects.segmentation.recall.mean"));
  EXPECT_GT(recall, 0.5);
  EXPECT_LE(recall, 1.0);
  EXPECT_LE(std::stod(row.at("objects.pushes.mean")), 2.0) << "at most the budget";
  run = tactex(command);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("2 ok (2 from before)"), std::string::npos) << run.output;
}

TEST(Experiment, UnknownOrBadPresetsAreOneLineErrors) {
  const fs::path dir = test::scratchFolder("experiment_bad");
  CommandResult run = tactex("experiment no_such_thing --out " + (dir / "out").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("no such experiment (presets: model_quality"), std::string::npos) << run.output;
  test::writeText((dir / "bad.yaml").string(), "sweep: {base: {}}\ntable: {group_by: [x]}\n");
  run = tactex("experiment " + (dir / "bad.yaml").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("bad.yaml: table.metrics: expected a non-empty list"), std::string::npos) << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
}

}  // namespace
}  // namespace tactex
