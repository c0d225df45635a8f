// Holes of a projected mask (fillEnclosedHoles) against hand-made views: a hole the view shows at the
// object's depths is filled; one showing a surface behind the object, or the support (a mug handle's
// opening onto the table), or mostly unmeasured, or too large, stays; a notch open to the outside is
// no hole.

#include <tactex/perception/hole_fill.hpp>

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace tactex::perception {
namespace {

constexpr int kW = 40, kH = 30;

/// A view measuring `z` m everywhere, every pixel reliable.
Observation flatView(float z) {
  Observation o;
  o.intrinsics.width = kW, o.intrinsics.height = kH;
  o.frame.depth = Image<float>(kW, kH, z);
  o.frame.status = Image<DepthStatus>(kW, kH, DepthStatus::kValid);
  return o;
}

/// A square ring: columns and rows 10-29 x 5-24 in the mask, its inside 16-23 x 11-18 (64 pixels) out.
ProjectedMask ring() {
  ProjectedMask m;
  m.mask = Image<std::uint8_t>(kW, kH, 0);
  m.depth = Image<float>(kW, kH, 0.0f);
  for (int v = 5; v < 25; ++v)
    for (int u = 10; u < 30; ++u) {
      const bool inside = u >= 16 && u < 24 && v >= 11 && v < 19;
      m.mask(u, v) = inside ? 0 : 1;
      m.pixels += inside ? 0 : 1;
    }
  return m;
}

void setInside(Observation& o, float z) {
  for (int v = 11; v < 19; ++v)
    for (int u = 16; u < 24; ++u) o.frame.depth(u, v) = z;
}

size_t count(const ProjectedMask& m) {
  size_t n = 0;
  for (const std::uint8_t b : m.mask.data) n += b != 0;
  return n;
}

const std::vector<std::uint8_t> kAbove(kW * kH, 1);

TEST(HoleFill, AHoleTheViewShowsAtTheObjectsDepthIsFilled) {
  ProjectedMask m = ring();
  Observation view = flatView(1.0f);
  setInside(view, 1.005f);  // the same face, 5 mm off: within the tolerance
  const size_t before = m.pixels;
  const HoleFillResult r = fillEnclosedHoles(m, view, kAbove);
  EXPECT_EQ(r.holes, 1u);
  EXPECT_EQ(r.filled, 1u);
  EXPECT_EQ(r.pixels, 64u);
  EXPECT_EQ(m.pixels, before + 64);
  EXPECT_EQ(count(m), m.pixels);
  EXPECT_EQ(m.mask(20, 15), 1);
  EXPECT_EQ(m.depth(20, 15), 0.0f) << "a filled pixel has no model depth";
  EXPECT_EQ(m.mask(5, 5), 0) << "the outside stays outside";
}

TEST(HoleFill, AHoleOntoASurfaceBehindOrOntoTheSupportStays) {
  {
    ProjectedMask m = ring();
    Observation view = flatView(1.0f);
    setInside(view, 1.05f);  // 5 cm behind the object
    const HoleFillResult r = fillEnclosedHoles(m, view, kAbove);
    EXPECT_EQ(r.holes, 1u);
    EXPECT_EQ(r.filled, 0u);
    EXPECT_EQ(m.mask(20, 15), 0);
  }
  {
    ProjectedMask m = ring();
    const Observation view = flatView(1.0f);
    std::vector<std::uint8_t> above = kAbove;
    for (int v = 11; v < 19; ++v)
      for (int u = 16; u < 24; ++u) above[static_cast<size_t>(v * kW + u)] = 0;  // the table, at the ring's depth
    EXPECT_EQ(fillEnclosedHoles(m, view, above).filled, 0u);
  }
}

TEST(HoleFill, MostlyUnmeasuredOrTooLargeHolesStayAndANotchIsNoHole) {
  {
    ProjectedMask m = ring();
    Observation view = flatView(1.0f);
    for (int v = 11; v < 18; ++v)  // 56 of the 64 pixels unmeasured
      for (int u = 16; u < 24; ++u) view.frame.status(u, v) = DepthStatus::kNoMeasurement;
    EXPECT_EQ(fillEnclosedHoles(m, view, kAbove).filled, 0u);
  }
  {
    ProjectedMask m = ring();  // 336 mask pixels, a 64-pixel hole
    HoleFillSettings small;
    small.max_fraction = 0.15;
    EXPECT_EQ(fillEnclosedHoles(m, flatView(1.0f), kAbove, small).filled, 0u);
  }
  {
    ProjectedMask m = ring();
    for (int v = 12; v < 14; ++v)
      for (int u = 10; u < 16; ++u) m.mask(u, v) = 0, --m.pixels;  // the inside opened to the left
    const HoleFillResult r = fillEnclosedHoles(m, flatView(1.0f), kAbove);
    EXPECT_EQ(r.holes, 0u);
    EXPECT_EQ(r.filled, 0u);
  }
}

TEST(HoleFill, MisuseThrows) {
  ProjectedMask m = ring();
  EXPECT_THROW(fillEnclosedHoles(m, flatView(1.0f), std::vector<std::uint8_t>(3, 1)), std::invalid_argument);
  HoleFillSettings bad;
  bad.min_measured = 2.0;
  EXPECT_THROW(fillEnclosedHoles(m, flatView(1.0f), kAbove, bad), std::invalid_argument);
  ProjectedMask empty;
  empty.mask = Image<std::uint8_t>(kW, kH, 0);
  EXPECT_EQ(fillEnclosedHoles(empty, flatView(1.0f), kAbove).holes, 0u);
}

}  // namespace
}  // namespace tactex::perception
