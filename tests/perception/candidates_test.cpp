// Object candidates on the simulated Kinect: every object of the default scene is one candidate,
// an empty table has none, and an object out of the robot's reach is listed but not reachable.

#include <tactex/perception/scene_perception.hpp>
#include <tactex/sim/rgbd_sensor.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <map>

namespace tactex::perception {
namespace {

struct Perceived {
  RgbdFrame frame;  // the first frame (its ground-truth mask scores the candidates)
  PlaneFitResult plane;
  CandidateResult candidates;
};

/// Filter over 5 frames, plane, candidates, reachability: the pipeline on one simulated state.
Perceived perceive(const Scene& scene, std::uint64_t seed) {
  sim::RgbdSensorSettings settings;
  settings.seed = seed;
  sim::RgbdSensor sensor(scene, settings);
  std::vector<RgbdFrame> frames;
  std::vector<const RgbdFrame*> pointers;
  for (int k = 0; k < 5; ++k) frames.push_back(sensor.render(k));
  for (const RgbdFrame& f : frames) pointers.push_back(&f);
  ScenePerception seen = perceiveScene(pointers, scene.camera, {}, scene.camera.T_world_camera, &scene.robot);
  Perceived p;
  p.frame = frames[0];
  p.plane = seen.plane;
  p.candidates = seen.candidates;
  return p;
}

/// For each candidate, the mask value most of its pixels carry.
std::vector<std::uint16_t> majorityObjects(const Perceived& p) {
  std::vector<std::uint16_t> out;
  for (const Candidate& c : p.candidates.candidates) {
    std::map<std::uint16_t, size_t> votes;
    for (size_t i : c.pixels) ++votes[p.frame.instance.data[i]];
    out.push_back(std::max_element(votes.begin(), votes.end(), [](auto& a, auto& b) { return a.second < b.second; })->first);
  }
  return out;
}

TEST(Candidates, EveryObjectOfTheDefaultSceneIsOneCandidate) {
  const Scene scene = test::defaultScene();
  for (std::uint64_t seed : {1, 2, 3}) {
    const Perceived p = perceive(scene, seed);
    ASSERT_EQ(p.plane.status, PlaneFitStatus::kOk);
    const auto objects = majorityObjects(p);
    std::map<std::uint16_t, int> per_object;
    for (std::uint16_t m : objects) ++per_object[m];
    EXPECT_EQ(p.candidates.candidates.size(), scene.objects.size()) << "seed " << seed;
    for (const SceneObject& o : scene.objects) EXPECT_EQ(per_object[o.mask_value], 1) << o.id << ", seed " << seed;
    EXPECT_EQ(per_object[0], 0) << "a candidate made of table or background";
    for (const Candidate& c : p.candidates.candidates) {
      EXPECT_TRUE(c.reachable) << c.id;
      EXPECT_GE(c.footprint.size(), 3u) << c.id;
    }
  }
}

TEST(Candidates, AnEmptyTableHasNone) {
  const Perceived p = perceive(test::emptyTableScene(), 4);
  ASSERT_EQ(p.plane.status, PlaneFitStatus::kOk);
  EXPECT_EQ(p.candidates.status, CandidateStatus::kNoCandidates);
  EXPECT_TRUE(p.candidates.candidates.empty());
}

TEST(Candidates, AnObjectOutOfReachIsListedButNotReachable) {
  // 0.96 m from the robot base at (0, -0.55); reach_max is 0.85 m.
  const Perceived p = perceive(test::singleBoxScene({0.08, 0.08, 0.1}, 0.45, 0.30), 5);
  ASSERT_EQ(p.candidates.candidates.size(), 1u);
  EXPECT_FALSE(p.candidates.candidates[0].reachable);
  // Its centroid (camera frame) is on the box: 5 cm above the table at (0.45, 0.30) within 2 cm.
  const Vec3 c = test::singleBoxScene({0.08, 0.08, 0.1}, 0.45, 0.30).camera.T_world_camera * p.candidates.candidates[0].centroid;
  EXPECT_NEAR(c.x(), 0.45, 0.03);
  EXPECT_NEAR(c.y(), 0.30, 0.03);
  EXPECT_NEAR(p.candidates.candidates[0].height, 0.10, 0.01);
}

}  // namespace
}  // namespace tactex::perception
