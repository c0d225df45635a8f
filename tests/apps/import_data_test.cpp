// tactex import pcd on the PCL test set's real clouds: the capture it writes gives back the same
// points, and unusable input is one line with a non-zero exit and nothing written.

#include "run_tactex.hpp"

#include <tactex/models/capture.hpp>
#include <tactex/models/pcd_io.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

namespace fs = std::filesystem;

namespace tactex {
namespace {

TEST(ImportPcd, KinectCloudRoundTripsThroughTheCapture) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const std::string file = data + "/real/pcl/milk_cartoon_all_small_clorox.pcd";
  const fs::path out = fs::path(test::scratchFolder("import")) / "milk";
  const CommandResult run = tactex("import pcd " + file + " --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const Capture capture = readCapture(out.string());
  ASSERT_EQ(capture.frames.size(), 1u);
  EXPECT_FALSE(capture.T_world_camera.has_value());
  EXPECT_NEAR(capture.intrinsics.fx, 525.0, 0.5);  // the PCL grabber's Kinect intrinsics
  EXPECT_NEAR(capture.intrinsics.cx, 319.5, 0.5);
  const OrganizedCloud original = readPcd(file);
  const OrganizedCloud imported = toCameraCloud(loadFrame(capture, 0), capture.camera());
  ASSERT_EQ(imported.finiteCount(), original.finiteCount());
  double worst = 0.0;
  for (size_t i = 0; i < original.points.size(); ++i)
    if (original.points[i].allFinite()) worst = std::max(worst, static_cast<double>((imported.points[i] - original.points[i]).norm()));
  EXPECT_LT(worst, 0.002);  // millimetre depth PNGs
  EXPECT_TRUE(fs::is_regular_file(out / "preview" / "color_state000.png"));
}

TEST(ImportPcd, CloudsOfDifferentCamerasOrUnorganizedCloudsAreRejected) {
  TACTEX_REQUIRE_DATA_DIR(data);
  const fs::path out = fs::path(test::scratchFolder("import_bad")) / "out";
  for (const std::string& files : {data + "/real/pcl/milk.pcd",
                                   data + "/real/pcl/milk_cartoon_all_small_clorox.pcd " + data +
                                       "/real/pcl/table_scene_mug_stereo_textured.pcd",
                                   data + "/real/pcl/no_such_file.pcd"}) {
    const CommandResult run = tactex("import pcd " + files + " --out " + out.string());
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
    EXPECT_NE(run.output.find(".pcd"), std::string::npos) << run.output;
    EXPECT_FALSE(fs::exists(out));
  }
}

}  // namespace
}  // namespace tactex
