// Perception on real clouds from the PCL test set ($TACTEX_DATA_DIR/real/pcl): the support plane
// agrees with points picked by hand on the support, the objects standing on it are candidates,
// and the initial push lands on a side face.

#include <tactex/models/pcd_io.hpp>
#include <tactex/perception/initial_push.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <set>

namespace tactex::perception {
namespace {

struct Pixel {
  int u, v;
};

struct RealScene {
  OrganizedCloud cloud;
  PlaneFitResult plane;
  CandidateResult candidates;
  InitialPushResult push;
};

RealScene perceive(const std::string& file) {
  RealScene s;
  s.cloud = readPcd(file);
  s.plane = fitSupportPlane(s.cloud);
  if (s.plane.status != PlaneFitStatus::kOk) return s;
  s.candidates = findCandidates(s.cloud, s.plane.plane, {}, nullptr, &s.plane.inliers);
  // No robot pose is known for these clouds: every candidate counts as reachable.
  s.push = initialPush(s.cloud, s.plane.plane, s.candidates, Isometry3::Identity());
  return s;
}

/// Checks the plane against points picked by hand on the support (pixels, read off the image).
void expectSupportThrough(const RealScene& s, const std::vector<Pixel>& support, double tolerance) {
  ASSERT_EQ(s.plane.status, PlaneFitStatus::kOk);
  for (const Pixel& p : support) {
    const Eigen::Vector3f& x = s.cloud.at(p.u, p.v);
    ASSERT_TRUE(x.allFinite()) << p.u << "," << p.v;
    EXPECT_LT(std::abs(s.plane.plane.signedDistance(x.cast<double>())), tolerance) << "support pixel " << p.u << "," << p.v;
    EXPECT_EQ(s.candidates.labels[static_cast<size_t>(p.v) * s.cloud.width + p.u], -1) << "support pixel in a candidate";
  }
}

/// Each pixel (on a different object, picked by hand) lies in its own candidate.
void expectDistinctCandidates(const RealScene& s, const std::vector<Pixel>& objects) {
  std::set<int> seen;
  for (const Pixel& p : objects) {
    const int label = s.candidates.labels[static_cast<size_t>(p.v) * s.cloud.width + p.u];
    EXPECT_GE(label, 0) << "object pixel " << p.u << "," << p.v << " is in no candidate";
    EXPECT_TRUE(seen.insert(label).second) << "object pixel " << p.u << "," << p.v << " shares a candidate";
  }
}

void expectSidePush(const RealScene& s) {
  ASSERT_EQ(s.push.status, InitialPushStatus::kOk);
  EXPECT_LT(std::abs(s.push.face.normal.dot(s.plane.plane.normal)), std::cos(45.0 * M_PI / 180.0));
}

TEST(RealScenes, MugOnATableStereoCloud) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const RealScene s = perceive(data + "/real/pcl/table_scene_mug_stereo_textured.pcd");
  // The table: the table top around the mug (z 0.72-1.01 m); the mug's body at (360, 300).
  expectSupportThrough(s, {{200, 200}, {520, 200}, {200, 440}, {600, 440}, {600, 280}}, 0.01);
  expectDistinctCandidates(s, {{360, 330}});
  expectSidePush(s);
  std::cout << "[ measured ] mug scene: " << s.candidates.candidates.size() << " candidate(s), plane rms "
            << s.plane.rms * 1000 << " mm, push on " << s.push.candidate << "\n";
}

TEST(RealScenes, BottlesAndACartonOnACarpetKinectCloud) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const RealScene s = perceive(data + "/real/pcl/milk_cartoon_all_small_clorox.pcd");
  // The carpeted floor at 0.6-1.2 m; the detergent bottle, the milk carton and the bleach bottle.
  // (The fourth bottle, cut by the bottom border, has no depth: 7843 of its white cap's pixels are
  // NaN, closer than the Kinect measures, and the 702 with depth lie on the floor. No depth-based
  // candidate can find it; it is not checked here.)
  expectSupportThrough(s, {{40, 280}, {200, 360}, {520, 360}, {600, 200}, {360, 440}}, 0.015);
  expectDistinctCandidates(s, {{140, 230}, {280, 170}, {450, 180}});
  expectSidePush(s);
  std::cout << "[ measured ] milk scene: " << s.candidates.candidates.size() << " candidate(s), plane rms "
            << s.plane.rms * 1000 << " mm, push on " << s.push.candidate << "\n";
}

}  // namespace
}  // namespace tactex::perception
