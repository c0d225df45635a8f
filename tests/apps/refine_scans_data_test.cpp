// tactex refine-scans on the Stanford bunny (six real range scans, $TACTEX_DATA_DIR/real/bunny): no
// initial guess, bun.conf read only to score.

#include "run_tactex.hpp"

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <cstdio>

namespace fs = std::filesystem;

namespace tactex {
namespace {

TEST(RefineScans, TheStanfordBunnyRegistersWithinHalfADegreeAndAMillimetre) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const fs::path out = fs::path(test::scratchFolder("refine_scans")) / "bunny";
  const CommandResult run = tactex("refine-scans " + data + "/real/bunny --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::printf("%s", run.output.c_str());
  const nlohmann::json summary = nlohmann::json::parse(test::readText((out / "summary.json").string()));
  EXPECT_EQ(summary["status"], "ok");
  ASSERT_EQ(summary["scans"].size(), 6u);
  for (const auto& scan : summary["scans"]) {
    ASSERT_TRUE(scan["registered"].get<bool>()) << scan["file"];
    EXPECT_LT(scan["refined"]["rot_deg"].get<double>(), 0.5) << scan["file"];
    EXPECT_LT(scan["refined"]["trans_m"].get<double>(), 0.001) << scan["file"];
  }
  EXPECT_TRUE(fs::is_regular_file(out / "merged.ply"));
  // How well each pose set makes the scans agree over the overlap graph. Measured here: refined
  // 0.225 mm, sequential 0.235 mm, bun.conf's own poses 0.238 mm: the refinement fits the scans better
  // than the reference it is scored against (notebooks_docs/refinement.md).
  const auto& consistency = summary["consistency"];
  ASSERT_TRUE(consistency.is_object()) << "bun.conf scores every scan: the consistency is computed";
  const double refined = consistency["refined"]["rmse_m"], sequential = consistency["sequential"]["rmse_m"],
               reference = consistency["reference"]["rmse_m"];
  EXPECT_EQ(consistency["refined"]["pairs"].size(), 8u);
  EXPECT_LT(refined, sequential);
  EXPECT_LT(refined, reference);
  EXPECT_GT(refined, 0.0001);  // real scans: sensor noise remains
}

}  // namespace
}  // namespace tactex
