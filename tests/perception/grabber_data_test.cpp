// The PCL grabber's three real Kinect frames ($TACTEX_DATA_DIR/real/pcl/grabber_sequences), read
// through tactex import tiff: the camera moved between them, and the filter says so instead of
// calling half the image noise.

#include <tactex/models/capture.hpp>
#include <tactex/perception/noisy_pixels.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

namespace tactex::perception {
namespace {

TEST(GrabberSequence, TheFilterTellsCameraMotionFromNoise) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const std::string out = (std::filesystem::path(test::scratchFolder("grabber")) / "cap").string();
  const std::string command = std::string(TACTEX_BINARY) + " import tiff " + data +
                              "/real/pcl/grabber_sequences --same-state --out " + out + " > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const Capture capture = readCapture(out);
  ASSERT_EQ(capture.frames.size(), 3u);
  EXPECT_NEAR(capture.intrinsics.fx, 525.0, 1e-9);
  std::vector<RgbdFrame> frames;
  std::vector<const RgbdFrame*> pointers;
  for (size_t i = 0; i < 3; ++i) frames.push_back(loadFrame(capture, i));
  for (const RgbdFrame& f : frames) pointers.push_back(&f);
  const DepthStatistics s = filterNoisyPixels(pointers);
  // Measured: about half the pixels vary by more than 5 mm, mostly away from depth edges, and
  // the median depth changed by -11 mm from the first to the last frame: the camera moved.
  EXPECT_EQ(s.status, NoisyPixelStatus::kMoved);
  EXPECT_LT(s.median_drift, -0.005);
  std::cout << "[ measured ] grabber sequence: " << toString(s.status) << ", median drift " << s.median_drift * 1000
            << " mm, reliable " << s.reliable_count << ", noisy " << s.noisy_count << ", missing " << s.missing_count
            << "\n";
}

}  // namespace
}  // namespace tactex::perception
