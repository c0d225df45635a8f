// The turn response (planning/turn_response.hpp): the arc's gain learned from earlier turns.

#include <tactex/planning/turn_response.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tactex::planning {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(TurnResponse, BeforeMinSamplesTurnsOrDisabledTheArcIsTheTurnWanted) {
  TurnResponseSettings s;  // min_samples 1
  TurnResponse one;
  EXPECT_EQ(one.gain(s), 1.0);
  EXPECT_TRUE(one.add(30.0 * kDeg, 60.0 * kDeg, s));
  EXPECT_NEAR(one.gain(s), 2.0, 1e-12);
  s.enabled = false;
  EXPECT_EQ(one.gain(s), 1.0);
  s = {};
  s.min_samples = 2;
  TurnResponse r;
  EXPECT_TRUE(r.add(30.0 * kDeg, 60.0 * kDeg, s));
  EXPECT_EQ(r.gain(s), 1.0);
  EXPECT_TRUE(r.add(20.0 * kDeg, 42.0 * kDeg, s));
  EXPECT_NEAR(r.gain(s), 2.05, 1e-12);
}

TEST(TurnResponse, TheGainIsTheMedianRatioOfTheTurnsKept) {
  const TurnResponseSettings s;
  TurnResponse r;
  EXPECT_TRUE(r.add(30.0 * kDeg, 58.7 * kDeg, s));
  EXPECT_TRUE(r.add(-22.6 * kDeg, -44.4 * kDeg, s));  // the other way: the same kind of ratio
  EXPECT_TRUE(r.add(9.4 * kDeg, 21.1 * kDeg, s));
  EXPECT_NEAR(r.gain(s), 44.4 / 22.6, 1e-9);  // the middle of 1.957, 1.965 and 2.245
  EXPECT_TRUE(r.add(18.6 * kDeg, 38.7 * kDeg, s));  // even count: the mean of the middle two
  EXPECT_NEAR(r.gain(s), 0.5 * (44.4 / 22.6 + 38.7 / 18.6), 1e-9);
  EXPECT_EQ(r.samples(), 4u);
}

TEST(TurnResponse, ShortArcsAndImplausibleTurnsAreNotKept) {
  const TurnResponseSettings s;  // gains within [0.5, 2.5], arcs from 3 deg
  TurnResponse r;
  EXPECT_FALSE(r.add(2.0 * kDeg, 4.0 * kDeg, s));      // under min_arc_deg
  EXPECT_FALSE(r.add(30.0 * kDeg, 12.6 * kDeg, s));    // a mug whose track missed most of its turn
  EXPECT_FALSE(r.add(30.0 * kDeg, -150.0 * kDeg, s));  // a flipped track
  EXPECT_FALSE(r.add(10.0 * kDeg, 30.0 * kDeg, s));    // three times the arc
  EXPECT_FALSE(r.add(std::nan(""), 1.0, s));
  EXPECT_EQ(r.samples(), 0u);
  EXPECT_TRUE(r.add(30.0 * kDeg, 15.0 * kDeg, s));     // the bounds themselves are kept
  EXPECT_TRUE(r.add(10.0 * kDeg, 25.0 * kDeg, s));
  EXPECT_NEAR(r.gain(s), 1.5, 1e-12);
}

TEST(TurnResponse, AnObjectThatTurnsTwiceItsArcsIsTurnedAsPlannedAfterItsFirstTurn) {
  // A stand-in for the potted meat can: it turns 2.1 times the arc, with 1 deg of tracking noise.
  const TurnResponseSettings s;
  TurnResponse r;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0 * kDeg);
  const double wanted = 30.0 * kDeg;
  for (int k = 0; k < 8; ++k) {
    const double arc = wanted / r.gain(s);
    const double turned = 2.1 * arc + noise(rng);
    if (k == 0) EXPECT_NEAR(turned, 63.0 * kDeg, 3.0 * kDeg);
    else EXPECT_NEAR(turned, wanted, 2.5 * kDeg) << "push " << k;
    r.add(arc, turned, s);
  }
}

TEST(TurnResponseSettings, ValidateNamesWhatIsWrong) {
  EXPECT_EQ(TurnResponseSettings{}.validate(), "");
  TurnResponseSettings s;
  s.min_gain = 0.0;
  EXPECT_NE(s.validate().find("min_gain"), std::string::npos);
  s = {};
  s.max_gain = 0.4;
  EXPECT_NE(s.validate().find("max_gain"), std::string::npos);
  s = {};
  s.min_arc_deg = -1.0;
  EXPECT_NE(s.validate().find("min_arc_deg"), std::string::npos);
  s = {};
  s.min_samples = 0;
  EXPECT_NE(s.validate().find("min_samples"), std::string::npos);
}

}  // namespace
}  // namespace tactex::planning
