// The 3-D polygonal approximation of the feature regions' skeletons (rock paper Sec. 2 end and
// Sec. 4; notebooks_docs/rocks.md, "Features", item 4): hand-made regions on a synthetic flat range
// image (a bar, an L, a ring, a T, a spur, shadow bars, a ring through pixels without range), the rendered flat terrain with one rock, and
// the projection on a set of segments (Eq. 10's r(F)) against brute-force sampling.

#include <tactex/perception/feature_skeleton.hpp>
#include <tactex/perception/rock_features.hpp>
#include <tactex/sim/range_sensor.hpp>
#include <tactex_test/terrain.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <set>

namespace tactex {
namespace {

using perception::FeaturePolyline;
using perception::FeatureSkeleton;
using perception::RockFeatures;

constexpr double kPixel = 0.001;  // m: the synthetic image's pixel (u, v) sees the world point (u, v, 0) mm
constexpr int kSize = 100;
constexpr double kPi = 3.14159265358979323846;

/// A flat plane z = 0, pixel (u, v) at (u, v, 0) * kPixel; `shadow(u, v)` pixels have no range.
RangeImage planeImage(const std::function<bool(int, int)>& shadow = nullptr) {
  RangeImage im;
  im.volume_origin = Vec3(-0.05, -0.05, -0.05);
  im.code_step = 2e-5;
  im.intensity = Image<std::uint8_t>(kSize, kSize, 128);
  im.x = im.y = im.z = Image<std::uint16_t>(kSize, kSize, RangeImage::kNoCode);
  im.status = Image<std::uint8_t>(kSize, kSize, static_cast<std::uint8_t>(RangeStatus::kValid));
  for (int v = 0; v < kSize; ++v)
    for (int u = 0; u < kSize; ++u) {
      if (shadow && shadow(u, v)) {
        im.status(u, v) = static_cast<std::uint8_t>(RangeStatus::kShadow);
        continue;
      }
      im.x(u, v) = encodeCoordinate(u * kPixel, im.volume_origin.x(), im.code_step);
      im.y(u, v) = encodeCoordinate(v * kPixel, im.volume_origin.y(), im.code_step);
      im.z(u, v) = encodeCoordinate(0.0, im.volume_origin.z(), im.code_step);
    }
  return im;
}

/// Hand-made feature regions, one per shape (the shapes must not touch).
RockFeatures handMade(const std::vector<std::function<bool(int, int)>>& shapes, std::uint8_t kinds) {
  RockFeatures f;
  f.kinds = Image<std::uint8_t>(kSize, kSize, 0);
  f.region = Image<int>(kSize, kSize, -1);
  for (const auto& inside : shapes) {
    perception::FeatureRegion r;
    r.kinds = kinds;
    for (int v = 0; v < kSize; ++v)
      for (int u = 0; u < kSize; ++u)
        if (inside(u, v)) {
          EXPECT_EQ(f.region(u, v), -1) << "shapes overlap at " << u << ", " << v;
          r.pixels.push_back(v * kSize + u);
          f.kinds(u, v) = kinds;
          f.region(u, v) = static_cast<int>(f.regions.size());
        }
    f.regions.push_back(std::move(r));
  }
  return f;
}

std::vector<const FeaturePolyline*> ofRegion(const FeatureSkeleton& s, int region) {
  std::vector<const FeaturePolyline*> out;
  for (const FeaturePolyline& l : s.polylines)
    if (l.region == region) out.push_back(&l);
  return out;
}

/// Distance from p to the segment [a, b] (2-D, in the plane z = 0).
double toSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - a - t * ab).norm();
}

Eigen::Vector3d mm(double u, double v) { return Eigen::Vector3d(u, v, 0.0) * kPixel; }

// The shapes, in pixels: a 3-pixel-thick bar along v = 11; an L (arms centred on u = 11 and v = 59);
// a ring of radius 8..11 around (75, 30); a T (bar on v = 76, stem on u = 75).
bool bar(int u, int v) { return u >= 10 && u <= 49 && v >= 10 && v <= 12; }
bool ell(int u, int v) { return (u >= 10 && u <= 12 && v >= 25 && v <= 60) || (v >= 58 && v <= 60 && u >= 10 && u <= 50); }
bool ring(int u, int v) {
  const double r = std::hypot(u - 75, v - 30);
  return r >= 8.0 && r < 11.0;
}
bool tee(int u, int v) { return (v >= 75 && v <= 77 && u >= 55 && u <= 95) || (u >= 74 && u <= 76 && v >= 78 && v <= 95); }

TEST(FeatureSkeleton, BarLShapeRingAndTeeFollowTheirCentreLines) {
  const RangeImage im = planeImage();
  const RockFeatures f = handMade({bar, ell, ring, tee}, perception::kDiscontinuityFeature);
  const FeatureSkeleton s = perception::skeletonizeFeatures(im, f);
  std::cout << "[ synthetic ] " << s.polylines.size() << " polylines in " << s.seconds * 1e3 << " ms\n";
  for (const FeaturePolyline& l : s.polylines) {
    EXPECT_GE(l.points.size(), 2u);
    EXPECT_EQ(l.kinds, perception::kDiscontinuityFeature);
    for (const Eigen::Vector3d& p : l.points) EXPECT_NEAR(p.z(), 0.0, 1e-5);  // the plane, to the code step
  }
  // Skeleton pixels lie in their regions and every region has some.
  std::vector<int> skeleton_pixels(f.regions.size(), 0);
  for (int v = 0; v < kSize; ++v)
    for (int u = 0; u < kSize; ++u)
      if (s.skeleton(u, v)) {
        ASSERT_GE(f.region(u, v), 0) << u << ", " << v;
        ++skeleton_pixels[static_cast<size_t>(f.region(u, v))];
      }
  for (const int n : skeleton_pixels) EXPECT_GT(n, 10);

  // The bar: one straight segment on its centre line, within one pixel, nearly as long as the bar.
  const auto bars = ofRegion(s, 0);
  ASSERT_EQ(bars.size(), 1u);
  EXPECT_EQ(bars[0]->points.size(), 2u);
  double lo = 1.0, hi = -1.0;
  for (const Eigen::Vector3d& p : bars[0]->points) {
    EXPECT_NEAR(p.y(), 11 * kPixel, kPixel);
    lo = std::min(lo, p.x()), hi = std::max(hi, p.x());
  }
  EXPECT_LE(lo, 13 * kPixel);
  EXPECT_GE(hi, 46 * kPixel);

  // The L: two segments (3 points), the corner within 2 pixels of the arms' crossing, the ends near
  // the arms' ends, every point within one pixel of the centre lines.
  const auto ells = ofRegion(s, 1);
  ASSERT_EQ(ells.size(), 1u);
  const std::vector<Eigen::Vector3d>& L = ells[0]->points;
  ASSERT_EQ(L.size(), 3u);
  EXPECT_LT((L[1] - mm(11, 59)).norm(), 2 * kPixel) << L[1].transpose() / kPixel;
  const Eigen::Vector3d end_a = mm(11, 25), end_b = mm(50, 59);
  const double to_a = std::min((L[0] - end_a).norm(), (L[2] - end_a).norm());
  const double to_b = std::min((L[0] - end_b).norm(), (L[2] - end_b).norm());
  EXPECT_LT(to_a, 3 * kPixel);
  EXPECT_LT(to_b, 3 * kPixel);
  for (const Eigen::Vector3d& p : L)
    EXPECT_LE(std::min(toSegment(p, end_a, mm(11, 59)), toSegment(p, mm(11, 59), end_b)), kPixel) << p.transpose() / kPixel;

  // The ring: one closed polyline (last point = first) around the centre, on the ring's mid radius.
  const auto rings = ofRegion(s, 2);
  ASSERT_EQ(rings.size(), 1u);
  const std::vector<Eigen::Vector3d>& O = rings[0]->points;
  ASSERT_GE(O.size(), 5u);
  EXPECT_EQ(O.front(), O.back());
  std::vector<double> angles;
  for (size_t k = 0; k + 1 < O.size(); ++k) {
    const Eigen::Vector3d d = O[k] - mm(75, 30);
    EXPECT_NEAR(d.norm(), 9.5 * kPixel, 1.5 * kPixel);
    angles.push_back(std::atan2(d.y(), d.x()));
  }
  std::sort(angles.begin(), angles.end());
  double gap = angles.front() + 2 * kPi - angles.back();
  for (size_t k = 0; k + 1 < angles.size(); ++k) gap = std::max(gap, angles[k + 1] - angles[k]);
  EXPECT_LT(gap, kPi / 2) << "the vertices go round the ring";
  // Douglas-Peucker's tolerance: every ring pixel's centre line point is within tolerance + 1.5 px.
  for (int k = 0; k < 64; ++k) {
    const double a = 2 * kPi * k / 64;
    const Eigen::Vector3d q = mm(75 + 9.5 * std::cos(a), 30 + 9.5 * std::sin(a));
    double d = 1.0;
    for (size_t j = 0; j + 1 < O.size(); ++j) d = std::min(d, toSegment(q, O[j], O[j + 1]));
    EXPECT_LT(d, 0.002 + 1.5 * kPixel) << k;
  }

  // The T: three straight branches that meet at one junction point near the bar-stem crossing.
  const auto tees = ofRegion(s, 3);
  ASSERT_EQ(tees.size(), 3u);
  std::map<std::vector<double>, int> ends;
  for (const FeaturePolyline* l : tees) {
    EXPECT_EQ(l->points.size(), 2u);
    for (const Eigen::Vector3d& p : {l->points.front(), l->points.back()}) ++ends[{p.x(), p.y(), p.z()}];
  }
  int junctions = 0;
  for (const auto& [p, n] : ends)
    if (n == 3) {
      ++junctions;
      EXPECT_LT((Eigen::Vector3d(p[0], p[1], p[2]) - mm(75, 76)).norm(), 2 * kPixel);
    }
  EXPECT_EQ(junctions, 1);
}

TEST(FeatureSkeleton, SpursShorterThanMinPixelsAreDropped) {
  // A bar with a small bump below its middle: the bump leaves a short branch on the skeleton.
  const auto bumpy = [](int u, int v) { return bar(u, v) || (u >= 28 && u <= 31 && v >= 13 && v <= 14); };
  const RangeImage im = planeImage();
  const RockFeatures f = handMade({bumpy}, perception::kNormalFeature);
  perception::SkeletonSettings keep_all;
  keep_all.min_pixels = 0;
  const FeatureSkeleton with_spur = perception::skeletonizeFeatures(im, f, keep_all);
  EXPECT_EQ(with_spur.polylines.size(), 3u) << "the bump's branch and the bar's two halves";
  const FeatureSkeleton pruned = perception::skeletonizeFeatures(im, f);
  ASSERT_EQ(pruned.polylines.size(), 1u);
  EXPECT_EQ(pruned.polylines[0].points.size(), 2u);
  for (const Eigen::Vector3d& p : pruned.polylines[0].points) EXPECT_NEAR(p.y(), 11 * kPixel, kPixel);
  int bump_pixels = 0;
  for (int v = 13; v <= 14; ++v)
    for (int u = 28; u <= 31; ++u) bump_pixels += pruned.skeleton(u, v);
  EXPECT_EQ(bump_pixels, 0);
}

TEST(FeatureSkeleton, ShadowSkeletonsTakeTheNearestLitPointsOrNone) {
  // Shadow pixels have no range. A 3-pixel shadow bar's centre line is 2 pixels from lit sand: its
  // polyline runs on the nearest lit points (the row above, first in raster order; at the ends, the
  // lit pixels beyond them). The skeleton of a 9-pixel shadow bar is more than 3 pixels from any lit
  // pixel: it gives no polyline.
  const auto narrow = bar;
  const auto wide = [](int u, int v) { return u >= 10 && u <= 69 && v >= 40 && v <= 48; };
  const RangeImage im = planeImage([&](int u, int v) { return narrow(u, v) || wide(u, v); });
  const RockFeatures f = handMade({narrow, wide}, perception::kShadowFeature);
  const FeatureSkeleton s = perception::skeletonizeFeatures(im, f);
  const auto lines = ofRegion(s, 0);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]->kinds, perception::kShadowFeature);
  const std::vector<Eigen::Vector3d>& P = lines[0]->points;
  for (const Eigen::Vector3d& p : P) {
    const int u = static_cast<int>(std::lround(p.x() / kPixel)), v = static_cast<int>(std::lround(p.y() / kPixel));
    EXPECT_FALSE(narrow(u, v)) << "a lit point: " << u << ", " << v;
    EXPECT_LE(std::abs(v - 11), 2) << "next to the shadow: " << u << ", " << v;
    EXPECT_TRUE(u >= 8 && u <= 51) << u;
  }
  for (int u = 12; u <= 46; ++u) {  // the lit row above, within the Douglas-Peucker tolerance
    double d = 1.0;
    for (size_t k = 0; k + 1 < P.size(); ++k) d = std::min(d, toSegment(mm(u, 9), P[k], P[k + 1]));
    EXPECT_LE(d, 0.002 + 1e-5) << u;
  }
  EXPECT_GT((lines[0]->points.front() - lines[0]->points.back()).norm(), 30 * kPixel);
  EXPECT_TRUE(ofRegion(s, 1).empty()) << "the wide shadow's skeleton is more than 3 pixels from any lit pixel";
  int wide_skeleton = 0;
  for (int v = 40; v <= 48; ++v)
    for (int u = 10; u <= 69; ++u) wide_skeleton += s.skeleton(u, v);
  EXPECT_GT(wide_skeleton, 40) << "though it has a skeleton";
}

TEST(FeatureSkeleton, ALoopThroughPixelsWithoutRangeOpens) {
  // The ring, its lower part inside a patch without range (neither shadow nor feature: no return).
  const auto hole = [](int u, int v) { return u >= 68 && u <= 82 && v >= 34 && v <= 45; };
  RangeImage im = planeImage(hole);
  for (int v = 0; v < kSize; ++v)
    for (int u = 0; u < kSize; ++u)
      if (hole(u, v)) im.status(u, v) = static_cast<std::uint8_t>(RangeStatus::kNoReturn);
  const RockFeatures f = handMade({ring}, perception::kDiscontinuityFeature);
  const FeatureSkeleton s = perception::skeletonizeFeatures(im, f);
  ASSERT_EQ(s.polylines.size(), 1u);
  const std::vector<Eigen::Vector3d>& P = s.polylines[0].points;
  ASSERT_GE(P.size(), 4u);
  const double opening = (P.front() - P.back()).norm();
  EXPECT_GT(opening, 5 * kPixel);
  EXPECT_LT(opening, 20 * kPixel);
  for (const Eigen::Vector3d& p : P) {
    EXPECT_FALSE(hole(static_cast<int>(std::lround(p.x() / kPixel)), static_cast<int>(std::lround(p.y() / kPixel))));
    EXPECT_NEAR((p - mm(75, 30)).norm(), 9.5 * kPixel, 2.5 * kPixel);
  }
}

TEST(FeatureSkeleton, RejectsInvalidInput) {
  const RangeImage im = planeImage();
  const RockFeatures f = handMade({bar}, perception::kNormalFeature);
  perception::SkeletonSettings bad;
  bad.tolerance = -1.0;
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_THROW(perception::skeletonizeFeatures(im, f, bad), std::invalid_argument);
  bad = {};
  bad.min_pixels = -1;
  EXPECT_THROW(perception::skeletonizeFeatures(im, f, bad), std::invalid_argument);
  RockFeatures other = f;
  other.kinds = Image<std::uint8_t>(kSize - 1, kSize, 0);
  EXPECT_THROW(perception::skeletonizeFeatures(im, other), std::invalid_argument);
  other = f;
  other.regions[0].pixels.push_back(kSize * kSize);
  EXPECT_THROW(perception::skeletonizeFeatures(im, other), std::invalid_argument);
  EXPECT_TRUE(perception::skeletonizeFeatures(im, RockFeatures{}).polylines.empty());
}

TEST(FeatureSkeleton, RenderedRockPolylinesLieOnTheirRegionsMeasuredPoints) {
  test::RockPlacement rock;
  rock.a = Eigen::Vector3d(0.025, 0.02, 0.015);
  rock.e = Eigen::Vector2d(0.8, 0.8);
  rock.yaw = 0.5;
  rock.burial = 0.15;
  rock.irregularity = 0.06;
  const TerrainScene scene = test::flatTerrain({rock});
  const sim::RangeSensor sensor(scene);
  const sim::RangeCapture c = sensor.capture();
  const RockFeatures f = perception::extractRockFeatures(c.image, sensor.geometry());
  const FeatureSkeleton s = perception::skeletonizeFeatures(c.image, f);
  const int W = c.image.width(), H = c.image.height();
  size_t vertices = 0;
  for (const FeaturePolyline& l : s.polylines) vertices += l.points.size();
  std::cout << "[ rendered ] " << f.regions.size() << " regions -> " << s.polylines.size() << " polylines, " << vertices
            << " vertices in " << s.seconds * 1e3 << " ms (features " << f.seconds * 1e3 << " ms)\n";
  ASSERT_FALSE(s.polylines.empty());

  // The measured points a region's polyline may use: its pixels' and, for its pixels without range,
  // those of the pixels within the search radius.
  const int R = perception::kSkeletonRangeSearchRadius;
  const auto candidates = [&](int region) {
    std::set<int> out;
    for (const int i : f.regions[static_cast<size_t>(region)].pixels) {
      const int u = i % W, v = i / W;
      const int r = c.image.valid(u, v) ? 0 : R;
      for (int dv = -r; dv <= r; ++dv)
        for (int du = -r; du <= r; ++du)
          if (c.image.status.contains(u + du, v + dv) && c.image.valid(u + du, v + dv)) out.insert((v + dv) * W + u + du);
    }
    return out;
  };
  bool has_shadow = false, has_other = false;
  for (const FeaturePolyline& l : s.polylines) {
    ASSERT_GE(l.region, 0);
    ASSERT_LT(l.region, static_cast<int>(f.regions.size()));
    ASSERT_GE(l.points.size(), 2u);
    EXPECT_NE(l.kinds, 0);
    EXPECT_EQ(l.kinds & ~f.regions[static_cast<size_t>(l.region)].kinds, 0);
    has_shadow |= (l.kinds & perception::kShadowFeature) != 0;
    has_other |= (l.kinds & ~perception::kShadowFeature) != 0;
    const std::set<int> near = candidates(l.region);
    for (const Eigen::Vector3d& p : l.points) {
      ASSERT_TRUE(p.allFinite());
      double best = 1.0;
      for (const int i : near) best = std::min(best, (c.image.point(i % W, i / W).cast<double>() - p).norm());
      EXPECT_LT(best, 0.003) << "region " << l.region;
      EXPECT_LT(best, 1e-6) << "the vertices are measured points";
    }
    if (!(l.kinds & perception::kShadowFeature))  // measured feature pixels: their own points
      for (const Eigen::Vector3d& p : l.points) {
        double best = 1.0;
        for (const int i : f.regions[static_cast<size_t>(l.region)].pixels)
          best = std::min(best, (c.image.point(i % W, i / W).cast<double>() - p).norm());
        EXPECT_LT(best, 1e-6);
      }
  }
  EXPECT_TRUE(has_shadow);
  EXPECT_TRUE(has_other);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      if (s.skeleton(u, v)) {
        EXPECT_GE(f.region(u, v), 0);
      }

  // Deterministic.
  const FeatureSkeleton again = perception::skeletonizeFeatures(c.image, f);
  ASSERT_EQ(again.polylines.size(), s.polylines.size());
  for (size_t k = 0; k < s.polylines.size(); ++k) {
    EXPECT_EQ(again.polylines[k].region, s.polylines[k].region);
    EXPECT_EQ(again.polylines[k].points, s.polylines[k].points);
  }
  EXPECT_EQ(again.skeleton.data, s.skeleton.data);
}

TEST(FeatureSkeleton, ProjectionIsTheClosestPointOnTheSegments) {
  std::vector<FeaturePolyline> lines(3);
  lines[0].points = {{0.0, 0.0, 0.0}, {0.01, 0.005, 0.002}, {0.02, -0.003, 0.01}, {0.025, 0.004, 0.0}};
  lines[1].points = {{0.05, 0.0, 0.0}, {0.06, 0.01, 0.0}, {0.05, 0.02, 0.01}, {0.05, 0.0, 0.0}};  // closed
  lines[2].points = {{0.03, 0.02, 0.015}};  // a single point
  constexpr int kSamples = 4000;
  double longest = 0.0;
  for (const FeaturePolyline& l : lines)
    for (size_t k = 0; k + 1 < l.points.size(); ++k) longest = std::max(longest, (l.points[k + 1] - l.points[k]).norm());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(-0.01, 0.07), y(-0.02, 0.03), z(-0.01, 0.02);
  for (int q = 0; q < 150; ++q) {
    const Eigen::Vector3d p(x(rng), y(rng), z(rng));
    const perception::PolylineProjection r = perception::projectOnPolylines(lines, p);
    double brute = 1.0;
    int brute_line = -1;
    std::vector<double> per_line(lines.size(), 1.0);
    for (size_t l = 0; l < lines.size(); ++l) {
      const auto& pts = lines[l].points;
      if (pts.size() == 1) per_line[l] = (pts[0] - p).norm();
      for (size_t k = 0; k + 1 < pts.size(); ++k)
        for (int i = 0; i <= kSamples; ++i) {
          const double t = static_cast<double>(i) / kSamples;
          per_line[l] = std::min(per_line[l], (pts[k] + t * (pts[k + 1] - pts[k]) - p).norm());
        }
      if (per_line[l] < brute) brute = per_line[l], brute_line = static_cast<int>(l);
    }
    const double h = 0.5 * longest / kSamples;  // sampling's worst error
    EXPECT_LE(r.distance, brute + 1e-12) << q;
    EXPECT_GE(r.distance, brute - h - 1e-12) << q;
    EXPECT_NEAR((r.point - p).norm(), r.distance, 1e-12);
    ASSERT_GE(r.polyline, 0);
    if (std::abs(per_line[static_cast<size_t>(brute_line)] - per_line[static_cast<size_t>(r.polyline)]) > h) {
      EXPECT_EQ(r.polyline, brute_line) << q;
    }
    // The point lies on one of its polyline's segments (or is its single point).
    const auto& pts = lines[static_cast<size_t>(r.polyline)].points;
    double on = (pts[0] - r.point).norm();
    for (size_t k = 0; k + 1 < pts.size(); ++k)
      on = std::min(on, (pts[k] - r.point).norm() + (r.point - pts[k + 1]).norm() - (pts[k + 1] - pts[k]).norm());
    EXPECT_LT(on, 1e-12) << q;
  }
  // A vertex projects on itself; nothing to project on gives no point.
  const perception::PolylineProjection v = perception::projectOnPolylines(lines, lines[1].points[2]);
  EXPECT_EQ(v.polyline, 1);
  EXPECT_LT(v.distance, 1e-15);
  const perception::PolylineProjection none = perception::projectOnPolylines({}, Eigen::Vector3d::Zero());
  EXPECT_EQ(none.polyline, -1);
  EXPECT_TRUE(std::isinf(none.distance));
  EXPECT_FALSE(none.point.allFinite());
}

}  // namespace
}  // namespace tactex
