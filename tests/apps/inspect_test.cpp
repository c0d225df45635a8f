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
