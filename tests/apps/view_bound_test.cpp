// `tactex view-bound` on the embedded default scene: the completeness its static camera allows each
// movable object from one view, a full turn, moves across the view and both, against the shapes'
// geometry; bad input.

#include "run_tactex.hpp"

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

namespace fs = std::filesystem;

namespace tactex {
namespace {

TEST(ViewBound, AFullTurnShowsABoxWholeButMovesShowACylinderLittleMoreThanOneView) {
  const fs::path dir = test::scratchFolder("view_bound");
  const CommandResult run = tactex("view-bound --out " + (dir / "out").string() + " --frames 1 --step-deg 30 --shift 0.3");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::cout << run.output;
  std::ifstream in(dir / "out" / "view_bound.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  std::map<std::string, nlohmann::json> by_id;
  for (const auto& o : j["objects"]) by_id[o["id"].get<std::string>()] = o["completeness"];
  ASSERT_EQ(by_id.size(), 4u) << "the movable objects; the stone is fixed";
  for (const auto& [id, c] : by_id) {
    // More views never cover less: the point sets are nested.
    const double one = c["one_view"], turned = c["turned"], moved = c["moved"], both = c["turned_and_moved"];
    EXPECT_LE(one, turned) << id;
    EXPECT_LE(one, moved) << id;
    EXPECT_LE(turned, both) << id;
    EXPECT_LE(moved, both) << id;
  }
  // A box shows at most three faces to one camera; turned a full circle, all five off the table.
  for (const char* box : {"book", "cereal"}) {
    EXPECT_LT(by_id[box]["one_view"].get<double>(), 0.8) << box;
    EXPECT_GE(by_id[box]["turned"].get<double>(), 0.97) << box;
  }
  // The can (r 3.3 cm, h 12 cm): one view sees under half its side plus its top, at most 0.56 of the
  // surface off the table; moved across the image's 58 deg of horizontal view it can show at most
  // (180 + 58) / 360 of the side: (0.66 x 249 + 34) / 283 = 0.70 (explore.md).
  EXPECT_LE(by_id["can"]["one_view"].get<double>(), 0.56);
  EXPECT_LE(by_id["can"]["moved"].get<double>(), 0.70);
  EXPECT_GT(by_id["can"]["moved"].get<double>(), by_id["can"]["one_view"].get<double>() + 0.03);
  // The mug turned a full circle shows its outside, handle and most of its inside: the 85 %.
  EXPECT_GE(by_id["mug"]["turned"].get<double>(), 0.85);
}

TEST(ViewBound, BadInputIsAnErrorWithNothingWritten) {
  const fs::path dir = test::scratchFolder("view_bound_bad");
  for (const std::string args : {" --step-deg 0", " --frames 0", " --shift -0.1"}) {
    const CommandResult run = tactex("view-bound --out " + (dir / "out").string() + args);
    EXPECT_EQ(run.exit_code, 2) << args << ": " << run.output;
    EXPECT_NE(run.output.find("view-bound"), std::string::npos) << run.output;
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
}

}  // namespace
}  // namespace tactex
