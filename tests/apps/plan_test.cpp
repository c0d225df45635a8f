// `tactex plan` on a tracked demo run: plan.json's contents, the picture, bad input.

#include "run_tactex.hpp"

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace tactex {
namespace {

const fs::path& trackedDemo() {  // the demo's pushes (can, book, mug), tracked
  static const fs::path dir = [] {
    const fs::path d = test::scratchFolder("plan_demo");
    const CommandResult demo = tactex("demo --out " + (d / "cap").string() + " --frames 3 --seed 5");
    EXPECT_EQ(demo.exit_code, 0) << demo.output;
    const CommandResult track = tactex("track " + (d / "cap").string() + " --out " + (d / "track").string() + " --no-pictures");
    EXPECT_EQ(track.exit_code, 0) << track.output;
    return d;
  }();
  return dir;
}

TEST(Plan, ATrackedModelGetsGoalsFromBothPlannersAndPushes) {
  const fs::path dir = trackedDemo();
  std::ifstream tj(dir / "track" / "track.json");
  const nlohmann::json track = nlohmann::json::parse(tj);
  ASSERT_EQ(track["plane"]["status"], "ok");
  ASSERT_TRUE(track["plane"].contains("normal"));
  std::string id;
  for (const auto& m : track["models"])
    if (m["movable"].get<bool>() && m["points"].get<int>() > 500) id = m["id"];
  ASSERT_FALSE(id.empty());
  const std::string scene = test::sourcePath("configs/scenes/tabletop.yaml");
  const CommandResult run = tactex("plan " + (dir / "track").string() + " --model " + id + " --out " + (dir / "plan").string() +
                                   " --scene " + scene);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(dir / "plan" / "plan.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* kind : {"astar", "nlopt"}) {
    EXPECT_EQ(j["planners"][kind]["status"], "ok") << kind << ": " << j["planners"][kind].dump();
    EXPECT_TRUE(j["planners"][kind]["path_free"].get<bool>()) << kind;
    EXPECT_TRUE(j["planners"][kind].contains("goal_potential")) << kind;
  }
  EXPECT_GE(j["actions"].size(), 1u) << j.dump(2);
  EXPECT_EQ(j["reach"]["max"].get<double>(), 0.85);
  EXPECT_TRUE(fs::file_size(dir / "plan" / "plan.png") > 1000);
}

TEST(Plan, UnknownModelsAndMissingFoldersAreErrorsNamingThem) {
  const fs::path dir = trackedDemo();
  const CommandResult unknown = tactex("plan " + (dir / "track").string() + " --model nosuch --out " + (dir / "bad").string());
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("nosuch"), std::string::npos) << unknown.output;
  EXPECT_NE(unknown.output.find("models:"), std::string::npos) << unknown.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  const CommandResult missing = tactex("plan " + (dir / "nowhere").string() + " --model o0 --out " + (dir / "bad").string());
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("nowhere"), std::string::npos) << missing.output;
}

}  // namespace
}  // namespace tactex
