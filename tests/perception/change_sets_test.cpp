// Change sets (thesis Sec. 3.1, Figs. 3.2-3.3) on small hand-made depth pairs: every rule, the
// depth-dependent tau of the noise model, the optional colour rule, and what never enters.

#include <tactex/perception/change_sets.hpp>
#include <tactex/perception/initial_push.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <random>

namespace tactex::perception {
namespace {

constexpr int kW = 8, kH = 6;

PinholeCamera smallCamera(int w = kW, int h = kH) {
  PinholeCamera camera;
  camera.K.width = w;
  camera.K.height = h;
  camera.K.fx = camera.K.fy = 10.0;
  camera.K.cx = 0.5 * (w - 1);
  camera.K.cy = 0.5 * (h - 1);
  return camera;
}

/// A view of constant depth `z` (all valid, grey) that a test then edits with set() and finish().
struct View {
  RgbdFrame frame;
  explicit View(float z, int w = kW, int h = kH) {
    frame.depth = Image<float>(w, h, z);
    frame.status = Image<DepthStatus>(w, h, DepthStatus::kValid);
    frame.color = Image<Rgb8>(w, h, Rgb8{100, 100, 100});
  }
  View& depth(size_t i, float z) {
    frame.depth.data[i] = z;
    return *this;
  }
  View& status(size_t i, DepthStatus s) {
    frame.status.data[i] = s;
    return *this;
  }
  View& color(size_t i, Rgb8 c) {
    frame.color.data[i] = c;
    return *this;
  }
  /// Pixel i measured in `count` of the five frames: missing often enough to be unreliable; with 0,
  /// unmeasured (nothing in range).
  View& measuredIn(size_t i, std::uint8_t count) {
    frame.status.data[i] = DepthStatus::kNoMeasurement;
    if (samples.empty()) samples = Image<std::uint8_t>(frame.width(), frame.height(), 5);
    samples.data[i] = count;
    return *this;
  }
  Image<std::uint8_t> samples;  // empty: unknown (as built by hand)
  Observation observation(int state = 0) const {
    Observation o;
    o.state = state;
    const PinholeCamera camera = smallCamera(frame.width(), frame.height());
    o.intrinsics = camera.K;
    o.frame = frame;
    o.cloud = toCameraCloud(frame, camera);
    o.normals = organizedNormals(o.cloud, 1);
    o.stddev = Image<float>(frame.width(), frame.height(), 0.0f);
    o.samples = samples;
    return o;
  }
};

using Pixels = std::vector<std::uint32_t>;

TEST(ChangeSets, EqualDepthsWithinTauAreNoChange) {
  const ChangeSetSettings settings;
  const float z = 1.0f;
  const float tau = static_cast<float>(settings.tau(z));
  View q(z);
  // Offsets up to 90 % of tau either way: still "equal" (thesis: p_z = q_z).
  for (size_t i = 0; i < static_cast<size_t>(kW * kH); ++i)
    q.depth(i, z + 0.9f * tau * (i % 3 == 0 ? 1.0f : i % 3 == 1 ? -1.0f : 0.0f));
  const ChangeSets c = computeChangeSets(View(z).observation(0), q.observation(1), settings);
  EXPECT_TRUE(c.minus.empty());
  EXPECT_TRUE(c.plus.empty());
  EXPECT_EQ(c.compared, static_cast<size_t>(kW * kH));
  EXPECT_EQ(c.equal, static_cast<size_t>(kW * kH));
  EXPECT_EQ(c.closer, 0u);
  EXPECT_EQ(c.farther, 0u);
}

TEST(ChangeSets, ACloserNewPointIsInCPlusAndTheOldOneInCMinusOnlyOnTheObjectMask) {
  // Thesis Fig. 3.2: the new depth is lower. q always enters C+; p only if it was the object.
  const Observation P = View(1.0f).observation(0);
  const Observation Q = View(1.0f).depth(10, 0.9f).depth(20, 0.95f).depth(33, 0.5f).observation(1);
  const ChangeSets none = computeChangeSets(P, Q);
  EXPECT_EQ(none.plus, (Pixels{10, 20, 33}));
  EXPECT_TRUE(none.minus.empty()) << "without an object mask, no old point of the closer rule is known to be the object";
  EXPECT_EQ(none.closer, 3u);
  EXPECT_EQ(none.farther, 0u);
  EXPECT_EQ(none.equal, static_cast<size_t>(kW * kH - 3));

  // The mask covers the changed pixel 20 and the unchanged pixel 5: only 20 enters C-.
  Image<std::uint8_t> mask(kW, kH, 0);
  mask.data[20] = 1;
  mask.data[5] = 1;
  const ChangeSets masked = computeChangeSets(P, Q, {}, &mask);
  EXPECT_EQ(masked.plus, (Pixels{10, 20, 33}));
  EXPECT_EQ(masked.minus, (Pixels{20}));
  // A mask with no 1 at a changed pixel adds nothing (the mask is 0/1 but any non-zero counts).
  Image<std::uint8_t> elsewhere(kW, kH, 0);
  elsewhere.data[0] = 255;
  EXPECT_TRUE(computeChangeSets(P, Q, {}, &elsewhere).minus.empty());
}

TEST(ChangeSets, AFartherNewPointPutsTheOldOneInCMinusAndTheNewOneNowhere) {
  // Thesis Fig. 3.3: the old point was closer: p enters C- (mask or not); q is left to ICP.
  const Observation P = View(1.0f).depth(7, 0.8f).depth(40, 0.6f).observation(0);
  const Observation Q = View(1.0f).observation(1);
  const ChangeSets c = computeChangeSets(P, Q);
  EXPECT_EQ(c.minus, (Pixels{7, 40}));
  EXPECT_TRUE(c.plus.empty());
  EXPECT_EQ(c.farther, 2u);
  EXPECT_EQ(c.closer, 0u);
  Image<std::uint8_t> mask(kW, kH, 0);  // an empty mask does not remove them
  EXPECT_EQ(computeChangeSets(P, Q, {}, &mask).minus, (Pixels{7, 40}));
}

TEST(ChangeSets, BothRulesTogetherGiveSortedDuplicateFreeSets) {
  // The scene tracker unites change sets with std::set_union: they must be ascending.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> depth(0.6f, 2.5f);
  View p(1.0f), q(1.0f);
  for (size_t i = 0; i < static_cast<size_t>(kW * kH); ++i) {
    p.depth(i, depth(rng));
    q.depth(i, depth(rng));
  }
  const Image<std::uint8_t> all(kW, kH, 1);
  ChangeSetSettings settings;
  settings.use_color = true;
  q.color(3, Rgb8{250, 0, 0});
  const ChangeSets c = computeChangeSets(p.observation(0), q.observation(1), settings, &all);
  EXPECT_TRUE(std::is_sorted(c.minus.begin(), c.minus.end()));
  EXPECT_TRUE(std::is_sorted(c.plus.begin(), c.plus.end()));
  EXPECT_EQ(std::adjacent_find(c.minus.begin(), c.minus.end()), c.minus.end());
  EXPECT_EQ(std::adjacent_find(c.plus.begin(), c.plus.end()), c.plus.end());
  EXPECT_EQ(c.compared, c.equal + c.closer + c.farther);
  EXPECT_EQ(c.compared, static_cast<size_t>(kW * kH));
  // With the mask everywhere, C- holds every changed pixel and C+ only the closer ones (+ colour).
  EXPECT_EQ(c.minus.size(), c.closer + c.farther + (settings.use_color ? c.color_changes : 0u));
  EXPECT_EQ(c.plus.size(), c.closer + c.color_changes);
}

TEST(ChangeSets, UnreliableAndInvalidPixelsNeverEnter) {
  const DepthStatus bad[] = {DepthStatus::kNoMeasurement, DepthStatus::kShadow, DepthStatus::kOutOfRange,
                             DepthStatus::kGrazing};
  ChangeSetSettings settings;
  settings.use_color = true;
  const Image<std::uint8_t> all(kW, kH, 1);
  for (const DepthStatus s : bad) {
    // Pixels 1-3 change a lot (closer, farther, colour) but one of the two views does not trust them;
    // the depth is left non-zero so that only the status can keep them out.
    View p(1.0f), q(1.0f);
    q.depth(1, 0.7f).depth(2, 1.4f).color(3, Rgb8{255, 0, 0});
    p.status(1, s);
    q.status(2, s);
    p.status(3, s).status(4, s);
    q.status(3, s).depth(4, 0.5f);
    const ChangeSets c = computeChangeSets(p.observation(0), q.observation(1), settings, &all);
    EXPECT_TRUE(c.minus.empty()) << static_cast<int>(s);
    EXPECT_TRUE(c.plus.empty()) << static_cast<int>(s);
    EXPECT_EQ(c.compared, static_cast<size_t>(kW * kH - 4)) << static_cast<int>(s);
    EXPECT_EQ(c.color_changes, 0u) << static_cast<int>(s);
    EXPECT_TRUE(closerPixels(q.observation(1), p.observation(0), settings).empty()) << static_cast<int>(s);
  }
}

TEST(ChangeSets, PixelsOneViewNeverMeasuredAreListedApartFromTheRules) {
  // Pixel 1: nothing in range in P, a surface in Q (appeared). Pixel 2: the reverse (vanished).
  // Pixel 3: missing in 3 of P's 5 frames (noisy, not unmeasured). Pixel 4: unmeasured in both.
  // Pixel 5: unmeasured in P, but without sample counts (a hand-built view): unknown, never listed.
  View p(1.0f), q(1.0f);
  p.measuredIn(1, 0).measuredIn(3, 2).measuredIn(4, 0);
  q.measuredIn(2, 0).measuredIn(4, 0);
  const Image<std::uint8_t> all(kW, kH, 1);
  const ChangeSets c = computeChangeSets(p.observation(0), q.observation(1), {}, &all);
  EXPECT_EQ(c.appeared, Pixels{1});
  EXPECT_EQ(c.vanished, Pixels{2});
  EXPECT_TRUE(c.plus.empty() && c.minus.empty()) << "the depth rules compare two depths only";
  EXPECT_EQ(c.compared, static_cast<size_t>(kW * kH - 4));
  View unknown(1.0f);
  unknown.status(5, DepthStatus::kNoMeasurement);
  const ChangeSets u = computeChangeSets(unknown.observation(0), View(1.0f).observation(1));
  EXPECT_TRUE(u.appeared.empty() && u.vanished.empty());
}

TEST(ChangeSets, TauFollowsTheNoiseModel) {
  const ChangeSetSettings s;
  // tau(z) = max(3 mm, 2 (0.0012 + 0.0019 (z - 0.4)^2)).
  EXPECT_NEAR(s.tau(0.4), 0.003, 1e-12);                                // 2.4 mm < tau_min
  EXPECT_NEAR(s.tau(0.8), 2.0 * (0.0012 + 0.0019 * 0.16), 1e-12);      // 3.008 mm
  EXPECT_NEAR(s.tau(3.0), 2.0 * (0.0012 + 0.0019 * 6.76), 1e-12);      // 28.09 mm
  EXPECT_LT(s.tau(0.8), 0.004);
  EXPECT_GT(s.tau(3.0), 0.004);
  for (double z = 0.5; z < 3.5; z += 0.1) EXPECT_LE(s.tau(z), s.tau(z + 0.1)) << z;  // grows with depth
  DepthNoiseModel other;
  other.a = 0.01;
  ChangeSetSettings custom;
  custom.noise = other;
  custom.tau_sigmas = 3.0;
  EXPECT_NEAR(custom.tau(0.4), 0.03, 1e-12);
}

TEST(ChangeSets, AFourMillimetreStepCountsAtEightyCentimetresButNotAtThreeMetres) {
  for (const float step : {-0.004f, 0.004f}) {  // closer and farther
    const ChangeSets near = computeChangeSets(View(0.8f).observation(0), View(0.8f).depth(9, 0.8f + step).observation(1));
    EXPECT_EQ(near.closer + near.farther, 1u) << "step " << step << " m at 0.8 m (tau 3.008 mm)";
    EXPECT_EQ(step < 0 ? near.plus : near.minus, (Pixels{9})) << "step " << step;
    const ChangeSets far = computeChangeSets(View(3.0f).observation(0), View(3.0f).depth(9, 3.0f + step).observation(1));
    EXPECT_EQ(far.closer + far.farther, 0u) << "step " << step << " m at 3 m (tau 28 mm)";
    EXPECT_TRUE(far.plus.empty() && far.minus.empty());
  }
  // 2.9 mm at 0.8 m is within tau; 30 mm at 3 m is not.
  EXPECT_EQ(computeChangeSets(View(0.8f).observation(0), View(0.8f).depth(9, 0.7971f).observation(1)).closer, 0u);
  EXPECT_EQ(computeChangeSets(View(3.0f).observation(0), View(3.0f).depth(9, 2.97f).observation(1)).plus, (Pixels{9}));
}

TEST(ChangeSets, TheRulesUseTauAtTheOldDepthOverTheWholeRange) {
  // Just above tau(p_z) is a change, just below is not, from 0.55 m to 3.45 m (the table of tau is
  // per millimetre: 2 % margin is far more than its error).
  const ChangeSetSettings s;
  for (float z = 0.55f; z < 3.5f; z += 0.0737f) {
    const float t = static_cast<float>(s.tau(z));
    const Observation P = View(z).observation(0);
    const Observation Q = View(z)
                              .depth(1, z - 1.02f * t)   // closer: C+
                              .depth(2, z + 1.02f * t)   // farther: C-
                              .depth(3, z - 0.98f * t)   // equal
                              .depth(4, z + 0.98f * t)   // equal
                              .observation(1);
    const ChangeSets c = computeChangeSets(P, Q, s);
    EXPECT_EQ(c.plus, (Pixels{1})) << "z " << z << " tau " << t;
    EXPECT_EQ(c.minus, (Pixels{2})) << "z " << z << " tau " << t;
  }
}

TEST(ChangeSets, ColourIsOffByDefaultAndWhenOnAddsBothPoints) {
  const Observation P = View(1.0f).observation(0);
  const Observation Q = View(1.0f)
                            .color(12, Rgb8{200, 100, 100})  // distance 100 > 60
                            .color(13, Rgb8{130, 100, 100})  // distance 30: not a change
                            .color(14, Rgb8{250, 250, 250})  // a colour change where the depth changed too
                            .depth(14, 0.9f)
                            .observation(1);
  const ChangeSets off = computeChangeSets(P, Q);
  EXPECT_EQ(off.plus, (Pixels{14}));  // only the depth rule
  EXPECT_TRUE(off.minus.empty());
  EXPECT_EQ(off.color_changes, 1u) << "counted whether or not use_color is on";
  ChangeSetSettings on;
  on.use_color = true;
  const ChangeSets c = computeChangeSets(P, Q, on);
  EXPECT_EQ(c.plus, (Pixels{12, 14}));
  EXPECT_EQ(c.minus, (Pixels{12}));
  EXPECT_EQ(c.color_changes, 1u);
  on.color_threshold = 20.0;  // now 13 counts too
  EXPECT_EQ(computeChangeSets(P, Q, on).plus, (Pixels{12, 13, 14}));
  // A view without colour: no colour rule, no crash.
  Observation no_color = Q;
  no_color.frame.color = Image<Rgb8>();
  const ChangeSets d = computeChangeSets(P, no_color, on);
  EXPECT_EQ(d.plus, (Pixels{14}));
  EXPECT_EQ(d.color_changes, 0u);
}

TEST(ChangeSets, EmptyAllInvalidAndNanFramesGiveEmptySets) {
  ChangeSetSettings settings;
  settings.use_color = true;
  // Empty (0 x 0) views.
  const Observation empty;
  const ChangeSets e = computeChangeSets(empty, empty, settings);
  EXPECT_TRUE(e.minus.empty() && e.plus.empty());
  EXPECT_EQ(e.compared, 0u);
  EXPECT_TRUE(closerPixels(empty, empty).empty());
  // All invalid.
  View invalid(0.0f);
  for (size_t i = 0; i < static_cast<size_t>(kW * kH); ++i) invalid.status(i, DepthStatus::kNoMeasurement);
  const Image<std::uint8_t> all(kW, kH, 1);
  const ChangeSets a = computeChangeSets(invalid.observation(0), View(1.0f).observation(1), settings, &all);
  EXPECT_TRUE(a.minus.empty() && a.plus.empty());
  EXPECT_EQ(a.compared, 0u);
  const ChangeSets b = computeChangeSets(View(1.0f).observation(0), invalid.observation(1), settings, &all);
  EXPECT_TRUE(b.minus.empty() && b.plus.empty());
  // NaN (and infinite) depths in pixels marked valid: no change is made of them, either way round.
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  View nan_view(nan);
  nan_view.depth(5, inf).depth(6, -inf);
  for (const bool nan_first : {true, false}) {
    const Observation P = nan_first ? nan_view.observation(0) : View(1.0f).observation(0);
    const Observation Q = nan_first ? View(1.0f).observation(1) : nan_view.observation(1);
    const ChangeSets n = computeChangeSets(P, Q, settings, &all);
    size_t changed = 0;  // the infinities may count as changes, NaN never
    for (const std::uint32_t i : n.plus) changed += i != 5 && i != 6;
    for (const std::uint32_t i : n.minus) changed += i != 5 && i != 6;
    EXPECT_EQ(changed, 0u) << "NaN " << (nan_first ? "old" : "new");
    for (const std::uint32_t i : closerPixels(Q, P)) EXPECT_TRUE(i == 5 || i == 6) << i;
  }
}

TEST(ChangeSets, MisuseThrows) {
  const Observation P = View(1.0f).observation(0);
  const Observation Q_small = View(1.0f, kW, kH - 1).observation(1);
  const Observation Q_narrow = View(1.0f, kW - 1, kH).observation(1);
  EXPECT_THROW(computeChangeSets(P, Q_small), std::invalid_argument);
  EXPECT_THROW(computeChangeSets(P, Q_narrow), std::invalid_argument);
  EXPECT_THROW(computeChangeSets(Q_small, P), std::invalid_argument);
  EXPECT_THROW(closerPixels(P, Q_small), std::invalid_argument);
  // A status image of another size than the depth.
  Observation broken = P;
  broken.frame.status = Image<DepthStatus>(kW, kH - 1, DepthStatus::kValid);
  EXPECT_THROW(computeChangeSets(P, broken), std::invalid_argument);
  // A mask of another size.
  const Image<std::uint8_t> mask(kW + 1, kH, 1);
  EXPECT_THROW(computeChangeSets(P, P, {}, &mask), std::invalid_argument);
  // Settings.
  ChangeSetSettings bad;
  bad.tau_min = 0.0;
  EXPECT_NE(bad.validate(), "");
  EXPECT_THROW(computeChangeSets(P, P, bad), std::invalid_argument);
  EXPECT_THROW(closerPixels(P, P, bad), std::invalid_argument);
  bad = {};
  bad.noise.b = -1.0;
  EXPECT_THROW(computeChangeSets(P, P, bad), std::invalid_argument);
  bad = {};
  bad.color_threshold = 0.0;
  EXPECT_THROW(computeChangeSets(P, P, bad), std::invalid_argument);
  bad = {};
  bad.tau_sigmas = -1.0;
  EXPECT_THROW(computeChangeSets(P, P, bad), std::invalid_argument);
  EXPECT_EQ(ChangeSetSettings{}.validate(), "");
}

TEST(ChangeSets, CloserPixelsAreCPlusOfTheReverseTransitionAndCMinusOfTheForwardOne) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> depth(0.6f, 3.0f);
  std::uniform_real_distribution<float> offset(-0.05f, 0.05f);
  const ChangeSetSettings s;
  for (int trial = 0; trial < 20; ++trial) {
    View a(1.0f), b(1.0f);
    for (size_t i = 0; i < static_cast<size_t>(kW * kH); ++i) {
      const float z = depth(rng);
      a.depth(i, z);
      b.depth(i, z + offset(rng));
      if (i % 11 == 0) b.status(i, DepthStatus::kShadow);
    }
    const Observation A = a.observation(0), B = b.observation(1);
    const Pixels closer = closerPixels(A, B, s);  // where A is closer than B
    // Exactly C+ of B -> A (the same test, tau at B's depth).
    EXPECT_EQ(closer, computeChangeSets(B, A, s).plus) << "trial " << trial;
    // C- of A -> B (farther rule) takes tau at A's (the closer) depth instead: the two agree except
    // where the difference falls between tau(z_A) and tau(z_B), a band of tens of micrometres.
    const Pixels minus = computeChangeSets(A, B, s).minus;
    Pixels only_minus;
    std::set_difference(minus.begin(), minus.end(), closer.begin(), closer.end(), std::back_inserter(only_minus));
    Pixels only_closer;
    std::set_difference(closer.begin(), closer.end(), minus.begin(), minus.end(), std::back_inserter(only_closer));
    EXPECT_TRUE(only_closer.empty()) << "trial " << trial;
    for (const std::uint32_t i : only_minus) {
      const double za = A.frame.depth.data[i], zb = B.frame.depth.data[i];
      EXPECT_GT(zb - za, s.tau(za) - 3e-5) << "pixel " << i;
      EXPECT_LE(zb - za, s.tau(zb) + 3e-5) << "pixel " << i;
    }
    for (const std::uint32_t i : closer) {
      EXPECT_TRUE(A.reliable(i) && B.reliable(i));
      EXPECT_LT(A.frame.depth.data[i], B.frame.depth.data[i]);
    }
  }
}

TEST(ChangeSets, PixelMaskSetsExactlyTheGivenPixels) {
  const Image<std::uint8_t> m = pixelMask(kW, kH, {0, 9, 47});
  ASSERT_TRUE(m.sameSize(kW, kH));
  for (size_t i = 0; i < m.size(); ++i) EXPECT_EQ(m.data[i], (i == 0 || i == 9 || i == 47) ? 1 : 0) << i;
  EXPECT_EQ(m(1, 1), 1);  // pixel 9 = (u 1, v 1)
  const Image<std::uint8_t> repeated = pixelMask(kW, kH, {3, 3});
  EXPECT_EQ(repeated.data[3], 1);
  const Image<std::uint8_t> none = pixelMask(kW, kH, {});
  EXPECT_EQ(std::count(none.data.begin(), none.data.end(), 0), kW * kH);
  EXPECT_THROW(pixelMask(kW, kH, {48}), std::invalid_argument);
  EXPECT_TRUE(pixelMask(0, 0, {}).empty());
}

}  // namespace
}  // namespace tactex::perception
