// tactex track on a simulated capture of the demo's pushes: one model per pushed object, matched to
// the true object, tracked within tolerance, masks scored, pictures and PLY models written; bad input
// is one line and writes nothing; the same capture gives the same numbers.

#include "read_json.hpp"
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

const fs::path& demoCapture() {  // the demo's three pushes: can, book, mug (5 frames per state)
  static const fs::path dir = [] {
    const fs::path d = test::scratchFolder("track_demo");
    const CommandResult run = tactex("demo --out " + (d / "cap").string() + " --frames 5 --seed 3");
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return d;
  }();
  return dir;
}

TEST(Track, DemoPushesGiveOneTrackedModelPerPushedObject) {
  const fs::path dir = demoCapture();
  const std::string scene = test::sourcePath("configs/scenes/tabletop.yaml");
  const CommandResult run = tactex("track " + (dir / "cap").string() + " --out " + (dir / "track").string() + " --scene " + scene);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json j = test::readJson(dir / "track" / "track.json");
  EXPECT_EQ(j["states"], 4);
  ASSERT_EQ(j["steps"].size(), 3u);
  std::set<std::string> truths;
  for (const auto& m : j["models"]) {
    ASSERT_FALSE(m["truth"].is_null()) << m["id"];
    truths.insert(m["truth"].get<std::string>());
    EXPECT_TRUE(m["movable"].get<bool>());
    EXPECT_GT(m["points"].get<int>(), 500) << m["truth"];
    EXPECT_TRUE(fs::is_regular_file(dir / "track" / "models" / (m["id"].get<std::string>() + ".ply")));
    ASSERT_EQ(m["transitions"].size(), 1u) << m["truth"];
    const auto& t = m["transitions"][0];
    if (t.at("tracked").get<bool>()) {  // an accepted motion is accurate
      // The mug is the thesis's failure case: only its handle shows its turn about the vertical.
      const double max_deg = m["truth"] == "mug" ? 5.0 : 2.0;
      EXPECT_LT(t.at("error").at("translation_m").get<double>(), 0.005) << m["truth"];
      EXPECT_LT(t.at("error").at("rotation_deg").get<double>(), max_deg) << m["truth"];
    }
    const auto& last = m.at("states").back();
    EXPECT_GT(last.at("projected").at("recall").get<double>(), 0.6) << m["truth"];
    // The state after its push holds its C+: the partial mask there lies on the object.
    const auto& after = m.at("states").at(t.at("from_state").get<size_t>() + 1);
    EXPECT_GT(after.at("partial").at("precision").get<double>(), 0.95) << m["truth"];
  }
  EXPECT_EQ(truths, (std::set<std::string>{"can", "book", "mug"}));
  size_t tracked = 0;
  for (const auto& s : j["steps"]) {
    EXPECT_EQ(s["outcome"], "moved");
    tracked += s["tracking"]["status"] == "ok";
  }
  EXPECT_GE(tracked, 2u) << "the can and the book at least";
  for (int s = 0; s < 3; ++s) EXPECT_TRUE(fs::is_regular_file(dir / "track" / ("changes_state00" + std::to_string(s) + ".png")));
  for (int s = 0; s < 4; ++s)
    EXPECT_TRUE(fs::is_regular_file(dir / "track" / ("segmentation_state00" + std::to_string(s) + ".png")));
}

TEST(Track, TheSameCaptureGivesTheSameNumbers) {
  const fs::path dir = demoCapture();
  for (const char* out : {"a", "b"})
    ASSERT_EQ(tactex("track " + (dir / "cap").string() + " --out " + (dir / out).string() + " --no-pictures --no-grabcut").exit_code, 0);
  nlohmann::json a = test::readJson(dir / "a" / "track.json"), b = test::readJson(dir / "b" / "track.json");
  for (nlohmann::json* j : {&a, &b}) {  // timings differ, everything else must not
    j->erase("seconds_total");
    j->erase("capture");
    for (auto& s : (*j)["steps"]) s.erase("seconds");
  }
  EXPECT_EQ(a, b);
}

TEST(Track, AMissingCaptureIsOneLineAndWritesNothing) {
  const fs::path dir = test::scratchFolder("track_bad");
  const CommandResult run = tactex("track " + (dir / "nope").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  EXPECT_NE(run.output.find("nope"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Track, ACorruptDepthImageIsOneLineNamingTheFile) {
  const fs::path dir = test::scratchFolder("track_corrupt");
  ASSERT_EQ(tactex("render --scene " + test::sourcePath("configs/scenes/tabletop.yaml") + " --out " + (dir / "cap").string() +
                   " --frames 2").exit_code,
            0);
  fs::path depth;
  for (const auto& e : fs::directory_iterator(dir / "cap" / "depth")) depth = e.path();
  test::writeText(depth.string(), "not a png");
  const CommandResult run = tactex("track " + (dir / "cap").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  EXPECT_NE(run.output.find(depth.filename().string()), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace tactex
