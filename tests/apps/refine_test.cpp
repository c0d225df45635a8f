// tactex refine over a recorded capture (the refinement issue), with no simulator: the capture an
// exploration of one box wrote gives the same tracking (the same sequential pose errors) and the
// refined poses beside them, explore's outputs and summary keys; a capture missing a frame file
// is one line naming it, exit 2, nothing written.

#include "read_json.hpp"
#include "run_tactex.hpp"

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace fs = std::filesystem;

namespace tactex {
namespace {

const fs::path& oneBoxRun() {  // an exploration of one box: its capture is what a robot would record
  static const fs::path dir = [] {
    const fs::path d = test::scratchFolder("refine_one_box");
    const std::string scene = test::sourcePath("tests/fixtures/scenes/good/one_box.yaml");
    const CommandResult run = tactex("explore --scene " + scene + " --seed 0 --no-pictures --out " + (d / "explore").string());
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return d;
  }();
  return dir;
}

TEST(Refine, ACaptureGivesExploresOutputsWithRefinedPoses) {
  const fs::path dir = oneBoxRun();
  const std::string scene = test::sourcePath("tests/fixtures/scenes/good/one_box.yaml");
  const CommandResult run =
      tactex("refine " + (dir / "explore" / "capture").string() + " --scene " + scene + " --out " + (dir / "refine").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::cout << "[ measured ] " << run.output;
  for (const char* f : {"summary.json", "trace.jsonl", "report.html", "models/o0.ply", "masks/000_o0.png", "overlays"})
    EXPECT_TRUE(fs::exists(dir / "refine" / f)) << f;
  const nlohmann::json s = test::readJson(dir / "refine" / "summary.json");
  ASSERT_EQ(s["objects"].size(), 1u);
  const nlohmann::json& o = s["objects"][0];
  EXPECT_EQ(o["true_id"], "box");
  EXPECT_EQ(o["stop_reason"], "capture_end");
  EXPECT_EQ(o["refinement"]["status"], "ok");
  const nlohmann::json& e = o["pose_error"];
  ASSERT_TRUE(e["sequential"].is_object() && e["refined"].is_object()) << e.dump();
  EXPECT_EQ(e["measured_at"], "true centroid");
  EXPECT_LT(e["refined"]["rot_deg"].get<double>(), e["sequential"]["rot_deg"].get<double>());
  // The translation is not always improved: 0.95 mm refined against 0.82 mm tracked on this run.
  // With the box's edges left out of the views (refine.max_curvature 0.08) it was 1.74 mm, a constant
  // offset from state 2 on (notebooks_docs/refinement.md, "Edges and handles kept").
  std::cout << "[ measured ] one box, translation " << e["sequential"]["trans_m"].get<double>() * 1e3 << " mm tracked, "
            << e["refined"]["trans_m"].get<double>() * 1e3 << " mm refined\n";
  EXPECT_LT(e["refined"]["trans_m"].get<double>(), 0.0015);
  EXPECT_LT(o["model"]["chamfer_mean_m"].get<double>(), 0.0025);
  EXPECT_EQ(o["poses"].size(), s["states"].get<size_t>());
  // The exploration tracked the same frames: the same sequential chain. Recorded pushes have no
  // plan, so no push errors.
  const nlohmann::json x = test::readJson(dir / "explore" / "summary.json");
  const nlohmann::json& xe = x["objects"][0]["pose_error"];
  EXPECT_NEAR(xe["sequential"]["rot_deg"].get<double>(), e["sequential"]["rot_deg"].get<double>(), 1e-9);
  EXPECT_NEAR(xe["sequential"]["trans_m"].get<double>(), e["sequential"]["trans_m"].get<double>(), 1e-12);
  EXPECT_NEAR(xe["refined"]["rot_deg"].get<double>(), e["refined"]["rot_deg"].get<double>(), 1e-9);
  EXPECT_TRUE(s["push_error"]["translate_median_m"].is_null());
  for (const auto& step : o["steps"]) EXPECT_FALSE(step.contains("planned"));
}

TEST(Refine, WithoutRefinementThePosesAreTheTrackedOnes) {
  const fs::path dir = oneBoxRun();
  const CommandResult run = tactex("refine " + (dir / "explore" / "capture").string() + " --no-refine --no-pictures --out " +
                                   (dir / "tracked").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json o = test::readJson(dir / "tracked" / "summary.json")["objects"][0];
  EXPECT_FALSE(o.contains("refinement"));
  EXPECT_TRUE(o["pose_error"]["refined"].is_null());
  EXPECT_EQ(o["pose_error"]["measured_at"], "object frame origin");  // no scene: no true centroid
  EXPECT_FALSE(fs::exists(dir / "tracked" / "overlays"));
}

TEST(Refine, ACaptureMissingAFrameFileIsOneLineAndWritesNothing) {
  const fs::path dir = oneBoxRun();
  const fs::path broken = fs::path(test::scratchFolder("refine_missing_frame")) / "capture";
  fs::copy(dir / "explore" / "capture", broken, fs::copy_options::recursive);
  const fs::path victim = broken / "depth" / "000007.png";  // a frame of the second state
  ASSERT_TRUE(fs::remove(victim));
  const fs::path out = broken.parent_path() / "out";
  const CommandResult run = tactex("refine " + broken.string() + " --out " + out.string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("depth/000007.png"), std::string::npos) << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Refine, ABadConfigurationIsOneLine) {
  const fs::path work = fs::path(test::scratchFolder("refine_bad_config"));
  test::writeText((work / "cfg.yaml").string(), "refine: {prior_sigma: -1}\n");
  const CommandResult run = tactex("refine " + (oneBoxRun() / "explore" / "capture").string() + " --config " +
                                   (work / "cfg.yaml").string() + " --out " + (work / "out").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("refine.prior_sigma must be positive"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(work / "out"));
}

}  // namespace
}  // namespace tactex
