// tactex sweep run / merge on a small sweep of the one-box scene: worker processes, results.csv and
// steps.csv with the parameters as columns; a re-run skips finished trials; one worker and two give
// the same tables (timing columns aside), and so do two shards; a timed-out trial is recorded and
// the sweep goes on; a bad sweep is one line and runs nothing.

#include "run_tactex.hpp"

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;

namespace tactex {
namespace {

/// A CSV file as rows of named cells (quoted cells hold no commas here: ours are plain).
struct Table {
  std::vector<std::string> columns;
  std::vector<std::map<std::string, std::string>> rows;
};

Table readCsv(const fs::path& path) {
  Table t;
  std::ifstream in(path);
  std::string line;
  const auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::string cell;
    bool quoted = false;
    for (const char c : l) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) out.push_back(cell), cell.clear();
      else cell += c;
    }
    out.push_back(cell);
    return out;
  };
  if (std::getline(in, line)) t.columns = split(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    std::map<std::string, std::string> row;
    for (size_t k = 0; k < t.columns.size() && k < cells.size(); ++k) row[t.columns[k]] = cells[k];
    t.rows.push_back(row);
  }
  return t;
}

/// The rows without timing columns (_s), keyed by trial and object, for comparing runs.
std::map<std::string, std::map<std::string, std::string>> deterministic(const Table& t) {
  std::map<std::string, std::map<std::string, std::string>> out;
  for (const auto& row : t.rows) {
    std::map<std::string, std::string> kept;
    for (const auto& [k, v] : row)
      if (k.size() < 2 || k.compare(k.size() - 2, 2, "_s") != 0) kept[k] = v;
    out[row.at("trial") + "/" + row.at("objects.id") + "/" + (row.count("step") ? row.at("step") : "")] = kept;
  }
  return out;
}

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
  const Table results = readCsv(dir / "two" / "results.csv");
  ASSERT_EQ(results.rows.size(), 4u);  // one box per trial
  for (const auto& row : results.rows) {
    EXPECT_EQ(row.at("status"), "ok");
    EXPECT_EQ(row.at("objects.true_id"), "box");
    EXPECT_FALSE(row.at("objects.segmentation.recall").empty());
    EXPECT_TRUE(row.at("config.explore.max_pushes") == "2" || row.at("config.explore.max_pushes") == "3");
    EXPECT_LE(std::stoi(row.at("objects.pushes")), std::stoi(row.at("config.explore.max_pushes")));
    EXPECT_FALSE(row.at("wall_time_s").empty());
  }
  const Table steps = readCsv(dir / "two" / "steps.csv");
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
    const auto two = deterministic(readCsv(dir / "two" / table));
    EXPECT_EQ(deterministic(readCsv(dir / "one" / table)), two) << table;
    EXPECT_EQ(deterministic(readCsv(dir / "shards" / table)), two) << table;
  }
}

TEST(Sweep, ATimedOutTrialIsRecordedAndTheSweepGoesOn) {
  const fs::path dir = test::scratchFolder("sweep_timeout");
  const fs::path spec = sweepFile(dir);
  const CommandResult run = tactex("sweep run " + spec.string() + " --out " + (dir / "out").string() + " --jobs 2 --timeout 0.05");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("0 ok, 4 failed"), std::string::npos) << run.output;
  ASSERT_EQ(tactex("sweep merge " + (dir / "out").string()).exit_code, 0);
  const Table results = readCsv(dir / "out" / "results.csv");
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
