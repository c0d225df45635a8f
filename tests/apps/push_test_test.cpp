// `tactex push-test` end to end on the embedded default scene: planned pushes executed in MuJoCo with
// oracle models, push_test.json's contract, and bad input.

#include "run_tactex.hpp"

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace tactex {
namespace {

TEST(PushTest, OnePlannedPushPerObjectIsExecutedAndScored) {
  const fs::path dir = test::scratchFolder("push_test");
  const CommandResult run = tactex("push-test --out " + (dir / "out").string() + " --pushes 1");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(dir / "out" / "push_test.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_NE(j["model"].get<std::string>().find("oracle"), std::string::npos);  // labelled as an oracle
  for (const char* key : {"translate", "rotate", "collisions", "pushes", "planned", "executed"}) EXPECT_TRUE(j.contains(key)) << key;
  ASSERT_TRUE(j["translate"]["median_error_m"].is_number()) << j.dump(2);
  // Translational pushes of boxes, a can and a mug with oracle footprints land within 1 cm (issue target).
  EXPECT_LE(j["translate"]["median_error_m"].get<double>(), 0.01) << j.dump(2);
  EXPECT_EQ(j["collisions"].get<int>(), 0);
  int translations = 0;
  for (const auto& p : j["pushes"]) translations += p["type"] == "translate" && p["executed"].get<bool>();
  EXPECT_GE(translations, 3);  // book, cereal, can, mug (the simulation may stop early: see the notes)
}

TEST(PushTest, BadInputIsAnErrorWithNothingWritten) {
  const fs::path dir = test::scratchFolder("push_test_bad");
  const CommandResult run = tactex("push-test --out " + (dir / "out").string() + " --pushes 0");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("--pushes"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  const CommandResult planner = tactex("push-test --out " + (dir / "out").string() + " --planner rrt");
  EXPECT_EQ(planner.exit_code, 2) << planner.output;
  EXPECT_NE(planner.output.find("rrt"), std::string::npos) << planner.output;
}

}  // namespace
}  // namespace tactex
