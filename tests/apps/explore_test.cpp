// `tactex explore` end to end on tiny simulated scenes: the summary's numbers against bounds, a
// fixed object, a candidate out of reach, bad configurations, and a replay of the run's capture
// through the sensor interface giving the same models.

#include "run_tactex.hpp"

#include <tactex/models/statistics.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;

namespace tactex {
namespace {

const char* kHeader = R"(format: tactex-scene/1
table: {size: [1.2, 0.8]}
camera: {width: 640, height: 480, fx: 570.3, fy: 570.3, cx: 319.5, cy: 239.5,
         position: [0.0, -0.9, 0.9], look_at: [0.0, 0.0, 0.0]}
robot: {base: [0.0, -0.55], reach_min: 0.25, reach_max: 0.85}
objects:
)";

/// Runs explore on `objects` (the scene's YAML list) in a scratch folder; returns the summary (the
/// run's folder in `run_dir` when given).
json explore(const std::string& name, const std::string& objects, const std::string& extra = "", fs::path* run_dir = nullptr) {
  const fs::path dir = test::scratchFolder("explore_" + name);
  if (run_dir) *run_dir = dir / "run";
  const fs::path scene = dir / "scene.yaml";
  test::writeText(scene.string(), std::string(kHeader) + objects);
  const CommandResult run = tactex("explore --scene " + scene.string() + " --out " + (dir / "run").string() + " " + extra);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(dir / "run" / "summary.json");
  if (!in) return json();
  return json::parse(in);
}

const json* objectOf(const json& summary, const std::string& true_id) {
  for (const json& o : summary["objects"])
    if (o.value("true_id", "") == true_id) return &o;
  return nullptr;
}

TEST(Explore, ATinySceneIsExploredEndToEnd) {
  const fs::path one_box = test::sourcePath("tests/fixtures/scenes/good/one_box.yaml");
  const fs::path out = fs::path(test::scratchFolder("explore_one_box")) / "run";
  const CommandResult run = tactex("explore --scene " + one_box.string() + " --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* f : {"summary.json", "trace.jsonl", "report.html", "capture/capture.yaml", "overlays/segmentation_state000.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream in(out / "summary.json");
  const json s = json::parse(in);
  EXPECT_EQ(s["status"], "ok");
  EXPECT_LT(s["table_plane"]["angle_error_deg"].get<double>(), 1.0);
  ASSERT_EQ(s["objects"].size(), 1u) << s["objects"].dump();
  const json& box = s["objects"][0];
  EXPECT_EQ(box["true_id"], "box");
  EXPECT_TRUE(box["movable"].get<bool>());
  EXPECT_GE(box["pushes"].get<int>(), 3);
  EXPECT_TRUE(fs::exists(out / "models" / (box["id"].get<std::string>() + ".ply")));
  // Bounds with margin over what the run gives (notebooks_docs/explore.md has the measured numbers).
  EXPECT_GE(box["segmentation"]["recall"].get<double>(), 0.8);
  EXPECT_LE(box["segmentation"]["false_positive_rate"].get<double>(), 0.1);
  EXPECT_LE(box["model"]["chamfer_mean_m"].get<double>(), 0.003);
  EXPECT_GE(box["model"]["completeness"].get<double>(), 0.4);
  // The oracle model (every depth pixel on the true mask, true poses) reaches about what the
  // explored model does on a box (0.90 and 0.90 measured).
  ASSERT_TRUE(box["model"]["completeness_oracle"].is_number()) << box["model"].dump();
  EXPECT_NEAR(box["model"]["completeness_oracle"].get<double>(), box["model"]["completeness"].get<double>(), 0.1);
  ASSERT_TRUE(s["push_error"]["translate_median_m"].is_number());
  EXPECT_LE(s["push_error"]["translate_median_m"].get<double>(), 0.02);
  EXPECT_LE(s["tracking_error"]["median_trans_m"].get<double>(), 0.005);
  // refine.enabled (the default): the box's poses refined when it was done, better than tracked.
  EXPECT_EQ(box["refinement"]["status"], "ok");
  EXPECT_GT(s["time_split_s"]["refinement"].get<double>(), 0.0);
  const json& pose = box["pose_error"];
  ASSERT_TRUE(pose["refined"].is_object()) << pose.dump();
  EXPECT_LT(pose["refined"]["rot_deg"].get<double>(), pose["sequential"]["rot_deg"].get<double>());
  EXPECT_LT(pose["refined"]["trans_m"].get<double>(), 0.003);
  // One trace record per step, in the summary's order.
  std::ifstream trace(out / "trace.jsonl");
  size_t lines = 0;
  for (std::string line; std::getline(trace, line); ++lines) EXPECT_TRUE(json::parse(line).contains("kind"));
  EXPECT_EQ(lines, box["steps"].size());
  // The report is one page with its pictures inside.
  const std::string report = test::readText((out / "report.html").string());
  EXPECT_NE(report.find("data:image/png;base64,"), std::string::npos);
  EXPECT_NE(report.find(box["id"].get<std::string>() + " = box"), std::string::npos);
  EXPECT_EQ(report.find("src=\"http"), std::string::npos);
}

TEST(Explore, AFixedObjectIsReportedNotMovable) {
  const json s = explore("fixed", R"(
  - {id: anvil, shape: {type: box, size: [0.1, 0.08, 0.06]}, pose: {x: 0.0, y: 0.05}, mass: 1.0, static: true}
)", "--no-pictures");
  const json* anvil = objectOf(s, "anvil");
  ASSERT_NE(anvil, nullptr) << s.dump();
  EXPECT_FALSE((*anvil)["movable"].get<bool>());
  EXPECT_EQ((*anvil)["stop_reason"], "not_movable");
}

TEST(Explore, ACandidateOutOfReachIsListedAndNotPushed) {
  const json s = explore("far", R"(
  - {id: far, shape: {type: box, size: [0.08, 0.08, 0.06]}, pose: {x: 0.45, y: 0.33}, mass: 0.3}
)", "--no-pictures");
  EXPECT_EQ(s["unreachable_candidates"].size(), 1u) << s.dump();
  EXPECT_TRUE(s["objects"].empty()) << s["objects"].dump();
  EXPECT_EQ(s["unmatched_true_objects"], json::array({"far"}));
}

// One candidate, two objects: the boxes touch, the first push moves both (one model), a later push
// moves one of them and the part that stood still is split off and explored as an object of its own
// (tracking.split_parts, off by default: notebooks_docs/explore.md). Seeds 0-3 separate them on
// this scene; the test runs seed 0.
TEST(Explore, TwoTouchingBoxesBecomeTwoObjects) {
  const fs::path config = fs::path(test::scratchFolder("explore_touching_config")) / "split.yaml";
  test::writeText(config.string(), "tracking:\n  split_parts: true\n");
  const json s = explore("touching", R"(
  - {id: left, shape: {type: box, size: [0.08, 0.08, 0.07]}, pose: {x: -0.0346, y: 0.03, yaw_deg: 30}, mass: 0.3, color: [200, 60, 60]}
  - {id: right, shape: {type: box, size: [0.08, 0.08, 0.07]}, pose: {x: 0.0346, y: 0.07, yaw_deg: 30}, mass: 0.3, color: [60, 60, 200]}
)", "--no-pictures --seed 0 --config " + config.string());
  ASSERT_EQ(s.value("status", ""), "ok") << s.dump();
  bool split = false;
  for (const json& w : s["warnings"]) split = split || w.get<std::string>().find("showed two objects") != std::string::npos;
  EXPECT_TRUE(split) << s["warnings"].dump();
  for (const char* box : {"left", "right"}) {
    double best_recall = 0.0, its_false_positives = 1.0;
    for (const json& o : s["objects"])
      if (o.value("true_id", "") == box && o["segmentation"]["recall"].get<double>() > best_recall) {
        best_recall = o["segmentation"]["recall"].get<double>();
        its_false_positives = o["segmentation"]["false_positive_rate"].get<double>();
      }
    EXPECT_GE(best_recall, 0.8) << box << ": " << s["objects"].dump();
    EXPECT_LE(its_false_positives, 0.1) << box;
  }
  EXPECT_TRUE(s["unmatched_true_objects"].empty()) << s["unmatched_true_objects"].dump();
}

// A box whose faces are shorter than the fingers' span is turned by one finger, a point contact
// whose turn the quasi-static model predicts poorly. Each rotational push's arc is the planned turn
// over the gain learned from the object's earlier turns of that kind (planning/turn_response.hpp):
// the trace says which, and the gain must be what the earlier records give.
TEST(Explore, OneFingerTurnsAreScaledByTheTurnsTheObjectMadeBefore) {
  fs::path run;
  const json s = explore("one_finger", R"(
  - {id: small, shape: {type: box, size: [0.07, 0.05, 0.05]}, pose: {x: 0.02, y: 0.05, yaw_deg: 10}, mass: 0.2, color: [200, 160, 40]}
)", "--no-pictures --seed 1", &run);
  ASSERT_EQ(s.value("status", ""), "ok") << s.dump();
  const fs::path trace_path = run / "trace.jsonl";
  std::ifstream trace(trace_path);
  ASSERT_TRUE(trace) << trace_path;
  const double min_arc_deg = 3.0, min_gain = 0.5, max_gain = 2.5;  // planning::TurnResponseSettings' defaults
  std::map<int, std::vector<double>> kept;  // by finger count: perceived turn / arc
  int turns = 0, scaled = 0;
  for (std::string line; std::getline(trace, line);) {
    const json r = json::parse(line);
    if (r["kind"] != "rotate" || !r.contains("action")) continue;
    const json& turn = r["action"]["turn"];
    const int fingers = turn["fingers"].get<int>();
    const double arc = turn["arc_deg"].get<double>(), gain = turn["gain"].get<double>();
    const double expected = kept[fingers].empty() ? 1.0 : median(kept[fingers]);
    EXPECT_NEAR(gain, expected, 1e-9) << line;
    EXPECT_NEAR(r["planned"]["dtheta_deg"].get<double>(), gain * arc, 1e-6) << line;  // the turn planned
    ++turns, scaled += gain != 1.0;
    const bool moved_it = r.value("moved_model", "") == r["object"].get<std::string>() && r.contains("perceived");
    if (r["status"] == "ok" && moved_it && !r["action"].value("landed", false) && std::abs(arc) >= min_arc_deg) {
      const double ratio = r["perceived"]["dtheta_deg"].get<double>() / arc;
      if (ratio >= min_gain && ratio <= max_gain) kept[fingers].push_back(ratio);
    }
  }
  EXPECT_GE(turns, 3);
  EXPECT_GE(scaled, 1) << "no turn was planned with a learned gain";
  EXPECT_GE(kept[1].size(), 2u) << "one-finger turns expected on a 7 x 5 cm box";
  // The rotational push error median within the exploration issue's 5.5 deg. Measured on seeds
  // 0-5 (thirteenth session, one-finger turns coming down clear of the face): 1.45-5.07 deg with
  // the response (5.07 on this seed), 1.51-2.82 without: on this box, which turns 0.7-1.0 of its
  // arcs, the response does not help. Where it does: explore.md, "Turn response".
  ASSERT_TRUE(s["push_error"]["rotate_median_deg"].is_number()) << s["push_error"].dump();
  EXPECT_LE(s["push_error"]["rotate_median_deg"].get<double>(), 5.5);
}

// A box standing on end, 3 cm thick: pushed along its length it would pass between the fingers
// (5 cm apart), so one finger pushes it (planner.push.one_finger_when_narrow). Turned off, the same
// plans move it nothing and it ends stuck: the scene does test the case.
TEST(Explore, ABoxNarrowerThanTheFingersOpeningIsPushedWithOneFinger) {
  const std::string objects = R"(
  - {id: narrow, shape: {type: box, size: [0.08, 0.03, 0.09]}, pose: {x: 0.02, y: 0.05, yaw_deg: 60}, mass: 0.2, color: [200, 160, 40]}
)";
  // Per executed translation: planned and true displacement (m), and the finger count the trace gives.
  struct Translation {
    double planned = 0.0, moved = 0.0;
    int fingers = 0;
  };
  const auto translations = [](const fs::path& run) {
    std::vector<Translation> out;
    std::ifstream trace(run / "trace.jsonl");
    EXPECT_TRUE(trace) << run;
    for (std::string line; std::getline(trace, line);) {
      const json r = json::parse(line);
      if (r["kind"] != "translate" || !r.value("executed", false) || r["status"] != "ok") continue;
      const json &p = r["planned"], &t = r["true_motion"];
      out.push_back({std::hypot(p["dx_m"].get<double>(), p["dy_m"].get<double>()),
                     std::hypot(t["dx_m"].get<double>(), t["dy_m"].get<double>()), r["action"].value("fingers", 0)});
    }
    return out;
  };
  fs::path on_run, off_run;
  const json on = explore("narrow_on", objects, "--no-pictures --seed 1", &on_run);
  const fs::path off_config = fs::path(test::scratchFolder("explore_narrow_off_config")) / "off.yaml";
  test::writeText(off_config.string(), "planner:\n  push: {one_finger_when_narrow: false}\n");
  const json off = explore("narrow_off", objects, "--no-pictures --seed 1 --config " + off_config.string(), &off_run);
  ASSERT_EQ(on.value("status", ""), "ok") << on.dump();
  ASSERT_EQ(off.value("status", ""), "ok") << off.dump();

  int one_finger = 0;
  for (const Translation& t : translations(on_run)) {
    if (t.fingers != 1) continue;
    ++one_finger;
    EXPECT_GE(t.moved, 0.4 * t.planned) << "planned " << t.planned << " m, moved " << t.moved << " m";
  }
  EXPECT_GE(one_finger, 3);
  int missed = 0;
  for (const Translation& t : translations(off_run)) missed += t.moved < 0.002;
  EXPECT_GE(missed, 3) << "with the fingers straddling the push point, translations should pass the box by";
  // Measured (seed 1): translate median 4.3 mm and the whole budget with one finger; 18.0 mm and
  // `stuck` after 15 pushes without.
  const json* box_on = objectOf(on, "narrow");
  const json* box_off = objectOf(off, "narrow");
  ASSERT_TRUE(box_on && box_off);
  EXPECT_NE((*box_on)["stop_reason"], "stuck");
  EXPECT_EQ((*box_off)["stop_reason"], "stuck");
  EXPECT_LE(on["push_error"]["translate_median_m"].get<double>(), 0.008);
  EXPECT_GE(off["push_error"]["translate_median_m"].get<double>(), 0.012);
}

TEST(Explore, BadConfigurationsFailWithOneLineAndWriteNothing) {
  const fs::path dir = test::scratchFolder("explore_bad_config");
  test::writeText((dir / "bad.yaml").string(), "planner:\n  xi1: 0.5\n  xi3: 0.5\n");
  const CommandResult run = tactex("explore --config " + (dir / "bad.yaml").string() + " --out " + (dir / "run").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("bad.yaml:3: planner.xi3: unknown key"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir / "run"));
  const CommandResult missing = tactex("explore --config " + (dir / "none.yaml").string() + " --out " + (dir / "run").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("none.yaml"), std::string::npos) << missing.output;
  EXPECT_FALSE(fs::exists(dir / "run"));
}

TEST(Explore, AReplayedCaptureGivesTheSameModelsAsTheLiveRun) {
  const fs::path one_box = test::sourcePath("tests/fixtures/scenes/good/one_box.yaml");
  const fs::path dir = test::scratchFolder("explore_replay");
  const CommandResult live = tactex("explore --scene " + one_box.string() + " --out " + (dir / "live").string() + " --seed 4 --no-pictures");
  ASSERT_EQ(live.exit_code, 0) << live.output;
  const CommandResult replay = tactex("explore --scene " + one_box.string() + " --replay " + (dir / "live" / "capture").string() +
                                      " --out " + (dir / "replay").string() + " --seed 4 --no-pictures");
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  size_t compared = 0;
  for (const auto& entry : fs::directory_iterator(dir / "live" / "models")) {
    const fs::path other = dir / "replay" / "models" / entry.path().filename();
    ASSERT_TRUE(fs::exists(other)) << other;
    EXPECT_EQ(test::readText(entry.path().string()), test::readText(other.string())) << entry.path().filename();
    ++compared;
  }
  EXPECT_GE(compared, 1u);
  // Another planner plans other pushes: the replay refuses to invent their outcome, and the run fails.
  const CommandResult other = tactex("explore --scene " + one_box.string() + " --replay " + (dir / "live" / "capture").string() +
                                     " --out " + (dir / "other").string() + " --seed 4 --planner nlopt --no-pictures");
  EXPECT_EQ(other.exit_code, 2) << other.output;
  EXPECT_NE(other.output.find("differs from the recorded one"), std::string::npos) << other.output;
  EXPECT_FALSE(fs::exists(dir / "other"));
}

}  // namespace
}  // namespace tactex
