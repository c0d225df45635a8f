// The `tactex` command as a user meets it: help, rendering, and bad input (one-line error naming the
// file, non-zero exit, nothing half-written).

#include "run_tactex.hpp"

#include <tactex/models/capture.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace tactex {
namespace {

std::string readFile(const fs::path& path) { return test::readText(path.string()); }

TEST(Cli, EverySubcommandHasHelp) {
  for (const char* sub : {"render", "simulate", "demo", "inspect", "eval-perception", "track", "eval-tracking"}) {
    const CommandResult run = tactex(std::string(sub) + " --help");
    EXPECT_EQ(run.exit_code, 0) << sub;
    EXPECT_NE(run.output.find("Usage:"), std::string::npos) << sub << ": " << run.output;
  }
  EXPECT_NE(tactex("").exit_code, 0);  // a subcommand is required
}

TEST(Cli, RenderWritesACaptureWithPreviewsAndIsDeterministic) {
  const fs::path dir = test::scratchFolder("render");
  const std::string scene = test::sourcePath("configs/scenes/tabletop.yaml");
  for (const char* name : {"a", "b"}) {
    const CommandResult run = tactex("render --scene " + scene + " --out " + (dir / name).string() + " --frames 3 --seed 9");
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  const Capture capture = readCapture((dir / "a").string());
  ASSERT_EQ(capture.frames.size(), 3u);
  EXPECT_EQ(capture.objects.size(), 5u);
  EXPECT_TRUE(capture.T_world_camera.has_value());
  for (const char* picture : {"color_state000.png", "depth_state000.png", "mask_state000.png", "overview_state000.png"})
    EXPECT_TRUE(fs::is_regular_file(dir / "a" / "preview" / picture)) << picture;
  // Same scene and seed: the same bytes.
  EXPECT_EQ(readFile(dir / "a" / capture.frames[2].depth), readFile(dir / "b" / capture.frames[2].depth));
  EXPECT_EQ(readFile(dir / "a" / "capture.yaml"), readFile(dir / "b" / "capture.yaml"));
  // Another seed: other depth.
  ASSERT_EQ(tactex("render --scene " + scene + " --out " + (dir / "c").string() + " --seed 10").exit_code, 0);
  EXPECT_NE(readFile(dir / "a" / capture.frames[0].depth), readFile(dir / "c" / capture.frames[0].depth));
}

TEST(Cli, SimulateExecutesTheScriptedPushesAndRecordsThem) {
  const fs::path dir = test::scratchFolder("simulate");
  const CommandResult run = tactex("simulate --scene " + test::sourcePath("configs/scenes/tabletop.yaml") +
                                   " --actions " + test::sourcePath("configs/actions/tabletop_demo.yaml") +
                                   " --out " + (dir / "cap").string() + " --frames 2 --seed 4");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const Capture capture = readCapture((dir / "cap").string());
  ASSERT_EQ(capture.stateCount(), 4);
  ASSERT_EQ(capture.frames.size(), 8u);
  ASSERT_EQ(capture.actions.size(), 3u);
  for (const CaptureAction& a : capture.actions) EXPECT_EQ(a.text.at("status"), "ok") << a.after_state;
  // The first push moves the can 8 cm along +x; the others leave it where it is.
  const auto& can = capture.ground_truth_poses.at("can");
  ASSERT_EQ(can.size(), 4u);
  EXPECT_NEAR(can[1][0] - can[0][0], 0.08, 0.02);
  EXPECT_NEAR(can[3][0], can[1][0], 0.002);
  EXPECT_TRUE(fs::is_regular_file(dir / "cap" / "preview" / "states.png"));
  EXPECT_TRUE(fs::is_regular_file(dir / "cap" / "preview" / "mask_state003.png"));
}

TEST(Cli, ActionsThatCannotRunAreRejectedBeforeAnythingRuns) {
  const fs::path dir = test::scratchFolder("bad_actions");
  std::ofstream(dir / "push.yaml") << "- {type: translate, contact: [0.0, 0.0], direction: [1, 0], distance: 0.1, "
                                      "target: no_such_object}\n";
  const fs::path out = dir / "out";
  const CommandResult run = tactex("simulate --scene " + test::sourcePath("configs/scenes/tabletop.yaml") +
                                   " --actions " + (dir / "push.yaml").string() + " --out " + out.string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  EXPECT_NE(run.output.find("push.yaml"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("no_such_object"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, EvalPerceptionPrintsOneRowPerObjectCount) {
  const CommandResult run = tactex("eval-perception --max-objects 2 --arrangements 2 --seed 3");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 4) << run.output;  // header + 3 rows
  EXPECT_NE(run.output.find("100 %"), std::string::npos) << run.output;
  EXPECT_NE(tactex("eval-perception --frames 1").exit_code, 0);
}

TEST(Cli, BadSceneIsOneLineNamingTheFileAndWritesNothing) {
  const fs::path dir = test::scratchFolder("bad");
  const fs::path scene = dir / "broken.yaml";
  std::ofstream(scene) << "objects:\n  - id: a\n    shape: {type: box, size: [0.1, 0.1]}\n    pose: {x: 0, y: 0}\n";
  const fs::path out = dir / "out";
  const CommandResult run = tactex("render --scene " + scene.string() + " --out " + out.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  EXPECT_NE(run.output.find("broken.yaml:3"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("objects[0].shape.size"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& entry : fs::directory_iterator(dir))  // no staging folder left behind
    EXPECT_EQ(entry.path().filename().string().find(".out"), std::string::npos) << entry.path();

  const CommandResult missing = tactex("render --scene " + (dir / "nope.yaml").string() + " --out " + out.string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("nope.yaml"), std::string::npos) << missing.output;
  const CommandResult frames = tactex("render --scene " + test::sourcePath("configs/scenes/tabletop.yaml") + " --out " +
                            out.string() + " --frames 0");
  EXPECT_NE(frames.exit_code, 0);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace tactex
