// `tactex explore` on YCB objects from TACTEX_DATA_DIR: the mustard bottle, tall and seen from one
// side, where the fingers come down on the part of it the model lacks; the potted meat can, whose
// outline is nearly the same turned by a half turn.

#include "run_tactex.hpp"

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;

namespace tactex {
namespace {

TEST(ExploreYcb, FingersThatLandedTwiceInOnePlaceAreNotSentThereAgain) {
  // Measured (fifteenth session, seed 2): before a landing's felt point grew with the landings
  // there, the same push landed five times in a row within 5 mm (steps 17-25), a third of the
  // budget; now twice. Seed 1 landed three times in one place before, now once.
  TACTEX_REQUIRE_DATA_DIR(data);
  const fs::path out = fs::path(test::scratchFolder("explore_mustard")) / "run";
  const CommandResult run = tactex("explore --ycb YcbMustardBottle --seed 2 --no-pictures --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream trace(out / "trace.jsonl");
  ASSERT_TRUE(trace);
  std::vector<Eigen::Vector2d> landed;  // plane frame, where the push meant to touch
  for (std::string line; std::getline(trace, line);) {
    const json r = json::parse(line);
    if (!r.contains("action") || !r["action"].value("landed", false)) continue;
    const json& c = r["action"]["contact"];
    const Eigen::Vector2d at(c[0].get<double>(), c[1].get<double>());
    int before = 0;
    for (const Eigen::Vector2d& q : landed) before += (q - at).norm() < 0.01;
    EXPECT_LT(before, 2) << "a third landing within 1 cm of two earlier ones: " << line;
    landed.push_back(at);
  }
  std::ifstream in(out / "summary.json");
  const json summary = json::parse(in);
  ASSERT_EQ(summary["objects"].size(), 1u);
  EXPECT_EQ(summary["objects"][0]["pushes"].get<int>(), 16);  // the whole budget, not stuck
}

TEST(ExploreYcb, ATurnedPottedMeatCanIsRelocalizedAtItsTurnNotAtItsHalfTurnedTwin) {
  // Seed 1, push 6 (a 34 deg turn) is relocalized. With every coarse stage, the registrations that
  // start near the true turn ended at 15-27 deg, the view seeing through 12-26 % of the model, and
  // only half-turned twins were accepted: the whole chain after it 168 deg off (sixteenth session,
  // notebooks_docs/refinement.md). From 3 cm down they find the turn.
  TACTEX_REQUIRE_DATA_DIR(data);
  const fs::path dir = test::scratchFolder("explore_potted_meat");
  const auto rotation = [&](const std::string& name, const std::string& args) {
    const CommandResult run =
        tactex("explore --ycb YcbPottedMeatCan --seed 1 --no-pictures --out " + (dir / name).string() + args);
    EXPECT_EQ(run.exit_code, 0) << run.output;
    std::ifstream in(dir / name / "summary.json");
    const json summary = json::parse(in);
    EXPECT_EQ(summary["objects"].size(), 1u);
    const json& e = summary["objects"][0]["pose_error"];
    std::cout << "[ measured ] " << name << ": rotation " << e["sequential"]["rot_deg"].get<double>() << " deg tracked, "
              << e["refined"]["rot_deg"].get<double>() << " deg refined (medians)\n";
    return std::pair(e["sequential"]["rot_deg"].get<double>(), e["refined"]["rot_deg"].get<double>());
  };
  const fs::path wide = dir / "wide.yaml";
  test::writeText(wide.string(), "tracking: {relocalize_placed_max_distance: 0}\n");
  const auto [wide_tracked, wide_refined] = rotation("wide", " --config " + wide.string());
  const auto [tracked, refined] = rotation("placed", "");
  EXPECT_GT(wide_tracked, 90.0);  // the twin, without the narrower stages
  EXPECT_LT(tracked, 10.0);
  EXPECT_LT(refined, tracked);
}

}  // namespace
}  // namespace tactex
