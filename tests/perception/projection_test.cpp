// Segmentation by projection (thesis Sec. 3.4, Eq. 3.5-3.9) against analytically known silhouettes,
// and the GrabCut refinement (thesis Sec. 5.2.2) on synthetic colour images with a known object.

#include <tactex/perception/mask_scores.hpp>
#include <tactex/perception/projection.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace tactex::perception {
namespace {

using Points = std::vector<Eigen::Vector3f>;

/// A plate lx by ly (m) in the object's xy plane, centred on its origin, sampled about every
/// `step` m including the edges.
Points plate(double lx, double ly, double step) {
  const int nx = static_cast<int>(std::lround(lx / step)), ny = static_cast<int>(std::lround(ly / step));
  Points points;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      points.emplace_back(static_cast<float>(-lx / 2 + lx * i / nx), static_cast<float>(-ly / 2 + ly * j / ny), 0.0f);
  return points;
}

Points shifted(Points points, const Eigen::Vector3f& offset) {
  for (Eigen::Vector3f& p : points) p += offset;
  return points;
}

Isometry3 translation(double x, double y, double z) {
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(x, y, z);
  return T;
}

/// Points (camera frame, T = identity) at depth z whose projections are exactly the centres of
/// the pixels u0..u1 x v0..v1, leaving out the columns in [gap0, gap1].
Points pixelCentres(const Intrinsics& K, int u0, int u1, int v0, int v1, double z, int gap0 = -1, int gap1 = -2) {
  Points points;
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u)
      if (u < gap0 || u > gap1)
        points.emplace_back(static_cast<float>((u - K.cx) * z / K.fx), static_cast<float>((v - K.cy) * z / K.fy),
                            static_cast<float>(z));
  return points;
}

size_t countSet(const Image<std::uint8_t>& mask) {
  size_t n = 0;
  for (std::uint8_t m : mask.data) n += m != 0;
  return n;
}

TEST(ProjectionTest, PlateAtOneMetreGivesTheAnalyticRectangle) {
  const Intrinsics K;  // 640 x 480, fx = fy = 570.3
  // A 0.2 x 0.1 m plate sampled at 2 mm, centred at x = 0.02 in its frame, turned 90 deg about the
  // optical axis (object x -> camera y) and placed 1 m ahead: camera x in [0, 0.1], y in [-0.11, 0.09].
  Isometry3 T_camera_obj = translation(0.05, -0.03, 1.0);
  T_camera_obj.rotate(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()));
  const ProjectedMask p = projectPoints(shifted(plate(0.2, 0.1, 0.002), {0.02f, 0.0f, 0.0f}), T_camera_obj, K);
  const double u_lo = K.cx + K.fx * 0.0, u_hi = K.cx + K.fx * 0.1;
  const double v_lo = K.cy - K.fy * 0.11, v_hi = K.cy + K.fy * 0.09;
  ASSERT_EQ(p.mask.width, 640);
  ASSERT_EQ(p.mask.height, 480);
  size_t inner = 0, outer = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const bool inside = u > u_lo + 1 && u < u_hi - 1 && v > v_lo + 1 && v < v_hi - 1;
      const bool outside = u < u_lo - 1 || u > u_hi + 1 || v < v_lo - 1 || v > v_hi + 1;
      if (inside) {
        ++inner;
        EXPECT_EQ(p.mask(u, v), 1) << u << "," << v;
        EXPECT_NEAR(p.depth(u, v), 1.0, 1e-6) << u << "," << v;
      }
      if (outside) {
        EXPECT_EQ(p.mask(u, v), 0) << u << "," << v;
        EXPECT_EQ(p.depth(u, v), 0.0f) << u << "," << v;
      } else {
        ++outer;
      }
    }
  EXPECT_EQ(p.pixels, countSet(p.mask));
  EXPECT_GE(p.pixels, inner);
  EXPECT_LE(p.pixels, outer);
  EXPECT_EQ(p.occluded, 0u);
  // The analytic rectangle has 57 x 114 pixel centres inside it.
  EXPECT_NEAR(static_cast<double>(p.pixels), 57.0 * 114.0, 2.0 * (57 + 114) + 4);
}

TEST(ProjectionTest, SplatCoversFxTimesSizeOverZPixels) {
  const Intrinsics K;
  ProjectionSettings settings;
  settings.splat_size = 0.01;
  settings.close_radius = 0;
  // One point on the centre of pixel (320, 240): at 1 m its splat is 5.7 px wide -> 5 x 5 pixel
  // centres; at 0.5 m 11.4 px -> 11 x 11; a tiny splat still covers its one pixel.
  for (const auto& [z, side] : std::vector<std::pair<double, int>>{{1.0, 5}, {0.5, 11}, {50.0, 1}}) {
    const ProjectedMask p = projectPoints(pixelCentres(K, 320, 320, 240, 240, z), Isometry3::Identity(), K, settings);
    EXPECT_EQ(p.pixels, static_cast<size_t>(side * side)) << "z " << z;
    const int h = side / 2;
    for (int v = 240 - h; v <= 240 + h; ++v)
      for (int u = 320 - h; u <= 320 + h; ++u) EXPECT_EQ(p.mask(u, v), 1) << "z " << z << " " << u << "," << v;
  }
}

TEST(ProjectionTest, PointsBehindTheCameraOrNotFiniteAreSkipped) {
  const Intrinsics K;
  const Points points = plate(0.1, 0.1, 0.002);
  const ProjectedMask behind = projectPoints(points, translation(0.0, 0.0, -1.0), K);
  EXPECT_EQ(behind.pixels, 0u);
  EXPECT_EQ(countSet(behind.mask), 0u);
  for (float d : behind.depth.data) ASSERT_EQ(d, 0.0f);

  const ProjectedMask clean = projectPoints(points, translation(0.0, 0.0, 1.0), K);
  Points with_bad = points;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  with_bad.emplace_back(nan, 0.0f, 0.0f);
  with_bad.emplace_back(0.0f, inf, 0.0f);
  with_bad.emplace_back(0.0f, 0.0f, -1.0f);  // at z = 0 in the camera: skipped
  const ProjectedMask dirty = projectPoints(with_bad, translation(0.0, 0.0, 1.0), K);
  EXPECT_GT(clean.pixels, 3000u);
  EXPECT_EQ(dirty.pixels, clean.pixels);
  EXPECT_EQ(dirty.mask.data, clean.mask.data);
}

TEST(ProjectionTest, ZBufferKeepsTheNearerOfTwoOverlappingPlanes) {
  const Intrinsics K;
  const Points near = shifted(plate(0.1, 0.1, 0.002), {-0.03f, 0.0f, 1.0f});  // x in [-0.08, 0.02]
  const Points far = shifted(plate(0.2, 0.2, 0.002), {0.03f, 0.0f, 1.5f});    // x in [-0.07, 0.13]
  Points near_first = near, far_first = far;
  near_first.insert(near_first.end(), far.begin(), far.end());
  far_first.insert(far_first.end(), near.begin(), near.end());
  for (const Points* points : {&near_first, &far_first}) {
    const ProjectedMask p = projectPoints(*points, Isometry3::Identity(), K);
    const int v = 240;
    EXPECT_FLOAT_EQ(p.depth(static_cast<int>(K.cx - 0.02 * K.fx), v), 1.0f);  // overlap: the near plate
    EXPECT_FLOAT_EQ(p.depth(static_cast<int>(K.cx + 0.0), v), 1.0f);
    EXPECT_FLOAT_EQ(p.depth(static_cast<int>(K.cx + 0.08 / 1.5 * K.fx), v), 1.5f);  // far plate only
    EXPECT_FLOAT_EQ(p.depth(static_cast<int>(K.cx - 0.075 * K.fx), v), 1.0f);       // near plate only
    EXPECT_EQ(p.mask(static_cast<int>(K.cx + 0.08 / 1.5 * K.fx), v), 1);
    EXPECT_EQ(p.depth(static_cast<int>(K.cx + 0.15 / 1.5 * K.fx), v), 0.0f);  // beyond both
  }
  const ProjectedMask a = projectPoints(near_first, Isometry3::Identity(), K);
  const ProjectedMask b = projectPoints(far_first, Isometry3::Identity(), K);
  EXPECT_EQ(a.depth.data, b.depth.data);  // order does not matter
  EXPECT_EQ(a.mask.data, b.mask.data);
}

TEST(ProjectionTest, OcclusionToleranceDropsPixelsWhereTheSceneIsCloser) {
  const Intrinsics K;
  const Points points = plate(0.1, 0.1, 0.002);  // u in about [291, 348] at 1 m
  const Isometry3 T = translation(0.0, 0.0, 1.0);
  Image<float> observed(K.width, K.height, 0.0f);  // 0: no measurement
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      if (u < 310) observed(u, v) = 0.8f;        // 0.2 m in front: occluded
      else if (u < 320) observed(u, v) = 0.995f; // in front, but within the 0.01 m tolerance: kept
      else if (u < 330) observed(u, v) = 1.3f;   // behind the model: kept
    }                                            // u >= 330: no measurement, kept
  const ProjectedMask p = projectPoints(points, T, K, {}, &observed);
  size_t expected_occluded = 0, expected_pixels = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const bool model = p.depth(u, v) > 0.0f;
      expected_occluded += model && u < 310;
      expected_pixels += model && u >= 310;
      EXPECT_EQ(p.mask(u, v), model && u >= 310 ? 1 : 0) << u << "," << v;
    }
  EXPECT_GT(expected_occluded, 1000u);
  EXPECT_GT(expected_pixels, 1500u);
  EXPECT_EQ(p.occluded, expected_occluded);
  EXPECT_EQ(p.pixels, expected_pixels);

  ProjectionSettings off;
  off.occlusion_tolerance = 0.0;  // disabled
  const ProjectedMask all = projectPoints(points, T, K, off, &observed);
  EXPECT_EQ(all.occluded, 0u);
  EXPECT_EQ(all.pixels, expected_pixels + expected_occluded);
  ProjectionSettings loose;
  loose.occlusion_tolerance = 0.3;  // 0.2 m in front is within it
  EXPECT_EQ(projectPoints(points, T, K, loose, &observed).pixels, expected_pixels + expected_occluded);
  EXPECT_EQ(projectPoints(points, T, K).pixels, expected_pixels + expected_occluded);  // no observed depth
}

TEST(ProjectionTest, ClosingDoesNotBringBackAThinOccluder) {
  const Intrinsics K;
  Image<float> observed(K.width, K.height, 0.0f);
  for (int v = 0; v < K.height; ++v) observed(320, v) = 0.5f;  // a 1-px pole in front of the plate
  ProjectionSettings settings;
  settings.close_radius = 2;
  const ProjectedMask p = projectPoints(plate(0.1, 0.1, 0.002), translation(0.0, 0.0, 1.0), K, settings, &observed);
  int checked = 0;
  for (int v = 0; v < K.height; ++v)
    if (p.depth(320, v) > 0.0f) {
      ++checked;
      EXPECT_EQ(p.mask(320, v), 0) << v;
      EXPECT_EQ(p.mask(319, v), 1) << v;
      EXPECT_EQ(p.mask(321, v), 1) << v;
    }
  EXPECT_GT(checked, 50);
  EXPECT_EQ(p.occluded, static_cast<size_t>(checked));
  EXPECT_EQ(p.pixels, countSet(p.mask));
}

TEST(ProjectionTest, ClosingFillsAOnePixelGapButNotAThreePixelOne) {
  const Intrinsics K;
  ProjectionSettings settings;
  settings.splat_size = 1e-6;  // one pixel per point
  const Points one_gap = pixelCentres(K, 300, 320, 200, 214, 1.0, 310, 310);  // 21 x 15, column 310 empty
  settings.close_radius = 0;
  const ProjectedMask open = projectPoints(one_gap, Isometry3::Identity(), K, settings);
  EXPECT_EQ(open.pixels, 20u * 15u);
  EXPECT_EQ(open.mask(310, 207), 0);
  settings.close_radius = 1;
  const ProjectedMask closed = projectPoints(one_gap, Isometry3::Identity(), K, settings);
  EXPECT_EQ(closed.pixels, 21u * 15u);  // the gap filled, the rectangle not grown
  for (int v = 200; v <= 214; ++v) EXPECT_EQ(closed.mask(310, v), 1) << v;
  EXPECT_EQ(closed.mask(299, 207), 0);
  EXPECT_EQ(closed.mask(310, 199), 0);
  EXPECT_EQ(closed.depth(310, 207), 0.0f);  // the z-buffer stays the model's

  const Points wide_gap = pixelCentres(K, 300, 320, 200, 214, 1.0, 309, 311);
  const ProjectedMask still_open = projectPoints(wide_gap, Isometry3::Identity(), K, settings);
  EXPECT_EQ(still_open.pixels, 18u * 15u);
  EXPECT_EQ(still_open.mask(310, 207), 0);
}

TEST(ProjectionTest, ClosingDoesNotErodeAtTheImageEdge) {
  const Intrinsics K;
  ProjectionSettings settings;
  settings.splat_size = 1e-6;
  settings.close_radius = 3;
  const ProjectedMask corner = projectPoints(pixelCentres(K, 0, 9, 0, 9, 1.0), Isometry3::Identity(), K, settings);
  EXPECT_EQ(corner.pixels, 100u);
  EXPECT_EQ(corner.mask(0, 0), 1);
  EXPECT_EQ(corner.mask(10, 0), 0);
  const ProjectedMask far_corner =
      projectPoints(pixelCentres(K, 630, 639, 470, 479, 1.0), Isometry3::Identity(), K, settings);
  EXPECT_EQ(far_corner.pixels, 100u);
  EXPECT_EQ(far_corner.mask(639, 479), 1);
}

TEST(ProjectionTest, BadSettingsAndSizesThrow) {
  const Intrinsics K;
  const Points points = plate(0.1, 0.1, 0.01);
  const Isometry3 T = translation(0.0, 0.0, 1.0);
  for (double s : {0.0, -0.001, std::numeric_limits<double>::quiet_NaN()}) {
    ProjectionSettings bad;
    bad.splat_size = s;
    EXPECT_FALSE(bad.validate().empty());
    EXPECT_THROW(projectPoints(points, T, K, bad), std::invalid_argument);
  }
  ProjectionSettings bad;
  bad.close_radius = -1;
  EXPECT_FALSE(bad.validate().empty());
  try {
    projectPoints(points, T, K, bad);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("ProjectionSettings: ", 0), 0u) << e.what();
  }
  EXPECT_TRUE(ProjectionSettings{}.validate().empty());
  const Image<float> small(320, 240, 0.0f);
  EXPECT_THROW(projectPoints(points, T, K, {}, &small), std::invalid_argument);
  Intrinsics bad_K;
  bad_K.fx = 0.0;
  EXPECT_THROW(projectPoints(points, T, bad_K), std::invalid_argument);
}

TEST(ProjectionTest, DilateMaskBySquare) {
  Image<std::uint8_t> mask(20, 10, 0);
  mask(5, 5) = 1;
  mask(0, 0) = 1;
  const Image<std::uint8_t> d = dilateMask(mask, 2);
  EXPECT_EQ(countSet(d), 25u + 9u);  // the corner pixel's square is clipped
  for (int v = 3; v <= 7; ++v)
    for (int u = 3; u <= 7; ++u) EXPECT_EQ(d(u, v), 1);
  EXPECT_EQ(d(8, 5), 0);
  EXPECT_EQ(d(5, 8), 0);
  EXPECT_EQ(d(2, 2), 1);
  EXPECT_EQ(d(3, 0), 0);
  EXPECT_EQ(dilateMask(mask, 0).data, mask.data);
  EXPECT_EQ(countSet(dilateMask(mask, 100)), 200u);
  EXPECT_THROW(dilateMask(mask, -1), std::invalid_argument);
  EXPECT_TRUE(dilateMask(Image<std::uint8_t>(), 3).empty());
}

/// About 22k points: the surface of a 0.12 m cube sampled at 2 mm.
Points cubeSurface(double edge, double step) {
  const int n = static_cast<int>(std::lround(edge / step));
  Points points;
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-0.5, 0.5})
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          Eigen::Vector3f p;
          p[axis] = static_cast<float>(side * edge);
          p[(axis + 1) % 3] = static_cast<float>(-edge / 2 + edge * i / n);
          p[(axis + 2) % 3] = static_cast<float>(-edge / 2 + edge * j / n);
          points.push_back(p);
        }
  return points;
}

// Speed is measured in benchmarks (tactex_bench_tracking's projection_ms), never here.
TEST(ProjectionTest, ACubeOf20kPointsProjectsTheSameEveryCall) {
  const Intrinsics K;
  const Points points = cubeSurface(0.12, 0.002);
  ASSERT_GT(points.size(), 20000u);
  Isometry3 T = translation(0.02, -0.01, 1.0);
  T.rotate(Eigen::AngleAxisd(0.5, Vec3(1.0, 1.0, 0.3).normalized()));
  const Image<float> observed(K.width, K.height, 1.2f);
  const ProjectedMask first = projectPoints(points, T, K, {}, &observed);
  EXPECT_GT(first.pixels, 5000u);  // a 12 cm cube at 1 m covers about 7.5k pixels
  for (int k = 0; k < 3; ++k) {
    const ProjectedMask again = projectPoints(points, T, K, {}, &observed);
    EXPECT_EQ(again.mask.data, first.mask.data);
    EXPECT_EQ(again.depth.data, first.depth.data);
  }
}

// ---------------------------------------------------------------------------------------------
// GrabCut

struct Scene2d {
  Image<Rgb8> color;
  Image<std::uint16_t> truth;  // 1: the red rectangle
};

/// A red rectangle [x0, x1) x [y0, y1) on a noisy grey background, deterministic noise.
Scene2d redRectangle(int w, int h, int x0, int x1, int y0, int y1) {
  Scene2d s{Image<Rgb8>(w, h), Image<std::uint16_t>(w, h, 0)};
  std::uint32_t state = 12345u;
  const auto noise = [&state](int amplitude) {  // uniform in [-amplitude, amplitude]
    state = state * 1664525u + 1013904223u;
    return static_cast<int>((state >> 8) % static_cast<std::uint32_t>(2 * amplitude + 1)) - amplitude;
  };
  const auto clamp8 = [](int x) { return static_cast<std::uint8_t>(std::min(255, std::max(0, x))); };
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const bool object = u >= x0 && u < x1 && v >= y0 && v < y1;
      const int grey = 128 + noise(25);
      s.color(u, v) = object ? Rgb8{clamp8(200 + noise(15)), clamp8(30 + noise(15)), clamp8(35 + noise(15))}
                             : Rgb8{clamp8(grey + noise(8)), clamp8(grey + noise(8)), clamp8(grey + noise(8))};
      s.truth(u, v) = object ? 1 : 0;
    }
  return s;
}

Image<std::uint8_t> box(int w, int h, int x0, int x1, int y0, int y1) {
  Image<std::uint8_t> m(w, h, 0);
  for (int v = std::max(0, y0); v < std::min(h, y1); ++v)
    for (int u = std::max(0, x0); u < std::min(w, x1); ++u) m(u, v) = 1;
  return m;
}

TEST(GrabCutTest, RefinesATooLargeMaskToTheObject) {
  const Scene2d s = redRectangle(320, 240, 100, 220, 80, 160);
  const Image<std::uint8_t> seed = box(320, 240, 97, 223, 77, 163);  // 3 px too large all round
  const double before = scoreMask(seed, s.truth, 1).iou;
  const Image<std::uint8_t> refined = refineWithGrabCut(seed, s.color);
  const MaskScores after = scoreMask(refined, s.truth, 1);
  EXPECT_NEAR(before, 0.886, 0.001);
  EXPECT_GT(after.iou, 0.98);
  EXPECT_GT(after.iou, before + 0.08);

  GrabCutSettings settings;
  settings.sure_erode_px = 12;  // a mask 8 px too large needs a deeper erosion for its sure part
  settings.band_px = 15;
  const Image<std::uint8_t> large = box(320, 240, 92, 228, 72, 168);
  const double before_large = scoreMask(large, s.truth, 1).iou;
  const double after_large = scoreMask(refineWithGrabCut(large, s.color, settings), s.truth, 1).iou;
  EXPECT_LT(before_large, 0.75);
  EXPECT_GT(after_large, 0.97);
}

TEST(GrabCutTest, RefinesAShiftedMaskToTheObject) {
  const Scene2d s = redRectangle(320, 240, 100, 220, 80, 160);
  const Image<std::uint8_t> seed = box(320, 240, 104, 224, 83, 163);  // shifted by (4, 3) px
  const double before = scoreMask(seed, s.truth, 1).iou;
  const Image<std::uint8_t> refined = refineWithGrabCut(seed, s.color);
  const double after = scoreMask(refined, s.truth, 1).iou;
  EXPECT_LT(before, 0.88);
  EXPECT_GT(after, 0.97);
  // Nothing beyond the crop (the mask's box grown by band_px) changes.
  const GrabCutSettings defaults;
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u)
      if (u < 104 - defaults.band_px || u >= 224 + defaults.band_px || v < 83 - defaults.band_px ||
          v >= 163 + defaults.band_px) {
        ASSERT_EQ(refined(u, v), 0) << u << "," << v;
      }
}

TEST(GrabCutTest, IsDeterministic) {
  const Scene2d s = redRectangle(200, 150, 60, 140, 40, 100);
  const Image<std::uint8_t> seed = box(200, 150, 55, 146, 36, 103);
  const Image<std::uint8_t> a = refineWithGrabCut(seed, s.color);
  const Image<std::uint8_t> b = refineWithGrabCut(seed, s.color);
  EXPECT_EQ(a.data, b.data);
  EXPECT_NE(a.data, seed.data);
  // Colours alike inside and out: the result hangs on the k-means initialisation of the GMMs.
  Image<Rgb8> noise(120, 90);
  std::uint32_t state = 7u;
  for (Rgb8& c : noise.data) {
    state = state * 1664525u + 1013904223u;
    c = Rgb8{static_cast<std::uint8_t>(state >> 24), static_cast<std::uint8_t>(state >> 16),
             static_cast<std::uint8_t>(state >> 8)};
  }
  GrabCutSettings unsure;
  unsure.sure_erode_px = 40;  // no sure object: every seed only probable
  unsure.band_px = 20;
  const Image<std::uint8_t> blob = box(120, 90, 30, 90, 20, 70);
  const Image<std::uint8_t> first = refineWithGrabCut(blob, noise, unsure);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(refineWithGrabCut(blob, noise, unsure).data, first.data) << k;
}

TEST(GrabCutTest, EmptyInputsReturnTheMaskAndMisuseThrows) {
  const Scene2d s = redRectangle(80, 60, 20, 60, 20, 40);
  const Image<std::uint8_t> seed = box(80, 60, 18, 62, 18, 42);
  EXPECT_EQ(refineWithGrabCut(seed, Image<Rgb8>()).data, seed.data);
  const Image<std::uint8_t> empty(80, 60, 0);
  EXPECT_EQ(refineWithGrabCut(empty, s.color).data, empty.data);
  EXPECT_THROW(refineWithGrabCut(box(40, 30, 5, 10, 5, 10), s.color), std::invalid_argument);
  for (const auto& [iterations, erode, band] : std::vector<std::tuple<int, int, int>>{{0, 4, 12}, {3, -1, 12}, {3, 4, 0}}) {
    GrabCutSettings bad;
    bad.iterations = iterations;
    bad.sure_erode_px = erode;
    bad.band_px = band;
    EXPECT_FALSE(bad.validate().empty());
    EXPECT_THROW(refineWithGrabCut(seed, s.color, bad), std::invalid_argument);
  }
  EXPECT_TRUE(GrabCutSettings{}.validate().empty());
  // A mask over the whole image leaves no background to model: returned as it is.
  const Image<std::uint8_t> full(80, 60, 1);
  EXPECT_EQ(refineWithGrabCut(full, s.color).data, full.data);
}

}  // namespace
}  // namespace tactex::perception
