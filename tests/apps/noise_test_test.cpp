// `tactex noise-test` end to end on the embedded default scene: the depth-spread histogram, the share
// above eps_std, and the change sets between two still states with and without the filter; bad input.

#include "run_tactex.hpp"

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace tactex {
namespace {

TEST(NoiseTest, TheFilterRemovesTheChangeSetFalsePositivesOfAStillScene) {
  const fs::path dir = test::scratchFolder("noise_test");
  const CommandResult run = tactex("noise-test --out " + (dir / "out").string() + " --frames 10 --seed 3");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(dir / "out" / "noise_test.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  // The histogram holds every measured pixel once; a few of them spread above eps_std (edges).
  size_t binned = 0;
  for (const auto& b : j["histogram"]) binned += b["pixels"].get<size_t>();
  EXPECT_EQ(binned, j["measured_pixels"].get<size_t>());
  EXPECT_GT(j["measured_pixels"].get<size_t>(), 100000u);
  const double share = j["share_above_eps"].get<double>();
  EXPECT_GT(share, 0.0);
  EXPECT_LT(share, 0.02) << "nearly all pixels spread little (thesis Fig. 5.13 (e))";
  // Nothing moved: without the filter the noisy pixels make change sets, with it (almost) none.
  const auto fp = [&](const char* which) {
    return j["change_sets"][which]["minus"].get<size_t>() + j["change_sets"][which]["plus"].get<size_t>();
  };
  std::cout << "[ measured ] " << share * 100.0 << " % above eps_std; change-set false positives " << fp("filtered")
            << " with the filter, " << fp("unfiltered") << " without\n";
  EXPECT_GT(fp("unfiltered"), 100u);
  EXPECT_LT(fp("filtered") * 10, fp("unfiltered"));
}

TEST(NoiseTest, BadInputIsAnErrorWithNothingWritten) {
  const fs::path dir = test::scratchFolder("noise_test_bad");
  const CommandResult run = tactex("noise-test --out " + (dir / "out").string() + " --frames 1");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("frames"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace tactex
