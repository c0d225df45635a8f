// tactex sweep run / merge on a small sweep of the one-box scene: worker processes, results.csv and
// steps.csv with the parameters as columns; a re-run skips finished trials; one worker and two give
// the same tables (timing columns aside), and so do two shards; a timed-out trial is recorded and
// the sweep goes on; a bad sweep is one line and runs nothing.

#include "csv_table.hpp"
#include "run_tactex.hpp"

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <vector>

namespace fs = std::filesystem;

namespace tactex {
namespace {

fs::path sweepFile(const fs::path& dir) {
  const std::string scene = test::sourcePath("tests/fixtures/scenes/good/one_box.yaml");
  const fs::path path = dir / "sweep.yaml";
  test::writeText(path.string(), "base: {scene: " + scene + "}\nparameters:\n  config.explore.max_pushes: [2, 3]\n"
                                 "  scene.sensor.noise: [none, kinect]\nseed: 5\n");
  return path;
}

TEST(Sweep, TrialsRunInWorkersAndMergeIntoTables) {
  const fs::path dir = test::scratchFolder("sweep_run");
  const fs::path spec = sweepFile(dir);
  CommandResult run = tactex("sweep run " + spec.string() + " --out " + (dir / "two").string() + " --jobs 2");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("4/4 done, 0 failed"), std::string::npos) << run.output;
  ASSERT_EQ(tactex("sweep merge " + (dir / "two").string()).exit_code, 0);
  const test::CsvTable results = test::readCsvTable(dir / "two" / "results.csv");
  ASSERT_EQ(results.rows.size(), 4u);  // one box per trial
  for (const auto& row : results.rows) {
    EXPECT_EQ(row.at("status"), "ok");
    EXPECT_EQ(row.at("objects.true_id"), "box");
    EXPECT_FALSE(row.at("objects.segmentation.recall").empty());
    EXPECT_TRUE(row.at("config.explore.max_pushes") == "2" || row.at("config.explore.max_pushes") == "3");
    EXPECT_LE(std::stoi(row.at("objects.pushes")), std::stoi(row.at("config.explore.max_pushes")));
    EXPECT_FALSE(row.at("wall_time_s").empty());
  }
  const test::CsvTable steps = test::readCsvTable(dir / "two" / "steps.csv");
  EXPECT_GE(steps.rows.size(), 4u);
  EXPECT_FALSE(steps.rows.front().at("step.action").empty());

  // A re-run skips what is done.
  run = tactex("sweep run " + spec.string() + " --out " + (dir / "two").string() + " --jobs 2");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("4 already done, 0 to run"), std::string::npos) << run.output;

  // One worker, and two shards into one folder, give the same tables.
  ASSERT_EQ(tactex("sweep run " + spec.string() + " --out " + (dir / "one").string()).exit_code, 0);
  ASSERT_EQ(tactex("sweep merge " + (dir / "one").string()).exit_code, 0);
  for (const char* shard : {"0/2", "1/2"})
    ASSERT_EQ(tactex("sweep run " + spec.string() + " --out " + (dir / "shards").string() + " --shard " + shard).exit_code, 0);
  ASSERT_EQ(tactex("sweep merge " + (dir / "shards").string()).exit_code, 0);
  for (const char* table : {"results.csv", "steps.csv"}) {
    const auto two = test::deterministicRows(test::readCsvTable(dir / "two" / table));
    EXPECT_EQ(test::deterministicRows(test::readCsvTable(dir / "one" / table)), two) << table;
    EXPECT_EQ(test::deterministicRows(test::readCsvTable(dir / "shards" / table)), two) << table;
  }
}

TEST(Sweep, ARockSweepRunsTheRockPerceptionAndMergesItsScores) {
  const fs::path dir = test::scratchFolder("sweep_rocks");
  const fs::path spec = dir / "rocks.yaml";
  test::writeText(spec.string(), "base: {scene: " + test::sourcePath("configs/scenes/rocks.yaml") +
                                     ", command: rocks}\nparameters: {scene.range_sensor.noise: [0.0003]}\nrepetitions: 2\nseed: 1\n");
  ASSERT_EQ(tactex("sweep run " + spec.string() + " --out " + (dir / "out").string() + " --jobs 2").exit_code, 0);
  ASSERT_EQ(tactex("sweep merge " + (dir / "out").string()).exit_code, 0);
  const test::CsvTable results = test::readCsvTable(dir / "out" / "results.csv");
  ASSERT_EQ(results.rows.size(), 2u);
  for (const auto& row : results.rows) {
    EXPECT_EQ(row.at("status"), "ok");
    EXPECT_EQ(row.at("scene.range_sensor.noise"), "0.0003");
    const double recall = std::stod(row.at("detection.recall"));
    EXPECT_GE(recall, 0.0);
    EXPECT_LE(recall, 1.0);
    EXPECT_FALSE(row.at("contour_iou_median").empty());
  }
  EXPECT_NE(results.rows[0].at("seed"), results.rows[1].at("seed"));  // two terrains
}

TEST(Sweep, AnInspectSweepGivesThePlaneAndOneRowPerCandidate) {
  const fs::path dir = test::scratchFolder("sweep_inspect");
  const fs::path spec = dir / "inspect.yaml";
  test::writeText(spec.string(), "base: {scene: " + test::sourcePath("configs/scenes/tabletop.yaml") +
                                     ", generator: {objects_from: [procedural]}, command: inspect}\n"
                                     "parameters: {generator.num_objects: [0, 3]}\nseed: 2\n");
  ASSERT_EQ(tactex("sweep run " + spec.string() + " --out " + (dir / "out").string() + " --jobs 2").exit_code, 0);
  ASSERT_EQ(tactex("sweep merge " + (dir / "out").string()).exit_code, 0);
  const test::CsvTable results = test::readCsvTable(dir / "out" / "results.csv");
  ASSERT_EQ(results.rows.size(), 4u);  // the empty table's one row, then one per candidate
  std::set<std::string> found;
  for (const auto& row : results.rows) {
    EXPECT_EQ(row.at("status"), "ok");
    EXPECT_EQ(row.at("table_plane.status"), "ok");
    EXPECT_LT(std::stod(row.at("table_plane.angle_error_deg")), 0.2);
    EXPECT_LT(std::stod(row.at("table_plane.distance_error_m")), 0.002);
    EXPECT_EQ(row.at("candidate_count"), row.at("generator.num_objects"));
    EXPECT_EQ(row.at("true_objects_unmatched"), "0");
    if (row.at("generator.num_objects") == "0") {
      EXPECT_EQ(row.at("objects.id"), "");
      continue;
    }
    EXPECT_GT(std::stod(row.at("objects.match.overlap")), 0.8);
    EXPECT_NE(row.at("objects.true_id"), "background");
    found.insert(row.at("objects.true_id"));
  }
  EXPECT_EQ(found.size(), 3u) << "each generated object is one candidate";
  EXPECT_TRUE(test::readCsvTable(dir / "out" / "steps.csv").rows.empty());
}

TEST(Sweep, AReRunOverAChangedBaseIsRefusedNotMixed) {
  // The same trials (values, repetitions, seed) over another configuration's text would reuse results
  // that no longer follow from the spec: the re-run is refused and nothing is run.
  const fs::path dir = test::scratchFolder("sweep_base");
  const fs::path config = dir / "config.yaml";
  test::writeText(config.string(), "explore: {max_pushes: 2}\n");
  const fs::path spec = dir / "sweep.yaml";
  test::writeText(spec.string(), "base: {scene: " + test::sourcePath("configs/scenes/tabletop.yaml") + ", config: " +
                                     config.string() + ", command: inspect}\nparameters: {config.explore.frames: [2]}\nseed: 3\n");
  const std::string command = "sweep run " + spec.string() + " --out " + (dir / "out").string();
  ASSERT_EQ(tactex(command).exit_code, 0);
  CommandResult run = tactex(command);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("1 already done, 0 to run"), std::string::npos) << run.output;
  test::writeText(config.string(), "explore: {max_pushes: 2}\nperception: {plane: {inlier_threshold: 0.02}}\n");
  run = tactex(command);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("ran with another base"), std::string::npos) << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
}

TEST(Sweep, ATimedOutTrialIsRecordedAndTheSweepGoesOn) {
  const fs::path dir = test::scratchFolder("sweep_timeout");
  const fs::path spec = sweepFile(dir);
  const CommandResult run = tactex("sweep run " + spec.string() + " --out " + (dir / "out").string() + " --jobs 2 --timeout 0.05");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("0 ok, 4 failed"), std::string::npos) << run.output;
  ASSERT_EQ(tactex("sweep merge " + (dir / "out").string()).exit_code, 0);
  const test::CsvTable results = test::readCsvTable(dir / "out" / "results.csv");
  ASSERT_EQ(results.rows.size(), 4u);
  for (const auto& row : results.rows) {
    EXPECT_EQ(row.at("status"), "failed");
    EXPECT_NE(row.at("error").find("timed out"), std::string::npos) << row.at("error");
  }
}

TEST(Sweep, ABadSweepIsOneLineAndRunsNothing) {
  const fs::path dir = test::scratchFolder("sweep_bad");
  test::writeText((dir / "sweep.yaml").string(), "parameters: {config.planner.bogus: [1, 2]}\n");
  const CommandResult run = tactex("sweep run " + (dir / "sweep.yaml").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("planner.bogus: unknown key"), std::string::npos) << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  const CommandResult merge = tactex("sweep merge " + dir.string());
  EXPECT_EQ(merge.exit_code, 2) << merge.output;
  EXPECT_NE(merge.output.find("not a sweep folder"), std::string::npos) << merge.output;
}

}  // namespace
}  // namespace tactex
