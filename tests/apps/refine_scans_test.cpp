// tactex refine-scans on unusable folders: one line naming the file and the problem, a non-zero
// exit, nothing written. (The bunny registration itself: refine_scans_data_test.cpp.)

#include "run_tactex.hpp"

#include <tactex/models/ply_io.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <filesystem>

namespace fs = std::filesystem;

namespace tactex {
namespace {

TEST(RefineScans, AMissingScanOrABrokenListIsOneLineAndWritesNothing) {
  const fs::path work = test::scratchFolder("refine_scans_bad");
  const fs::path folder = work / "scans";
  fs::create_directories(folder);
  writePointsPly((folder / "bun000.ply").string(), test::surfaceSamples(test::blockWithPost(), 0.003, 1).points);
  test::writeText((folder / "bun.conf").string(), "bmesh bun000.ply 0 0 0 0 0 0 1\nbmesh bun045.ply 0 0 0 0 0 0 1\n");
  CommandResult run = tactex("refine-scans " + folder.string() + " --out " + (work / "out").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("bun045.ply: listed in the scan list but missing"), std::string::npos) << run.output;
  test::writeText((folder / "bun.conf").string(), "bmesh bun000.ply 0 0 0 0 0 0\n");
  run = tactex("refine-scans " + folder.string() + " --out " + (work / "out").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("bun.conf:1: a bmesh line needs FILE tx ty tz qx qy qz qw"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(work / "out"));
}

TEST(RefineScans, AFolderWithoutScansIsAnError) {
  const fs::path work = test::scratchFolder("refine_scans_empty");
  const CommandResult run = tactex("refine-scans " + work.string() + " --out " + (work / "out").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("holds neither a bun.conf nor .ply scans"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(work / "out"));
}

}  // namespace
}  // namespace tactex
