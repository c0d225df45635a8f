// The noisy-pixel filter (thesis Sec. 3.3, Eq. 3.3-3.4) against closed-form statistics and on the
// simulated sensor's frames, whose flickering pixels lie at depth edges.

#include <tactex/perception/noisy_pixels.hpp>
#include <tactex/sim/rgbd_sensor.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace tactex::perception {
namespace {

RgbdFrame flatFrame(int w, int h, float z) {
  RgbdFrame f;
  f.depth = Image<float>(w, h, z);
  f.status = Image<DepthStatus>(w, h, DepthStatus::kValid);
  return f;
}

std::vector<const RgbdFrame*> pointers(const std::vector<RgbdFrame>& frames) {
  std::vector<const RgbdFrame*> out;
  for (const RgbdFrame& f : frames) out.push_back(&f);
  return out;
}

TEST(NoisyPixels, MeanAndUnbiasedVarianceAndTheThreeKindsOfPixel) {
  std::vector<RgbdFrame> frames(4, flatFrame(3, 1, 1.0f));
  const float values[4] = {1.0f, 1.01f, 1.02f, 1.03f};  // pixel 1: mean 1.015, var = 0.01^2 * 5/3
  for (int k = 0; k < 4; ++k) frames[k].depth(1, 0) = values[k];
  frames[0].status(2, 0) = frames[1].status(2, 0) = DepthStatus::kShadow;  // pixel 2: missing twice
  NoisyPixelSettings settings;
  settings.max_drift = 1.0;  // three pixels, one of them drifting: not about motion here
  const DepthStatistics s = filterNoisyPixels(pointers(frames), settings);
  EXPECT_EQ(s.status, NoisyPixelStatus::kOk);
  EXPECT_FLOAT_EQ(s.mean(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(s.stddev(0, 0), 0.0f);
  EXPECT_NEAR(s.mean(1, 0), 1.015, 1e-6);
  EXPECT_NEAR(s.stddev(1, 0), 0.01 * std::sqrt(5.0 / 3.0), 1e-6);  // > eps_std = 5 mm
  EXPECT_EQ(s.samples(2, 0), 2);
  EXPECT_EQ(s.reliable(0, 0), 1);
  EXPECT_EQ(s.reliable(1, 0), 0);
  EXPECT_EQ(s.reliable(2, 0), 0);
  EXPECT_EQ(s.reliable_count, 1u);
  EXPECT_EQ(s.noisy_count, 1u);
  EXPECT_EQ(s.missing_count, 1u);
  const RgbdFrame mean = reliableMeanFrame(s, frames[0]);
  EXPECT_EQ(mean.validCount(), 1u);
}

TEST(NoisyPixels, SingleFramesEmptyFramesAndMisuse) {
  const std::vector<RgbdFrame> one(1, flatFrame(2, 2, 1.0f));
  EXPECT_EQ(filterNoisyPixels(pointers(one)).status, NoisyPixelStatus::kSingleFrame);
  EXPECT_EQ(filterNoisyPixels(pointers(one)).reliable_count, 4u);
  std::vector<RgbdFrame> none(3, flatFrame(2, 2, 0.0f));
  for (RgbdFrame& f : none) f.status = Image<DepthStatus>(2, 2, DepthStatus::kNoMeasurement);
  const DepthStatistics s = filterNoisyPixels(pointers(none));
  EXPECT_EQ(s.status, NoisyPixelStatus::kNoValidPixels);
  EXPECT_EQ(s.reliable_count, 0u);
  EXPECT_THROW(filterNoisyPixels({}), std::invalid_argument);
  std::vector<RgbdFrame> mixed = {flatFrame(2, 2, 1.0f), flatFrame(3, 2, 1.0f)};
  EXPECT_THROW(filterNoisyPixels(pointers(mixed)), std::invalid_argument);
}

TEST(NoisyPixels, OnTheSimulatedSensorTheNoisyPixelsAreAtDepthEdges) {
  const Scene scene = test::defaultScene();
  sim::RgbdSensorSettings settings;
  settings.seed = 5;
  settings.ground_truth_depth = true;
  sim::RgbdSensor sensor(scene, settings);
  std::vector<RgbdFrame> frames;
  for (int k = 0; k < 10; ++k) frames.push_back(sensor.render(k));
  const DepthStatistics s = filterNoisyPixels(pointers(frames));
  ASSERT_EQ(s.status, NoisyPixelStatus::kOk);
  const Image<float>& truth = frames[0].depth_ground_truth;
  auto nearEdge = [&](int u, int v) {  // a jump of > 1 cm (or a miss) within 2 pixels
    for (int dv = -2; dv <= 2; ++dv)
      for (int du = -2; du <= 2; ++du)
        if (truth.contains(u + du, v + dv) &&
            (truth(u + du, v + dv) == 0.0f || std::abs(truth(u + du, v + dv) - truth(u, v)) > 0.01f))
          return true;
    return false;
  };
  size_t noisy = 0, noisy_at_edges = 0;
  for (int v = 0; v < truth.height; ++v)
    for (int u = 0; u < truth.width; ++u)
      if (s.samples(u, v) > 0 && !s.reliable(u, v) && s.stddev(u, v) > 0.005f) {
        ++noisy;
        noisy_at_edges += nearEdge(u, v);
      }
  ASSERT_GT(noisy, 500u);
  EXPECT_GE(static_cast<double>(noisy_at_edges) / static_cast<double>(noisy), 0.95) << noisy_at_edges << " of " << noisy;
  EXPECT_GT(s.reliable_count, frames[0].depth.size() / 2);
}

}  // namespace
}  // namespace tactex::perception

namespace tactex::perception {
namespace {

TEST(NoisyPixels, ACoherentDepthChangeIsMotionNotNoise) {
  std::vector<RgbdFrame> frames = {flatFrame(8, 8, 1.0f), flatFrame(8, 8, 1.0f), flatFrame(8, 8, 1.01f)};
  const DepthStatistics moved = filterNoisyPixels(pointers(frames));
  EXPECT_EQ(moved.status, NoisyPixelStatus::kMoved);
  EXPECT_NEAR(moved.median_drift, 0.01, 1e-6);
  frames[2] = flatFrame(8, 8, 1.0f);
  frames[2].depth(3, 3) = 1.2f;  // one flickering pixel: noise
  const DepthStatistics still = filterNoisyPixels(pointers(frames));
  EXPECT_EQ(still.status, NoisyPixelStatus::kOk);
  EXPECT_EQ(still.noisy_count, 1u);
}

}  // namespace
}  // namespace tactex::perception
