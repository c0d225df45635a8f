// `tactex rocks` on the default terrain: the perception stage (the range capture, the pictures and a
// summary scored against the scene's truth) and the whole cycle (grasps one rock after another, their
// contact sheet and the grasp scores); bad scenes fail with one line and write nothing.

#include "run_tactex.hpp"

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using nlohmann::json;

namespace tactex {
namespace {

TEST(Rocks, ThePerceptionStageWritesTheRangeImagesPicturesAndAScoredSummary) {
  const fs::path out = fs::path(test::scratchFolder("rocks_perception")) / "run";
  const std::string scene = test::sourcePath("configs/scenes/rocks.yaml");
  const CommandResult run = tactex("rocks --scene " + scene + " --out " + out.string() + " --seed 4 --stage perception");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* f : {"summary.json", "features.png", "selection.png", "range/x.png", "range/status.png", "range/range.yaml"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream in(out / "summary.json");
  const json s = json::parse(in);
  EXPECT_EQ(s["seed"], 4);
  ASSERT_GE(s["rocks"].size(), 3u);
  // The keys, fractions and metres.
  const json& det = s["detection"];
  EXPECT_GE(det["graspable"].get<int>(), 1);
  for (const char* k : {"recall", "precision"}) {
    EXPECT_GE(det[k].get<double>(), 0.0);
    EXPECT_LE(det[k].get<double>(), 1.0);
  }
  // Seed 4 (measured): 5 of 6 graspable rocks detected, 5 of 5 detections matched, IoU median 0.74.
  EXPECT_GE(det["recall"].get<double>(), 0.6) << det.dump();
  EXPECT_GE(det["precision"].get<double>(), 0.8) << det.dump();
  EXPECT_GE(s["contour_iou_median"].get<double>(), 0.6);
  EXPECT_LT(s["fit"]["center_error_median_m"].get<double>(), 0.015);  // measured 9.3 mm
  EXPECT_GT(s["features"]["shadow_pixels"].get<int>(), 0);
  EXPECT_GT(s["features"]["discontinuity_pixels"].get<int>(), 0);
  for (const char* f : {"contours.png", "superquadrics.png"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  // The same seed, the same numbers.
  const fs::path again = fs::path(test::scratchFolder("rocks_perception_again")) / "run";
  ASSERT_EQ(tactex("rocks --scene " + scene + " --out " + again.string() + " --seed 4 --no-pictures --stage perception").exit_code, 0);
  std::ifstream in2(again / "summary.json");
  const json s2 = json::parse(in2);
  EXPECT_EQ(s2["detections"], s["detections"]);
  EXPECT_EQ(s2["rocks"], s["rocks"]);
  EXPECT_EQ(s["fit"]["error_function"], "solina-bajcsy");
  EXPECT_EQ(s["fit"]["footprint_stride"], 8);
  // Another error function from the command line: the same detections, other superquadrics.
  const fs::path radial = fs::path(test::scratchFolder("rocks_perception_radial")) / "run";
  ASSERT_EQ(tactex("rocks --scene " + scene + " --out " + radial.string() +
                   " --seed 4 --no-pictures --stage perception --fit-error radial --footprint-stride 16")
                .exit_code,
            0);
  std::ifstream in3(radial / "summary.json");
  const json s3 = json::parse(in3);
  EXPECT_EQ(s3["fit"]["error_function"], "radial");
  EXPECT_EQ(s3["fit"]["footprint_stride"], 16);
  ASSERT_EQ(s3["detections"].size(), s["detections"].size());
  EXPECT_EQ(s3["detection"], s["detection"]);
  EXPECT_NE(s3["detections"][0]["superquadric"], s["detections"][0]["superquadric"]);
  EXPECT_LT(s3["fit"]["center_error_median_m"].get<double>(), 0.015);
}

TEST(Rocks, SeveralTerrainsPoolTheirScores) {
  const fs::path out = fs::path(test::scratchFolder("rocks_terrains")) / "run";
  const std::string scene = test::sourcePath("configs/scenes/rocks.yaml");
  const CommandResult run = tactex("rocks --scene " + scene + " --out " + out.string() + " --seed 3 --terrains 2");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(out / "summary.json");
  const json s = json::parse(in);
  ASSERT_EQ(s["terrains"].size(), 2u);
  int graspable = 0, detected = 0;
  for (const json& t : s["terrains"]) {
    EXPECT_TRUE(fs::exists(out / t["folder"].get<std::string>() / "summary.json")) << t.dump();
    graspable += t["graspable"].get<int>(), detected += t["graspable_detected"].get<int>();
  }
  EXPECT_EQ(s["seeds"], json::array({3, 4}));
  EXPECT_EQ(s["detection"]["graspable"].get<int>(), graspable);
  EXPECT_NEAR(s["detection"]["recall"].get<double>(), static_cast<double>(detected) / graspable, 1e-12);
  EXPECT_TRUE(fs::exists(out / "terrains/seed_3/contours.png"));   // pictures of the first terrain only
  EXPECT_FALSE(fs::exists(out / "terrains/seed_4/contours.png"));
  // The cycle's grasp scores pool too.
  int grasp_graspable = 0, succeeded = 0;
  for (const json& t : s["terrains"])
    grasp_graspable += t["grasp"]["graspable"].get<int>(), succeeded += t["grasp"]["succeeded"].get<int>();
  EXPECT_EQ(s["grasp"]["graspable"].get<int>(), grasp_graspable);
  EXPECT_EQ(s["grasp"]["succeeded"].get<int>(), succeeded);
}

TEST(Rocks, TheCyclePicksRocksOneAfterAnotherAndScoresTheGrasps) {
  const fs::path out = fs::path(test::scratchFolder("rocks_cycle")) / "run";
  const std::string scene = test::sourcePath("configs/scenes/rocks.yaml");
  const CommandResult run = tactex("rocks --scene " + scene + " --out " + out.string() + " --seed 5");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("grasp success"), std::string::npos) << run.output;
  for (const char* f : {"summary.json", "grasps.png", "contours.png", "superquadrics.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream in(out / "summary.json");
  const json s = json::parse(in);
  EXPECT_EQ(s["stage"], "cycle");
  const json& g = s["grasp"];
  // Seed 5 (measured): 4 graspable rocks (2-8 cm, buried <= 30 %, clear of neighbours), 4 picked.
  EXPECT_GE(g["graspable"].get<int>(), 3) << g.dump();
  EXPECT_GE(g["succeeded"].get<int>(), g["graspable"].get<int>() - 1) << g.dump();
  EXPECT_LE(g["succeeded"].get<int>(), g["attempted"].get<int>());
  EXPECT_LE(g["attempted"].get<int>(), g["graspable"].get<int>());
  EXPECT_EQ(g["grasps"].get<size_t>(), s["attempts"].size());
  EXPECT_EQ(s["cycle"].size(), s["attempts"].size() + 1);  // a capture after every grasp
  EXPECT_EQ(g["stop"], "nothing_left");
  // Each rock's verdict agrees with the counts; a picked rock was lifted by some attempt.
  int graspable = 0, picked = 0;
  for (const json& r : s["rocks"]) {
    graspable += r["grasp"]["graspable"].get<bool>();
    picked += r["grasp"]["graspable"].get<bool>() && r["grasp"]["picked"].get<bool>();
    if (!r["grasp"]["graspable"].get<bool>() && r["graspable"].get<bool>()) {
      EXPECT_NE(r["grasp"]["truth_plan"].get<std::string>().find("hits a neighbour"), std::string::npos) << r.dump();
    }
  }
  EXPECT_EQ(graspable, g["graspable"].get<int>());
  EXPECT_EQ(picked, g["succeeded"].get<int>());
  for (const json& a : s["attempts"]) {
    EXPECT_TRUE(a["report"]["status"] == "holding" || a["report"]["status"] == "empty") << a.dump();
    EXPECT_EQ(a["report"]["status"] == "holding", !a["truth"]["lifted"].empty()) << a.dump();
  }
  EXPECT_GT(s["time_split_s"]["physics_wall"].get<double>(), 0.0);
  EXPECT_GT(s["time_split_s"]["cycle_excluding_physics_per_grasp"].get<double>(), 0.0);
  // The same seed, the same grasps.
  const fs::path again = fs::path(test::scratchFolder("rocks_cycle_again")) / "run";
  ASSERT_EQ(tactex("rocks --scene " + scene + " --out " + again.string() + " --seed 5 --no-pictures").exit_code, 0);
  std::ifstream in2(again / "summary.json");
  const json s2 = json::parse(in2);
  EXPECT_EQ(s2["grasp"], s["grasp"]);
  ASSERT_EQ(s2["attempts"].size(), s["attempts"].size());
  for (size_t k = 0; k < s["attempts"].size(); ++k) {
    EXPECT_EQ(s2["attempts"][k]["plan"], s["attempts"][k]["plan"]);
    EXPECT_EQ(s2["attempts"][k]["truth"]["lifted"], s["attempts"][k]["truth"]["lifted"]);
  }
}

TEST(Rocks, TheSurfaceModelAddsDeformableSurfacesScoredAgainstTheTrueRocks) {
  const fs::path out = fs::path(test::scratchFolder("rocks_surface")) / "run";
  const CommandResult run =
      tactex("rocks --scene " + test::sourcePath("configs/scenes/rocks.yaml") + " --out " + out.string() + " --model surface --stage perception");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(fs::exists(out / "surfaces.png"));
  std::ifstream in(out / "summary.json");
  const json s = json::parse(in);
  EXPECT_EQ(s["model"], "surface");
  ASSERT_TRUE(s["surface_distance_median_m"].is_number()) << s["surface_distance_median_m"];
  EXPECT_LT(s["surface_distance_median_m"].get<double>(), 0.004);  // measured 0.89 mm (seed 0)
  int with_surface = 0;
  for (const json& d : s["detections"]) with_surface += d.contains("surface");
  EXPECT_GE(with_surface, 1);
  EXPECT_EQ(tactex("rocks --scene " + test::sourcePath("configs/scenes/rocks.yaml") + " --out " + out.string() + "2 --model mesh").exit_code, 2);
  const CommandResult bad_error =
      tactex("rocks --scene " + test::sourcePath("configs/scenes/rocks.yaml") + " --out " + out.string() + "3 --fit-error l2");
  EXPECT_EQ(bad_error.exit_code, 2);
  EXPECT_NE(bad_error.output.find("unknown --fit-error 'l2' (paper, solina-bajcsy, radial)"), std::string::npos) << bad_error.output;
  EXPECT_FALSE(fs::exists(out.string() + "3"));
}

TEST(Rocks, BadScenesFailWithOneLineAndWriteNothing) {
  const fs::path dir = test::scratchFolder("rocks_bad");
  test::writeText((dir / "bad.yaml").string(), "format: tactex-scene/2\nterrain: {size: [0.4, 0.4], cell: -1}\n");
  const CommandResult run = tactex("rocks --scene " + (dir / "bad.yaml").string() + " --out " + (dir / "run").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("bad.yaml:2: terrain.cell"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir / "run"));
  const CommandResult table = tactex("rocks --scene " + test::sourcePath("configs/scenes/tabletop.yaml") + " --out " + (dir / "run").string());
  EXPECT_EQ(table.exit_code, 2) << table.output;
  EXPECT_NE(table.output.find("tabletop.yaml"), std::string::npos) << table.output;
  EXPECT_FALSE(fs::exists(dir / "run"));
}

}  // namespace
}  // namespace tactex
