// The simulated RGB-D sensor against ground truth: plane depth, range shadows, the noise model's
// sigma(z), temporal stability away from edges (thesis Fig. 5.13), determinism, instance masks.

#include <tactex/models/point_cloud.hpp>
#include <tactex/sim/noise_model.hpp>
#include <tactex/sim/rgbd_sensor.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

namespace tactex::sim {
namespace {

Scene withNoise(Scene scene, SensorSpec::Noise noise) {
  scene.sensor.noise = noise;
  return scene;
}

// True when p lies on the table slab's surface: the top (z = 0) or one of its side faces.
bool onTableSurface(const Vec3& p, const TableSpec& table, double tol) {
  const double hx = table.size.x() / 2, hy = table.size.y() / 2;
  const bool inside = std::abs(p.x()) <= hx + tol && std::abs(p.y()) <= hy + tol;
  const bool on_top = std::abs(p.z()) <= tol;
  const bool on_side = p.z() <= tol && p.z() >= -table.thickness - tol &&
                       (std::abs(std::abs(p.x()) - hx) <= tol || std::abs(std::abs(p.y()) - hy) <= tol);
  return inside && (on_top || on_side);
}

RgbdSensorSettings seeded(std::uint64_t seed, bool ground_truth = false) {
  RgbdSensorSettings s;
  s.seed = seed;
  s.ground_truth_depth = ground_truth;
  return s;
}

TEST(RgbdSensor, NoiseFreePlaneDepthIsExact) {
  const Scene scene = withNoise(test::wallScene(1.2), SensorSpec::Noise::kNone);
  RgbdSensor sensor(scene, seeded(0));
  const RgbdFrame frame = sensor.render(0);
  ASSERT_EQ(frame.validCount(), frame.depth.size());  // head-on wall: no shadows, no dropouts
  for (float z : frame.depth.data) ASSERT_NEAR(z, 1.2, 1e-5);
}

TEST(RgbdSensor, NoisyPlaneDepthStaysWithinTheNoiseModel) {
  const double z_true = 1.2;
  RgbdSensor sensor(test::wallScene(z_true), seeded(11));
  const RgbdFrame frame = sensor.render(0);
  ASSERT_GT(frame.validCount(), frame.depth.size() * 99 / 100);
  const double sigma = kinectAxialSigma(z_true);
  double sum = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < frame.depth.size(); ++i) {
    if (frame.status.data[i] != DepthStatus::kValid) continue;
    ASSERT_LT(std::abs(frame.depth.data[i] - z_true), 6 * sigma) << "pixel " << i;
    sum += frame.depth.data[i];
    ++n;
  }
  EXPECT_NEAR(sum / static_cast<double>(n), z_true, 5 * sigma / std::sqrt(static_cast<double>(n)) + 2e-4);
}

TEST(RgbdSensor, EmptyTableBackProjectsToTheTablePlaneAndHasNoShadows) {
  const Scene scene = withNoise(test::emptyTableScene(), SensorSpec::Noise::kNone);
  RgbdSensor sensor(scene, seeded(0));
  const RgbdFrame frame = sensor.render(0);
  size_t shadows = 0;
  for (DepthStatus s : frame.status.data) shadows += (s == DepthStatus::kShadow);
  EXPECT_EQ(shadows, 0u);
  const OrganizedCloud cloud = toWorldCloud(frame, scene.camera);
  ASSERT_GT(cloud.finiteCount(), 50000u);
  for (const auto& p : cloud.points) {
    if (!p.allFinite()) continue;
    ASSERT_TRUE(onTableSurface(p.cast<double>(), scene.table, 1e-4)) << p.transpose();
  }
}

// Mean image column of the pixels where `pred` holds.
template <typename Pred>
double meanColumn(const RgbdFrame& frame, Pred pred, size_t* count) {
  double sum = 0.0;
  *count = 0;
  for (int v = 0; v < frame.height(); ++v)
    for (int u = 0; u < frame.width(); ++u)
      if (pred(frame.depth.index(u, v))) {
        sum += u;
        ++*count;
      }
  return *count ? sum / static_cast<double>(*count) : 0.0;
}

TEST(RgbdSensor, RangeShadowsFallBesideABoxOnTheSideAwayFromTheProjector) {
  for (double baseline : {0.075, -0.075}) {
    Scene scene = withNoise(test::singleBoxScene({0.08, 0.08, 0.25}), SensorSpec::Noise::kNone);
    scene.sensor.baseline = baseline;
    RgbdSensor sensor(scene, seeded(0));
    const RgbdFrame frame = sensor.render(0);
    size_t box_pixels = 0, shadow_pixels = 0;
    const double box_u = meanColumn(frame, [&](size_t i) { return frame.instance.data[i] == 1; }, &box_pixels);
    const double shadow_u =
        meanColumn(frame, [&](size_t i) { return frame.status.data[i] == DepthStatus::kShadow; }, &shadow_pixels);
    ASSERT_GT(box_pixels, 1000u);
    ASSERT_GT(shadow_pixels, 200u) << "baseline " << baseline;
    // The projector sits at +baseline along the camera's x axis (image right for baseline > 0): the
    // region it cannot light lies beside the box on the other side.
    if (baseline > 0) EXPECT_LT(shadow_u, box_u - 20) << "projector at camera +x";
    else EXPECT_GT(shadow_u, box_u + 20) << "projector at camera -x";
  }
  // An ideal (projector-less) sensor has no range shadows.
  Scene ideal = withNoise(test::singleBoxScene({0.08, 0.08, 0.25}), SensorSpec::Noise::kNone);
  ideal.sensor.model = SensorSpec::Model::kIdeal;
  RgbdSensor sensor(ideal, seeded(0));
  const RgbdFrame frame = sensor.render(0);
  for (DepthStatus s : frame.status.data) ASSERT_NE(s, DepthStatus::kShadow);
}

TEST(RgbdSensor, SpreadOverSeedsMatchesSigmaOfZ) {
  for (double z_true : {0.8, 1.5, 2.5}) {
    RgbdSensor sensor(test::wallScene(z_true), seeded(0));
    // 400 pixels spread over the image: per pixel, the standard deviation over 100 seeds.
    std::vector<size_t> pixels;
    for (int v = 40; v < 480; v += 22)
      for (int u = 40; u < 640; u += 30) pixels.push_back(static_cast<size_t>(v) * 640 + u);
    std::vector<double> sum(pixels.size(), 0.0), sum2(pixels.size(), 0.0);
    const int seeds = 100;
    for (int s = 0; s < seeds; ++s) {
      sensor.setSeed(1000 + s);
      const RgbdFrame frame = sensor.render(0);
      for (size_t k = 0; k < pixels.size(); ++k) {
        ASSERT_EQ(frame.status.data[pixels[k]], DepthStatus::kValid);
        const double z = frame.depth.data[pixels[k]];
        sum[k] += z;
        sum2[k] += z * z;
      }
    }
    double mean_variance = 0.0;
    for (size_t k = 0; k < pixels.size(); ++k)
      mean_variance += (sum2[k] - sum[k] * sum[k] / seeds) / (seeds - 1) / static_cast<double>(pixels.size());
    const double spread = std::sqrt(mean_variance);
    EXPECT_NEAR(spread / kinectAxialSigma(z_true), 1.0, 0.15) << "z = " << z_true << " m: spread " << spread;
  }
}

TEST(RgbdSensor, StaticPixelsAreStableOverTenFramesWhileEdgesFlicker) {
  // Thesis Fig. 5.13: over ten frames, nearly all pixels vary by less than eps_std = 5 mm; the ones
  // that do not sit on depth discontinuities.
  const Scene scene = test::defaultScene();
  RgbdSensor sensor(scene, seeded(7, true));
  const int frames = 10;
  std::vector<double> sum, sum2;
  std::vector<int> valid;
  Image<float> truth;
  for (int k = 0; k < frames; ++k) {
    const RgbdFrame f = sensor.render(k);
    if (k == 0) {
      truth = f.depth_ground_truth;
      sum.assign(f.depth.size(), 0.0);
      sum2.assign(f.depth.size(), 0.0);
      valid.assign(f.depth.size(), 0);
    }
    for (size_t i = 0; i < f.depth.size(); ++i) {
      if (f.status.data[i] != DepthStatus::kValid) continue;
      sum[i] += f.depth.data[i];
      sum2[i] += static_cast<double>(f.depth.data[i]) * f.depth.data[i];
      ++valid[i];
    }
  }
  // Edges from the ground truth: a jump of more than 1 cm (or a miss) within 2 pixels.
  auto near_edge = [&](int u, int v) {
    const float z = truth(u, v);
    for (int dv = -2; dv <= 2; ++dv)
      for (int du = -2; du <= 2; ++du) {
        if (!truth.contains(u + du, v + dv)) continue;
        const float zn = truth(u + du, v + dv);
        if (zn == 0.0f || std::abs(zn - z) > 0.01f) return true;
      }
    return false;
  };
  size_t calm = 0, calm_stable = 0, edge = 0, edge_flicker = 0;
  for (int v = 0; v < truth.height; ++v)
    for (int u = 0; u < truth.width; ++u) {
      const size_t i = truth.index(u, v);
      const float z = truth.data[i];
      if (z == 0.0f || z > 1.5f) continue;
      const bool at_edge = near_edge(u, v);
      if (!at_edge && valid[i] != frames) continue;  // shadows and dropouts have no depth to vary
      // Over all frames; a frame without a measurement at an edge counts as flicker too.
      const double n = std::max(valid[i], 1);
      const double std_dev = std::sqrt(std::max(0.0, sum2[i] / n - (sum[i] / n) * (sum[i] / n)));
      const bool flickers = std_dev > 0.005 || (valid[i] > 0 && valid[i] < frames);
      if (at_edge) {
        ++edge;
        edge_flicker += flickers;
      } else {
        ++calm;
        calm_stable += (std_dev < 0.005);
      }
    }
  ASSERT_GT(calm, 100000u);
  ASSERT_GT(edge, 1000u);
  EXPECT_GE(static_cast<double>(calm_stable) / static_cast<double>(calm), 0.95);
  EXPECT_GE(static_cast<double>(edge_flicker) / static_cast<double>(edge), 0.25) << edge_flicker << " of " << edge << " edge pixels";
}

TEST(RgbdSensor, SameSeedSameImagesOtherSeedOtherImages) {
  const Scene scene = test::defaultScene();
  RgbdSensor a(scene, seeded(42)), b(scene, seeded(42)), c(scene, seeded(43));
  const RgbdFrame fa = a.render(3), fb = b.render(3), fc = c.render(3);
  EXPECT_EQ(fa.depth.data, fb.depth.data);
  EXPECT_EQ(fa.color.data, fb.color.data);
  EXPECT_EQ(fa.instance.data, fb.instance.data);
  size_t differ = 0, both = 0;
  for (size_t i = 0; i < fa.depth.size(); ++i) {
    if (fa.status.data[i] != DepthStatus::kValid || fc.status.data[i] != DepthStatus::kValid) continue;
    ++both;
    differ += fa.depth.data[i] != fc.depth.data[i];
  }
  EXPECT_GT(differ, both / 3);
  // A later frame of the same seed differs only by the temporal part and flicker.
  const RgbdFrame fa_next = a.render(4);
  EXPECT_NE(fa.depth.data, fa_next.depth.data);
}

TEST(RgbdSensor, MaskValuesMatchTheSceneObjects) {
  const Scene scene = withNoise(test::defaultScene(), SensorSpec::Noise::kNone);
  RgbdSensor sensor(scene, seeded(0, true));
  const RgbdFrame frame = sensor.render(0);
  const Isometry3& T_world_camera = scene.camera.T_world_camera;
  for (const SceneObject& object : scene.objects) {
    // The object's world-frame bounding box, grown by 2 mm.
    Aabb box = bounds(transformed(object.mesh, object.T_world_object));
    size_t pixels = 0;
    for (int v = 0; v < frame.height(); ++v)
      for (int u = 0; u < frame.width(); ++u) {
        if (frame.instance(u, v) != object.mask_value) continue;
        ++pixels;
        const Vec3 p = T_world_camera * scene.camera.backProject(u, v, frame.depth_ground_truth(u, v));
        ASSERT_TRUE((p.array() >= box.min.array() - 0.002).all() && (p.array() <= box.max.array() + 0.002).all())
            << object.id << " pixel " << u << "," << v;
      }
    EXPECT_GT(pixels, 300u) << object.id;
  }
  // Background pixels are on the table (its top or the slab's edge) or hit nothing.
  for (int v = 0; v < frame.height(); v += 3)
    for (int u = 0; u < frame.width(); u += 3) {
      if (frame.instance(u, v) != 0 || frame.depth_ground_truth(u, v) == 0.0f) continue;
      const Vec3 p = T_world_camera * scene.camera.backProject(u, v, frame.depth_ground_truth(u, v));
      ASSERT_TRUE(onTableSurface(p, scene.table, 1e-3)) << p.transpose();
    }
}

TEST(RgbdSensor, MovedObjectsMoveInTheImage) {
  const Scene scene = withNoise(test::singleBoxScene({0.1, 0.1, 0.1}), SensorSpec::Noise::kNone);
  RgbdSensor sensor(scene, seeded(0));
  size_t n0 = 0, n1 = 0;
  const RgbdFrame before = sensor.render(0);
  const double u0 = meanColumn(before, [&](size_t i) { return before.instance.data[i] == 1; }, &n0);
  sensor.setObjectPoses({fromPose2({0.15, 0.0, 0.0}, 0.05)});
  const RgbdFrame after = sensor.render(1);
  const double u1 = meanColumn(after, [&](size_t i) { return after.instance.data[i] == 1; }, &n1);
  ASSERT_GT(n0, 500u);
  ASSERT_GT(n1, 500u);
  EXPECT_GT(u1, u0 + 50);  // world +x is image right for the default camera
  EXPECT_THROW(sensor.setObjectPoses({}), std::invalid_argument);
}

TEST(RgbdSensor, ColourIsBlurredAcrossEdgesAndNoisyFrameByFrame) {
  // A box on the table: the colour camera spreads the box's silhouette over its neighbours, and its
  // noise changes frame by frame with the sigma the settings give; the ideal sensor's colour is crisp.
  const Scene scene = test::singleBoxScene({0.1, 0.1, 0.1});
  RgbdSensor noisy(scene, seeded(5)), ideal(withNoise(scene, SensorSpec::Noise::kNone), seeded(5));
  const RgbdFrame a = noisy.render(0), b = noisy.render(1), crisp = ideal.render(0);
  ASSERT_EQ(a.instance.data, crisp.instance.data);
  EXPECT_EQ(crisp.color.data, ideal.render(1).color.data);
  const auto gap = [](const Rgb8& x, const Rgb8& y) {
    return std::sqrt(std::pow(x.r - y.r, 2.0) + std::pow(x.g - y.g, 2.0) + std::pow(x.b - y.b, 2.0));
  };
  // Noise: on the table's pixels far from the box (8 px of table all around), two frames differ by
  // sqrt(2) sigma per channel.
  const double sigma = RgbdSensorSettings{}.noise.color_noise_sigma;
  double sum2 = 0.0;
  size_t calm = 0;
  const auto tableAround = [&](int u, int v, int r) {
    for (int dv = -r; dv <= r; ++dv)
      for (int du = -r; du <= r; ++du)
        if (!a.instance.contains(u + du, v + dv) || a.instance(u + du, v + dv) != 0 || a.depth(u + du, v + dv) == 0.0f) return false;
    return true;
  };
  for (int v = 8; v < a.height() - 8; v += 2)
    for (int u = 8; u < a.width() - 8; u += 2) {
      if (!tableAround(u, v, 8)) continue;
      ++calm;
      const Rgb8 x = a.color(u, v), y = b.color(u, v);
      sum2 += std::pow(x.r - y.r, 2.0) + std::pow(x.g - y.g, 2.0) + std::pow(x.b - y.b, 2.0);
      if (calm > 2000) break;
    }
  ASSERT_GT(calm, 1000u);
  EXPECT_NEAR(std::sqrt(sum2 / (3.0 * static_cast<double>(calm)) / 2.0), sigma, 0.25 * sigma);
  // Blur: a box pixel beside the table (a clean vertical edge) takes about a fifth of the table's
  // colour (sigma 0.7 px: the neighbouring column's weight is 0.21), and stays nearer the box's.
  size_t edges = 0, mixed = 0;
  for (int v = 1; v < a.height() - 1; ++v)
    for (int u = 1; u < a.width() - 1; ++u) {
      if (crisp.instance(u, v) != 1 || crisp.instance(u + 1, v) != 0 || crisp.depth(u + 1, v) == 0.0f) continue;
      if (crisp.instance(u - 1, v) != 1 || crisp.instance(u + 2, v) != 0) continue;  // a clean vertical edge
      ++edges;
      const Rgb8 object = crisp.color(u - 1, v), table = crisp.color(u + 2, v);
      const double off = gap(a.color(u, v), object) / gap(object, table);
      mixed += off > 0.1 && off < 0.35 && gap(a.color(u, v), table) > gap(a.color(u, v), object);
    }
  ASSERT_GT(edges, 20u);
  EXPECT_GE(static_cast<double>(mixed) / static_cast<double>(edges), 0.8) << mixed << " of " << edges;
}

TEST(NoiseModel, SplitAddsUpToSigma) {
  NoiseSettings settings;
  for (double z : {0.6, 1.0, 2.0, 3.5}) {
    const NoiseSplit n = splitKinectNoise(z, 570.3, 0.075, settings);
    EXPECT_NEAR(n.static_part * n.static_part + n.temporal * n.temporal + n.quantisation * n.quantisation,
                n.total * n.total, 1e-12);
    EXPECT_NEAR(n.temporal, 0.25 * n.total, 1e-15);
    EXPECT_GT(n.static_part, 0.0);
  }
  EXPECT_NEAR(kinectAxialSigma(0.4), 0.0012, 1e-15);
  EXPECT_NEAR(kinectAxialSigma(1.4), 0.0012 + 0.0019, 1e-15);
}

}  // namespace
}  // namespace tactex::sim
