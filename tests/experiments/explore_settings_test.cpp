// The exploration configuration: the default file, strict reading, the JSON written back.

#include <tactex/experiments/explore_settings.hpp>
#include <tactex/models/error.hpp>

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <string>

namespace tactex::experiments {
namespace {

std::string errorOf(const std::string& yaml) {
  return test::inputError([&] { parseExploreSettings(yaml, "cfg.yaml"); });
}

TEST(ExploreSettings, TheDefaultFileHoldsExactlyTheBuiltInDefaults) {
  const ExploreSettings from_file = loadExploreSettings(test::sourcePath("configs/explore/default.yaml"));
  EXPECT_EQ(exploreSettingsJson(from_file), exploreSettingsJson(ExploreSettings{}));
}

TEST(ExploreSettings, KeysLeftOutKeepTheirDefaultsAndGivenOnesAreRead) {
  const ExploreSettings s = parseExploreSettings(
      "seed: 7\nplanner: {xi1: 0.75, kind: nlopt, push: {support: area}}\n"
      "tracking: {icp: {planar: all, fine_distances: [0.01, 0.005]}}\nexplore: {max_pushes: 9}\n",
      "cfg.yaml");
  EXPECT_EQ(s.seed, 7u);
  EXPECT_DOUBLE_EQ(s.planning.planner.xi1, 0.75);
  EXPECT_EQ(s.planning.planner.kind, "nlopt");
  EXPECT_EQ(s.planning.push.support, planning::PushGeometrySettings::Support::kArea);
  EXPECT_EQ(s.tracking.tracking.planar, perception::TrackingSettings::Planar::kAll);
  EXPECT_EQ(s.tracking.tracking.fine_distances, (std::vector<double>{0.01, 0.005}));
  EXPECT_EQ(s.explore.max_pushes, 9);
  const ExploreSettings defaults;
  EXPECT_DOUBLE_EQ(s.planning.planner.xi2, defaults.planning.planner.xi2);
  EXPECT_EQ(s.explore.frames, defaults.explore.frames);
  // The seed fans out to the plane's RANSAC.
  EXPECT_EQ(s.trackerSettings().plane.seed, 7u);
}

TEST(ExploreSettings, TheJsonWrittenBackReadsAsTheSameSettings) {
  ExploreSettings s;
  s.seed = 3;
  s.planning.planner.theta_star_deg = 45.0;
  s.tracking.change_sets.use_color = true;
  s.perception.initial_push.without_face = perception::InitialPushSettings::WithoutFace::kNone;
  const std::string json = exploreSettingsJson(s);  // JSON is YAML
  EXPECT_EQ(exploreSettingsJson(parseExploreSettings(json, "round-trip")), json);
}

TEST(ExploreSettings, BadDocumentsGiveOneLineErrorsNamingFileLineAndKey) {
  EXPECT_EQ(errorOf("planner:\n  xi1: 0.7\n  bogus: 3\n").rfind("cfg.yaml:3: planner.bogus: unknown key", 0), 0u)
      << errorOf("planner:\n  xi1: 0.7\n  bogus: 3\n");
  EXPECT_NE(errorOf("plannr: {}\n").find("cfg.yaml:1: plannr: unknown key"), std::string::npos);
  EXPECT_NE(errorOf("planner: {xi1: \"0.5\"}\n").find("planner.xi1: expected a finite number"), std::string::npos);
  EXPECT_NE(errorOf("planner: {xi1: .nan}\n").find("planner.xi1: expected a finite number"), std::string::npos);
  EXPECT_NE(errorOf("explore: {frames: 2.5}\n").find("explore.frames: expected an integer"), std::string::npos);
  EXPECT_NE(errorOf("tracking: {icp: {planar: sideways}}\n").find("tracking.icp.planar: unknown value 'sideways'"),
            std::string::npos);
  EXPECT_NE(errorOf("filter: 3\n").find("filter: expected a map"), std::string::npos);
  EXPECT_NE(errorOf("explore: {frames: 2, frames: 3}\n").find("repeated key"), std::string::npos);
  EXPECT_NE(errorOf("planner: [1,\n").find("cfg.yaml:2: malformed YAML"), std::string::npos);
  EXPECT_NE(errorOf("explore: {frames: 0}\n").find("cfg.yaml: explore.frames must be >= 1"), std::string::npos);
  EXPECT_NE(errorOf("refine: {prior_sigma: 0}\n").find("refine.prior_sigma must be positive"), std::string::npos)
      << errorOf("refine: {prior_sigma: 0}\n");
  EXPECT_NE(errorOf("refine: {solver: {loss: squared}}\n").find("refine.solver.loss: unknown value 'squared'"), std::string::npos);
  for (const std::string& e : {errorOf("planner:\n  bogus: 3\n"), errorOf("planner: [1,\n")})
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_NE(test::inputError([] { loadExploreSettings("/nonexistent/explore.yaml"); }).find("/nonexistent/explore.yaml"),
            std::string::npos);
}

}  // namespace
}  // namespace tactex::experiments
