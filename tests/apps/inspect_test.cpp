// tactex inspect on a simulated capture: the plane against the truth, candidates matched to the
// true objects, an initial push, pictures; a bad capture is one line and writes nothing.

#include "run_tactex.hpp"

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

namespace fs = std::filesystem;

namespace tactex {
namespace {

TEST(Inspect, SimulatedCaptureScoresAgainstTheTruth) {
  const fs::path dir = test::scratchFolder("inspect");
  const std::string scene = test::sourcePath("configs/scenes/tabletop.yaml");
  ASSERT_EQ(tactex("render --scene " + scene + " --out " + (dir / "cap").string() + " --frames 5 --seed 2").exit_code, 0);
  const CommandResult run =
      tactex("inspect " + (dir / "cap").string() + " --out " + (dir / "inspect").string() + " --scene " + scene);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(dir / "inspect" / "inspect.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["plane"]["status"], "ok");
  EXPECT_LT(j["plane"]["angle_error_deg"].get<double>(), 0.3);
  EXPECT_LT(j["plane"]["distance_error_at_table_corners_m"].get<double>(), 0.003);
  ASSERT_EQ(j["candidates"].size(), 5u);
  std::set<std::string> matched;
  for (const auto& c : j["candidates"]) {
    EXPECT_GT(c["match"]["overlap"].get<double>(), 0.8) << c;
    matched.insert(c["match"]["object"].get<std::string>());
    EXPECT_TRUE(c["reachable"].get<bool>());
  }
  EXPECT_EQ(matched, (std::set<std::string>{"book", "cereal", "can", "mug", "stone"}));
  EXPECT_EQ(j["initial_push"]["status"], "ok");
  EXPECT_EQ(j["initial_push"]["frame"], "world");
  for (const char* picture : {"noisy.png", "std_histogram.png", "plane.png", "candidates.png"})
    EXPECT_TRUE(fs::is_regular_file(dir / "inspect" / picture)) << picture;
}

// The explorer's first state, inspected from its own capture with its configuration, gives the same
// support plane and the same initial push: inspect is the exploration's scene perception, not a copy.
TEST(Inspect, AgreesWithTheExplorerOnItsOwnCapture) {
  const fs::path dir = test::scratchFolder("inspect_explore");
  const std::string scene = test::sourcePath("tests/fixtures/scenes/good/one_box.yaml");
  const std::string config = (dir / "config.yaml").string();
  test::writeText(config, "seed: 4\nexplore: {max_pushes: 1}\nperception: {initial_push: {distance: 0.04}}\n");
  ASSERT_EQ(tactex("explore --scene " + scene + " --out " + (dir / "run").string() + " --config " + config + " --no-pictures").exit_code, 0);
  const CommandResult run = tactex("inspect " + (dir / "run" / "capture").string() + " --out " + (dir / "inspect").string() +
                                   " --scene " + scene + " --config " + config + " --no-pictures");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_FALSE(fs::exists(dir / "inspect" / "plane.png"));
  std::ifstream summary_in(dir / "run" / "summary.json"), inspect_in(dir / "inspect" / "inspect.json"),
      trace_in(dir / "run" / "trace.jsonl");
  const nlohmann::json summary = nlohmann::json::parse(summary_in), seen = nlohmann::json::parse(inspect_in);
  std::string first_step;
  std::getline(trace_in, first_step);
  const nlohmann::json step = nlohmann::json::parse(first_step);
  for (const char* key : {"angle_error_deg", "distance_error_m"})
    EXPECT_NEAR(seen["table_plane"][key].get<double>(), summary["table_plane"][key].get<double>(), 1e-6) << key;
  ASSERT_EQ(step["kind"], "initial");
  ASSERT_EQ(seen["initial_push"]["status"], "ok");
  EXPECT_DOUBLE_EQ(seen["initial_push"]["distance"].get<double>(), 0.04);  // the configuration's, not the default
  for (const char* key : {"contact", "direction"})
    for (int k = 0; k < 2; ++k)
      EXPECT_NEAR(seen["initial_push"][key][k].get<double>(), step["action"][key][k].get<double>(), 1e-6) << key;
  EXPECT_DOUBLE_EQ(seen["initial_push"]["height"].get<double>(), step["action"]["height"].get<double>());
}

TEST(Inspect, AMissingCaptureIsOneLineAndWritesNothing) {
  const fs::path dir = test::scratchFolder("inspect_bad");
  const CommandResult run = tactex("inspect " + (dir / "nope").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  EXPECT_NE(run.output.find("nope"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace tactex
