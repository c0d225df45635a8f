// The turn search at a weak link (refinement issue): two partial views of a mug, the second placed
// in the model frame with a turn about the vertical the relocalization got wrong (as on the tabletop:
// 65-70 deg). The search finds the turn back; a link that is right, and a body of revolution whose
// every turn fits alike, are left alone.

#include <tactex/perception/turn_search.hpp>
#include <tactex/models/mesh.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <random>

namespace tactex::perception {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct View {
  std::vector<Eigen::Vector3f> points, normals;
};

/// What a camera in direction `toward_camera_deg` (azimuth in the object's frame, 30 deg above the
/// horizon) sees of an object standing on z = 0 turned by `yaw_deg`, expressed back in the object's
/// frame: the surface samples facing it (no occlusion), with 1 mm of depth noise (seeded).
View seen(const test::OrientedSamples& surface, double yaw_deg, double toward_camera_deg, std::uint64_t seed) {
  const double a = (toward_camera_deg - yaw_deg) * kDeg, e = 30.0 * kDeg;
  const Eigen::Vector3f d(static_cast<float>(std::cos(a) * std::cos(e)), static_cast<float>(std::sin(a) * std::cos(e)),
                          static_cast<float>(std::sin(e)));
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.001f);
  View v;
  for (size_t i = 0; i < surface.points.size(); ++i) {
    if (surface.normals[i].dot(d) < 0.2f) continue;
    v.points.push_back(surface.points[i] + noise(rng) * d);
    v.normals.push_back(surface.normals[i]);
  }
  return v;
}

/// The view moved by a turn of `deg` about the vertical through (x, y): a wrong pose.
View turned(View v, double deg, double x = 0.0, double y = 0.0) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(deg * kDeg, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = Vec3(x, y, 0.0) - T.linear() * Vec3(x, y, 0.0);
  const Eigen::Isometry3f Tf = T.cast<float>();
  for (Eigen::Vector3f& p : v.points) p = Tf * p;
  for (Eigen::Vector3f& n : v.normals) n = Tf.linear() * n;
  return v;
}

const test::OrientedSamples& mug() {
  static const test::OrientedSamples samples = test::surfaceSamples(makeMug(0.04, 0.10, 0.005, true).mesh, 0.002, 3);
  return samples;
}

/// The error left after applying the correction to the wrongly placed view: the turn of
/// T_correction * T_wrong, which should be none.
double residualTurnDeg(const TurnSearchResult& r, double wrong_deg) {
  Isometry3 T_wrong = Isometry3::Identity();
  T_wrong.linear() = Eigen::AngleAxisd(wrong_deg * kDeg, Vec3::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d R = r.T_correction.linear() * T_wrong.linear();
  return std::atan2(R(1, 0), R(0, 0)) / kDeg;
}

TEST(TurnSearch, AMugTakenTheWrongWayRoundIsTurnedBack) {
  // The handle (along +x) is seen from both views: the camera 35 deg to its side, the mug then
  // turned by 40 deg. The second view is placed 70 deg or 150 deg off.
  const View a = seen(mug(), 0.0, 35.0, 1), b = seen(mug(), 40.0, 35.0, 2);
  for (const double wrong : {-70.0, 150.0}) {
    const View b_wrong = turned(b, wrong);
    const TurnSearchResult r = searchTurn(a.points, a.normals, b_wrong.points, b_wrong.normals, Vec3::UnitZ());
    std::cout << "[ measured ] mug placed " << wrong << " deg off: corrected " << r.corrected << " by " << r.turn_deg
              << " deg, clashes " << r.clashes_before << " -> " << r.clashes_after << ", agreement " << r.agreement_before << " -> "
              << r.agreement_after << " (" << r.hypotheses << " turns)\n";
    ASSERT_TRUE(r.corrected) << wrong;
    EXPECT_NEAR(residualTurnDeg(r, wrong), 0.0, 3.0) << wrong;
    EXPECT_NEAR(r.turn_deg, -wrong, 3.0);
    EXPECT_LE(r.clashes_after, r.clashes_before / 2.0);
  }
}

TEST(TurnSearch, AWrongTurnThatMakesThePatchesCoincideIsNotCorrected) {
  // A limit of min_agreement_ratio: placed 65 deg off, the second view's patch lies over the first's
  // (their cameras were 40 deg apart), so many points agree already and the right turn adds only a
  // quarter more (1.25 against 1.5 required). The handle clashes are found, the correction is not made.
  const View a = seen(mug(), 0.0, 35.0, 1), b = turned(seen(mug(), 40.0, 35.0, 2), 65.0);
  const TurnSearchResult r = searchTurn(a.points, a.normals, b.points, b.normals, Vec3::UnitZ());
  EXPECT_GT(r.clashes_before, 0.01);
  EXPECT_FALSE(r.corrected);
  TurnSearchSettings looser;
  looser.min_agreement_ratio = 1.2;
  const TurnSearchResult s = searchTurn(a.points, a.normals, b.points, b.normals, Vec3::UnitZ(), looser);
  ASSERT_TRUE(s.corrected);
  EXPECT_NEAR(s.turn_deg, -65.0, 3.0);
}

TEST(TurnSearch, ALinkThatIsRightStays) {
  const View a = seen(mug(), 0.0, 35.0, 1), b = seen(mug(), 40.0, 35.0, 2);
  const TurnSearchResult r = searchTurn(a.points, a.normals, b.points, b.normals, Vec3::UnitZ());
  EXPECT_FALSE(r.corrected) << r.turn_deg;
  EXPECT_TRUE(r.T_correction.isApprox(Isometry3::Identity()));
  EXPECT_LT(r.clashes_before, 0.01);
  EXPECT_EQ(r.clashes_after, r.clashes_before);
  // Also turned 3 deg about an axis 1 cm off the mug's: within a step, the registration takes it back.
  const View shifted = turned(b, 3.0, 0.01, 0.0);
  const TurnSearchResult s = searchTurn(a.points, a.normals, shifted.points, shifted.normals, Vec3::UnitZ());
  EXPECT_FALSE(s.corrected) << s.turn_deg;
}

TEST(TurnSearch, ABodyOfRevolutionIsLeftAsItIs) {
  // A mug without its handle fits at every turn: no turn explains more than the link as it is.
  const test::OrientedSamples cup = test::surfaceSamples(makeMug(0.04, 0.10, 0.005, false).mesh, 0.002, 3);
  const View a = seen(cup, 0.0, 35.0, 1), b = turned(seen(cup, 40.0, 35.0, 2), 65.0);
  const TurnSearchResult r = searchTurn(a.points, a.normals, b.points, b.normals, Vec3::UnitZ());
  EXPECT_FALSE(r.corrected) << r.turn_deg << " deg, " << r.clashes_before << " -> " << r.clashes_after;
}

TEST(TurnSearch, TooFewPointsAreNotSearchedAndMisuseThrows) {
  const View a = seen(mug(), 0.0, 35.0, 1);
  const std::vector<Eigen::Vector3f> few(a.points.begin(), a.points.begin() + 20), few_normals(a.normals.begin(), a.normals.begin() + 20);
  const TurnSearchResult r = searchTurn(a.points, a.normals, few, few_normals, Vec3::UnitZ());
  EXPECT_FALSE(r.corrected);
  EXPECT_EQ(r.hypotheses, 0);
  EXPECT_THROW(searchTurn(a.points, {}, a.points, a.normals, Vec3::UnitZ()), std::invalid_argument);
  EXPECT_THROW(searchTurn(a.points, a.normals, a.points, a.normals, Vec3::Zero()), std::invalid_argument);
  TurnSearchSettings bad;
  bad.step_deg = 0.0;
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_THROW(searchTurn(a.points, a.normals, a.points, a.normals, Vec3::UnitZ(), bad), std::invalid_argument);
  bad = {};
  bad.reach = bad.gate;
  EXPECT_FALSE(bad.validate().empty());
}

}  // namespace
}  // namespace tactex::perception
