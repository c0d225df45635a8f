// `tactex explore` on a YCB object from TACTEX_DATA_DIR: the mustard bottle, tall and seen from one
// side, where the fingers come down on the part of it the model lacks.

#include "run_tactex.hpp"

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <string>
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

}  // namespace
}  // namespace tactex
