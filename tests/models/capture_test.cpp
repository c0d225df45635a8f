// The capture format (tactex-capture/1): writer/reader round trip, real-data style captures, and one
// check per kind of bad input (each error names the file).

#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

namespace fs = std::filesystem;

namespace tactex {
namespace {

using test::inputError;
using test::writeText;

// ---- helpers ------------------------------------------------------------------------------------

using test::readText;

void replaceOnce(std::string& text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << "'" << from << "' not in the test YAML";
  text.replace(at, from.size(), to);
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

std::vector<std::string> folderEntries(const std::string& folder) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// Minimal PNG encoder (stored deflate blocks) for images the library's writers never produce:
/// 8-bit grey depth, 16-bit RGB colour.
void writeRawPng(const std::string& path, int width, int height, int bit_depth, int color_type, int channels) {
  const auto put32 = [](std::string& s, std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) s += static_cast<char>((v >> shift) & 0xffu);
  };
  const auto crc32 = [](const std::string& data) {
    std::uint32_t c = 0xffffffffu;
    for (unsigned char byte : data) {
      c ^= byte;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xedb88320u ^ (c >> 1) : c >> 1;
    }
    return c ^ 0xffffffffu;
  };
  std::string raw;
  const int bytes_per_row = width * channels * bit_depth / 8;
  for (int v = 0; v < height; ++v) {
    raw += '\0';  // filter: none
    for (int b = 0; b < bytes_per_row; ++b) raw += static_cast<char>((v * 31 + b * 7) & 0xff);
  }
  std::string z = "\x78\x01";
  std::uint32_t a = 1, b = 0;
  for (unsigned char byte : raw) {
    a = (a + byte) % 65521u;
    b = (b + a) % 65521u;
  }
  const auto len = static_cast<std::uint16_t>(raw.size());  // one stored block: small images only
  z += '\x01';
  z += static_cast<char>(len & 0xff);
  z += static_cast<char>(len >> 8);
  z += static_cast<char>(~len & 0xff);
  z += static_cast<char>((~len >> 8) & 0xff);
  z += raw;
  put32(z, (b << 16) | a);

  std::string png = "\x89PNG\r\n\x1a\n";
  const auto chunk = [&](const std::string& type, const std::string& data) {
    put32(png, static_cast<std::uint32_t>(data.size()));
    png += type + data;
    put32(png, crc32(type + data));
  };
  std::string ihdr;
  put32(ihdr, static_cast<std::uint32_t>(width));
  put32(ihdr, static_cast<std::uint32_t>(height));
  ihdr += static_cast<char>(bit_depth);
  ihdr += static_cast<char>(color_type);
  ihdr += std::string(3, '\0');  // compression, filter, interlace
  chunk("IHDR", ihdr);
  chunk("IDAT", z);
  chunk("IEND", "");
  writeText(path, png);
}

Intrinsics smallIntrinsics() {
  Intrinsics K;
  K.width = 32;
  K.height = 24;
  K.fx = 30.3;
  K.fy = 31.7;
  K.cx = 15.5;
  K.cy = 11.25;
  return K;
}

/// Depth ramp with invalid pixels (shadow, no measurement, zero depth, overflowing depth), a colour
/// pattern and a mask.
RgbdFrame syntheticFrame(const Intrinsics& K, int variant, double time) {
  RgbdFrame f;
  f.depth = Image<float>(K.width, K.height, 0.0f);
  f.status = Image<DepthStatus>(K.width, K.height, DepthStatus::kValid);
  f.color = Image<Rgb8>(K.width, K.height);
  f.instance = Image<std::uint16_t>(K.width, K.height, 0);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      f.depth(u, v) = static_cast<float>(0.5 + 0.0123 * u + 0.0371 * v + 0.001 * variant);
      f.color(u, v) = Rgb8{static_cast<std::uint8_t>(u * 7 + variant), static_cast<std::uint8_t>(v * 11),
                           static_cast<std::uint8_t>((u + v) * 3)};
      if (u >= 4 && u < 12 && v >= 4 && v < 10) f.instance(u, v) = 1;
      if (u >= 20 && v >= 12) f.instance(u, v) = 7;
    }
  f.status(0, 0) = DepthStatus::kShadow;
  f.status(1, 0) = DepthStatus::kNoMeasurement;
  f.status(2, 0) = DepthStatus::kOutOfRange;
  f.status(3, 0) = DepthStatus::kGrazing;
  f.depth(4, 0) = 0.0f;           // valid status but no depth
  f.depth(5, 0) = 70.0f;          // would overflow 65535 mm
  f.depth(6, 0) = 65.535f;        // the largest depth that fits
  f.time = time;
  return f;
}

Isometry3 cameraPose() { return lookAt(Vec3(0.1, -0.9, 0.7), Vec3(0.02, 0.05, 0.0)); }

PoseVector pose(double x, double y, double yaw) { return toPoseVector(fromPose2(Pose2{x, y, yaw}, 0.05)); }

/// Two states x two frames with everything a simulated capture has.
void writeFullCapture(const std::string& folder) {
  const Intrinsics K = smallIntrinsics();
  CaptureWriter writer(folder, K, cameraPose());
  writer.addFrame(syntheticFrame(K, 0, 0.0), 0);
  writer.addFrame(syntheticFrame(K, 1, 1.0 / 30.0), 0);
  writer.addFrame(syntheticFrame(K, 2, 2.5), 1);
  writer.addFrame(syntheticFrame(K, 3, 2.5 + 1.0 / 30.0), 1);
  CaptureAction push;
  push.after_state = 0;
  push.type = "push";
  push.numbers["start"] = {0.1, -0.2, 0.03};
  push.numbers["end"] = {0.1 / 3.0, 0.25, 0.03};
  push.numbers["force"] = {7.5};
  push.numbers["empty"] = {};
  push.numbers["extremes"] = {1e-5, -2.5e-300, 1e21, 0.1 + 0.2, 5e-324, -0.0, 123456789012345678.0};
  push.text["object"] = "mug";
  push.text["note"] = "123";  // looks like a number, still text
  writer.addAction(push);
  writer.setObjects({{"mug", 1, true}, {"box", 7, false}});
  writer.setGroundTruthPoses({{"mug", {pose(0.1, 0.0, 0.3), pose(0.2, 0.05, 1.0 / 3.0)}},
                              {"box", {pose(-0.1, 0.1, -2.0), pose(-0.1, 0.1, -2.0)}}});
  writer.commit();
}

// ---- round trip ---------------------------------------------------------------------------------

TEST(CaptureRoundTrip, WritesAndReadsBackEverything) {
  const std::string folder = test::scratchFolder("roundtrip") + "/cap";
  writeFullCapture(folder);
  const Intrinsics K = smallIntrinsics();
  const Capture c = readCapture(folder);

  EXPECT_EQ(c.intrinsics.width, K.width);
  EXPECT_EQ(c.intrinsics.height, K.height);
  EXPECT_EQ(c.intrinsics.fx, K.fx);
  EXPECT_EQ(c.intrinsics.fy, K.fy);
  EXPECT_EQ(c.intrinsics.cx, K.cx);
  EXPECT_EQ(c.intrinsics.cy, K.cy);
  EXPECT_EQ(c.depth_scale, 0.001);
  ASSERT_TRUE(c.T_world_camera.has_value());
  EXPECT_LT((c.T_world_camera->matrix() - cameraPose().matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((c.camera().T_world_camera.matrix() - cameraPose().matrix()).cwiseAbs().maxCoeff(), 1e-12);

  ASSERT_EQ(c.frames.size(), 4u);
  EXPECT_EQ(c.stateCount(), 2);
  EXPECT_EQ(c.framesOfState(0), (std::vector<size_t>{0, 1}));
  EXPECT_EQ(c.framesOfState(1), (std::vector<size_t>{2, 3}));
  EXPECT_TRUE(c.framesOfState(2).empty());
  EXPECT_EQ(c.frames[2].depth, "depth/000002.png");
  EXPECT_EQ(c.frames[2].color, "color/000002.png");
  EXPECT_EQ(c.frames[2].mask, "masks/000002.png");
  EXPECT_EQ(c.frames[1].time, 1.0 / 30.0);

  ASSERT_EQ(c.actions.size(), 1u);
  const CaptureAction& a = c.actions[0];
  EXPECT_EQ(a.after_state, 0);
  EXPECT_EQ(a.type, "push");
  EXPECT_EQ(a.numbers.at("start"), (std::vector<double>{0.1, -0.2, 0.03}));
  EXPECT_EQ(a.numbers.at("end"), (std::vector<double>{0.1 / 3.0, 0.25, 0.03}));
  EXPECT_EQ(a.numbers.at("force"), (std::vector<double>{7.5}));
  EXPECT_TRUE(a.numbers.at("empty").empty());
  EXPECT_EQ(a.numbers.at("extremes"),
            (std::vector<double>{1e-5, -2.5e-300, 1e21, 0.1 + 0.2, 5e-324, -0.0, 123456789012345678.0}));
  EXPECT_EQ(a.text.at("object"), "mug");
  EXPECT_EQ(a.text.at("note"), "123");
  EXPECT_EQ(a.numbers.size(), 5u);
  EXPECT_EQ(a.text.size(), 2u);

  ASSERT_EQ(c.objects.size(), 2u);
  EXPECT_EQ(c.objects[0].id, "mug");
  EXPECT_EQ(c.objects[0].mask_value, 1);
  EXPECT_TRUE(c.objects[0].symmetric);
  EXPECT_EQ(c.objects[1].id, "box");
  EXPECT_EQ(c.objects[1].mask_value, 7);
  EXPECT_FALSE(c.objects[1].symmetric);

  ASSERT_EQ(c.ground_truth_poses.size(), 2u);
  const std::vector<PoseVector> expected = {pose(0.1, 0.0, 0.3), pose(0.2, 0.05, 1.0 / 3.0)};
  ASSERT_EQ(c.ground_truth_poses.at("mug").size(), 2u);
  for (size_t s = 0; s < 2; ++s)
    for (size_t k = 0; k < 7; ++k) EXPECT_NEAR(c.ground_truth_poses.at("mug")[s][k], expected[s][k], 1e-12);

  for (size_t i = 0; i < c.frames.size(); ++i) {
    const RgbdFrame original = syntheticFrame(K, static_cast<int>(i), c.frames[i].time);
    const RgbdFrame f = loadFrame(c, i);
    ASSERT_EQ(f.width(), K.width);
    ASSERT_EQ(f.height(), K.height);
    EXPECT_EQ(f.time, original.time);
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        const bool stored = original.valid(u, v) && original.depth(u, v) > 0 && original.depth(u, v) < 65.5355f;
        if (stored) {
          ASSERT_TRUE(f.valid(u, v)) << u << "," << v;
          ASSERT_NEAR(f.depth(u, v), original.depth(u, v), 0.0005 + 1e-6) << u << "," << v;
        } else {
          ASSERT_EQ(f.status(u, v), DepthStatus::kNoMeasurement) << u << "," << v;
          ASSERT_EQ(f.depth(u, v), 0.0f);
        }
      }
    EXPECT_TRUE(f.valid(6, 0));
    EXPECT_FALSE(f.valid(5, 0));
    EXPECT_EQ(f.color.data, original.color.data);
    EXPECT_EQ(f.instance.data, original.instance.data);
  }
  EXPECT_THROW(loadFrame(c, 4), std::out_of_range);
}

TEST(CaptureRoundTrip, ReadsTheFileAsWellAsTheFolder) {
  const std::string folder = test::scratchFolder("file") + "/cap";
  writeFullCapture(folder);
  const Capture c = readCapture(folder + "/capture.yaml");
  EXPECT_EQ(c.frames.size(), 4u);
  EXPECT_EQ(fs::path(c.root), fs::absolute(folder).lexically_normal());
  EXPECT_EQ(loadFrame(c, 0).validCount(), loadFrame(readCapture(folder), 0).validCount());
}

TEST(CaptureRoundTrip, RealDataStyleWithoutColourMaskOrCameraPose) {
  const std::string folder = test::scratchFolder("real") + "/cap";
  const Intrinsics K = smallIntrinsics();
  {
    CaptureWriter writer(folder + "/", K, std::nullopt, 0.0002);
    for (int i = 0; i < 3; ++i) {
      RgbdFrame f = syntheticFrame(K, i, 0.1 * i);
      f.color = {};
      f.instance = {};
      writer.addFrame(f, 0);
    }
    writer.commit();
  }
  const Capture c = readCapture(folder);
  EXPECT_FALSE(c.T_world_camera.has_value());
  EXPECT_TRUE(c.camera().T_world_camera.isApprox(Isometry3::Identity()));
  EXPECT_EQ(c.depth_scale, 0.0002);
  EXPECT_EQ(c.stateCount(), 1);
  EXPECT_TRUE(c.actions.empty());
  EXPECT_TRUE(c.objects.empty());
  EXPECT_TRUE(c.ground_truth_poses.empty());
  ASSERT_EQ(c.frames.size(), 3u);
  EXPECT_EQ(c.frames[0].color, "");
  EXPECT_EQ(c.frames[0].mask, "");
  const RgbdFrame f = loadFrame(c, 1);
  EXPECT_TRUE(f.color.empty());
  EXPECT_TRUE(f.instance.empty());
  EXPECT_NEAR(f.depth(10, 10), syntheticFrame(K, 1, 0).depth(10, 10), 0.0001 + 1e-6);
  EXPECT_FALSE(f.valid(5, 0));  // 70 m overflows at 0.2 mm per unit
}

TEST(CaptureRoundTrip, ReadsAHandWrittenMinimalCapture) {
  const std::string folder = test::scratchFolder("minimal");
  fs::create_directories(folder + "/d");
  Image<std::uint16_t> depth(4, 3, 1000);
  depth(0, 0) = 0;
  writePng16(depth, folder + "/d/a.png");
  writeText(folder + "/capture.yaml",
            "format: tactex-capture/1\n"
            "camera:\n  width: 4\n  height: 3\n  fx: 5\n  fy: 5.5\n  cx: 1.5\n  cy: 1\n  depth_scale: 1.0e-3\n"
            "frames:\n  - index: 0\n    state: 0\n    depth: d/a.png\n");
  const Capture c = readCapture(folder);
  ASSERT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.intrinsics.fx, 5.0);
  EXPECT_EQ(c.frames[0].time, 0.0);
  const RgbdFrame f = loadFrame(c, 0);
  EXPECT_FALSE(f.valid(0, 0));
  EXPECT_TRUE(f.valid(1, 0));
  EXPECT_FLOAT_EQ(f.depth(1, 0), 1.0f);
  EXPECT_EQ(f.validCount(), 11u);
}

// ---- writer -------------------------------------------------------------------------------------

TEST(CaptureWriterTest, LeavesNothingBehindWithoutCommit) {
  const std::string parent = test::scratchFolder("uncommitted");
  const Intrinsics K = smallIntrinsics();
  {
    CaptureWriter writer(parent + "/cap", K, cameraPose());
    writer.addFrame(syntheticFrame(K, 0, 0.0), 0);
    EXPECT_TRUE(fs::is_directory(writer.stagingFolder()));
    EXPECT_EQ(fs::path(writer.stagingFolder()).parent_path(), fs::path(parent));
  }
  EXPECT_TRUE(folderEntries(parent).empty());
  try {
    CaptureWriter writer(parent + "/cap", K, cameraPose());
    writer.addFrame(syntheticFrame(K, 0, 0.0), 0);
    writer.addFrame(syntheticFrame(smallIntrinsics(), 1, 0.1), 0);
    throw std::runtime_error("interrupted");
  } catch (const std::runtime_error&) {
  }
  EXPECT_TRUE(folderEntries(parent).empty());
}

TEST(CaptureWriterTest, RejectsBadFrames) {
  const std::string parent = test::scratchFolder("badframes");
  const Intrinsics K = smallIntrinsics();
  CaptureWriter writer(parent + "/cap", K, cameraPose());
  Intrinsics other = K;
  other.width = 31;
  EXPECT_THROW(writer.addFrame(syntheticFrame(other, 0, 0.0), 0), std::invalid_argument);
  RgbdFrame f = syntheticFrame(K, 0, 0.0);
  f.color = Image<Rgb8>(8, 8);
  EXPECT_THROW(writer.addFrame(f, 0), std::invalid_argument);
  writer.addFrame(syntheticFrame(K, 0, 0.0), 1);
  EXPECT_THROW(writer.addFrame(syntheticFrame(K, 0, 0.0), 0), std::invalid_argument);  // state decreases
  EXPECT_THROW(writer.addFrame(syntheticFrame(K, 0, 0.0), -1), std::invalid_argument);
  EXPECT_THROW(CaptureWriter(parent + "/x", Intrinsics{0, 3, 1, 1, 0, 0}, std::nullopt), std::invalid_argument);
  EXPECT_THROW(CaptureWriter(parent + "/x", K, std::nullopt, 0.0), std::invalid_argument);
}

TEST(CaptureWriterTest, CommitChecksGroundTruthPoseCount) {
  const std::string parent = test::scratchFolder("gtcount");
  const Intrinsics K = smallIntrinsics();
  {
    CaptureWriter writer(parent + "/cap", K, cameraPose());
    writer.addFrame(syntheticFrame(K, 0, 0.0), 0);
    writer.addFrame(syntheticFrame(K, 1, 1.0), 1);
    writer.setObjects({{"mug", 1, false}});
    writer.setGroundTruthPoses({{"mug", {pose(0, 0, 0)}}});  // one pose, two states
    EXPECT_THROW(writer.commit(), std::invalid_argument);
  }
  EXPECT_TRUE(folderEntries(parent).empty());
  CaptureWriter writer(parent + "/cap", K, cameraPose());
  PoseVector bad = pose(0, 0, 0);
  bad[6] = 2.0;
  EXPECT_THROW(writer.setGroundTruthPoses({{"mug", {bad}}}), std::invalid_argument);
  EXPECT_THROW(writer.setObjects({{"a", 1, false}, {"b", 1, false}}), std::invalid_argument);
}

TEST(CaptureWriterTest, CommitReplacesAnEarlierCapture) {
  const std::string parent = test::scratchFolder("replace");
  const std::string folder = parent + "/cap";
  const Intrinsics K = smallIntrinsics();
  {
    CaptureWriter writer(folder, K, cameraPose());
    writer.addFrame(syntheticFrame(K, 0, 0.0), 0);
    writer.commit();
  }
  {
    CaptureWriter writer(folder, K, std::nullopt);
    for (int i = 0; i < 3; ++i) writer.addFrame(syntheticFrame(K, i, 0.1 * i), i);
    EXPECT_EQ(readCapture(folder).frames.size(), 1u);  // the earlier capture, whole, until commit
    writer.commit();
  }
  const Capture c = readCapture(folder);
  EXPECT_EQ(c.frames.size(), 3u);
  EXPECT_FALSE(c.T_world_camera.has_value());
  EXPECT_EQ(folderEntries(parent), std::vector<std::string>{"cap"});  // no staging or old folders left
}

TEST(CaptureWriterTest, ReplacesAnEmptyFolder) {
  const std::string parent = test::scratchFolder("empty");
  fs::create_directories(parent + "/cap");
  const Intrinsics K = smallIntrinsics();
  CaptureWriter writer(parent + "/cap", K, std::nullopt);
  writer.addFrame(syntheticFrame(K, 0, 0.0), 0);
  writer.commit();
  EXPECT_EQ(readCapture(parent + "/cap").frames.size(), 1u);
  EXPECT_EQ(folderEntries(parent), std::vector<std::string>{"cap"});
}

TEST(CaptureWriterTest, RefusesToReplaceAFolderThatIsNotACapture) {
  const std::string parent = test::scratchFolder("notcapture");
  const std::string folder = parent + "/data";
  fs::create_directories(folder);
  writeText(folder + "/notes.txt", "my notes");
  const Intrinsics K = smallIntrinsics();
  {
    CaptureWriter writer(folder, K, std::nullopt);
    writer.addFrame(syntheticFrame(K, 0, 0.0), 0);
    const std::string what = inputError([&] { writer.commit(); });
    EXPECT_TRUE(contains(what, folder)) << what;
    EXPECT_TRUE(contains(what, "not a capture")) << what;
  }
  EXPECT_EQ(readText(folder + "/notes.txt"), "my notes");
  EXPECT_EQ(folderEntries(parent), std::vector<std::string>{"data"});
  EXPECT_EQ(folderEntries(folder), std::vector<std::string>{"notes.txt"});
}

// ---- bad input ----------------------------------------------------------------------------------

/// A small, valid, hand-written capture; tests break one thing at a time.
class CaptureBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = test::scratchFolder("capture");
    fs::create_directories(folder_ + "/depth");
    fs::create_directories(folder_ + "/color");
    fs::create_directories(folder_ + "/masks");
    writePng16(Image<std::uint16_t>(4, 3, 800), folder_ + "/depth/000000.png");
    writePng16(Image<std::uint16_t>(4, 3, 900), folder_ + "/depth/000001.png");
    writePngRgb(Image<Rgb8>(4, 3, Rgb8{1, 2, 3}), folder_ + "/color/000000.png");
    writePng16(Image<std::uint16_t>(4, 3, 1), folder_ + "/masks/000000.png");
    yaml_ =
        "format: tactex-capture/1\n"
        "camera: {width: 4, height: 3, fx: 5.0, fy: 5.0, cx: 1.5, cy: 1.0, depth_scale: 0.001}\n"
        "T_world_camera: [1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"
        "frames:\n"
        "  - {index: 0, state: 0, depth: depth/000000.png, color: color/000000.png, mask: masks/000000.png, time: 0.0}\n"
        "  - {index: 1, state: 1, depth: depth/000001.png, time: 0.5}\n"
        "actions:\n"
        "  - {after_state: 0, type: push, start: [0.1, 0.0, 0.02], end: [0.2, 0.0, 0.02], force: 5.0, object: mug}\n"
        "objects:\n"
        "  - {id: mug, mask_value: 1, symmetric: false}\n"
        "ground_truth:\n"
        "  poses:\n"
        "    mug: [[0.1, 0.0, 0.05, 0, 0, 0, 1], [0.2, 0.0, 0.05, 0, 0, 0.6, 0.8]]\n";
  }

  std::string yamlPath() const { return folder_ + "/capture.yaml"; }
  /// what() of readCapture on the (modified) YAML.
  std::string readError() {
    writeText(yamlPath(), yaml_);
    return inputError([&] { readCapture(folder_); });
  }
  /// what() of loadFrame(i) on the (valid) YAML.
  std::string loadError(size_t i) {
    writeText(yamlPath(), yaml_);
    const Capture c = readCapture(folder_);
    return inputError([&] { loadFrame(c, i); });
  }

  std::string folder_;
  std::string yaml_;
};

TEST_F(CaptureBadInput, TheUnmodifiedCaptureIsGood) {
  writeText(yamlPath(), yaml_);
  const Capture c = readCapture(folder_);
  EXPECT_EQ(c.frames.size(), 2u);
  EXPECT_EQ(c.stateCount(), 2);
  EXPECT_EQ(c.ground_truth_poses.at("mug")[1][5], 0.6);
  EXPECT_EQ(c.actions.at(0).text.at("object"), "mug");
  EXPECT_EQ(c.actions.at(0).numbers.at("force"), std::vector<double>{5.0});
  EXPECT_EQ(loadFrame(c, 0).color(0, 0), (Rgb8{1, 2, 3}));
  EXPECT_EQ(loadFrame(c, 1).validCount(), 12u);
}

TEST_F(CaptureBadInput, MissingCaptureFile) {
  const std::string what = inputError([&] { readCapture(folder_); });
  EXPECT_TRUE(contains(what, "capture.yaml")) << what;
  EXPECT_TRUE(contains(inputError([&] { readCapture(folder_ + "/nowhere"); }), "nowhere"));
}

TEST_F(CaptureBadInput, MissingFrameFile) {
  fs::remove(folder_ + "/depth/000001.png");
  const std::string what = readError();
  EXPECT_TRUE(contains(what, folder_ + "/depth/000001.png")) << what;
  EXPECT_TRUE(contains(what, "not found")) << what;
  EXPECT_TRUE(contains(what, "capture.yaml:6")) << what;
}

TEST_F(CaptureBadInput, MissingColourFile) {
  fs::remove(folder_ + "/color/000000.png");
  const std::string what = readError();
  EXPECT_TRUE(contains(what, "color/000000.png")) << what;
}

TEST_F(CaptureBadInput, WrongImageSize) {
  writePng16(Image<std::uint16_t>(5, 3, 800), folder_ + "/depth/000001.png");
  std::string what = loadError(1);
  EXPECT_EQ(what.rfind(folder_ + "/depth/000001.png: ", 0), 0u) << what;
  EXPECT_TRUE(contains(what, "5x3")) << what;
  EXPECT_TRUE(contains(what, "4x3")) << what;
  writePng16(Image<std::uint16_t>(4, 2, 1), folder_ + "/masks/000000.png");
  what = loadError(0);
  EXPECT_EQ(what.rfind(folder_ + "/masks/000000.png: ", 0), 0u) << what;
}

TEST_F(CaptureBadInput, EightBitDepthPng) {
  writeRawPng(folder_ + "/depth/000001.png", 4, 3, 8, 0, 1);  // 8-bit grey
  std::string what = loadError(1);
  EXPECT_EQ(what.rfind(folder_ + "/depth/000001.png: ", 0), 0u) << what;
  EXPECT_TRUE(contains(what, "16-bit")) << what;
  writePngRgb(Image<Rgb8>(4, 3), folder_ + "/depth/000001.png");  // 8-bit colour
  what = loadError(1);
  EXPECT_EQ(what.rfind(folder_ + "/depth/000001.png: ", 0), 0u) << what;
  writeRawPng(folder_ + "/masks/000000.png", 4, 3, 8, 0, 1);
  what = loadError(0);
  EXPECT_EQ(what.rfind(folder_ + "/masks/000000.png: ", 0), 0u) << what;
}

TEST_F(CaptureBadInput, SixteenBitColourPng) {
  writeRawPng(folder_ + "/color/000000.png", 4, 3, 16, 2, 3);  // 16-bit RGB
  std::string what = loadError(0);
  EXPECT_EQ(what.rfind(folder_ + "/color/000000.png: ", 0), 0u) << what;
  EXPECT_TRUE(contains(what, "8-bit")) << what;
  writePng16(Image<std::uint16_t>(4, 3, 5), folder_ + "/color/000000.png");  // 16-bit grey
  what = loadError(0);
  EXPECT_EQ(what.rfind(folder_ + "/color/000000.png: ", 0), 0u) << what;
}

TEST_F(CaptureBadInput, CorruptPng) {
  const std::string path = folder_ + "/depth/000001.png";
  const std::string bytes = readText(path);
  writeText(path, bytes.substr(0, bytes.size() / 2));  // truncated
  std::string what = loadError(1);
  EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
  writeText(path, "this is not a PNG at all, just garbage bytes \x01\x02\x03");
  what = loadError(1);
  EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
  writeText(path, "");
  what = loadError(1);
  EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
}

TEST_F(CaptureBadInput, MalformedYaml) {
  replaceOnce(yaml_, "  - {index: 1, state: 1,", "  - {index: 1, state: [1,");
  const std::string what = readError();
  EXPECT_EQ(what.rfind(yamlPath() + ":", 0), 0u) << what;
  EXPECT_TRUE(contains(what, "YAML")) << what;
}

TEST_F(CaptureBadInput, NotAMapping) {
  yaml_ = "- just\n- a list\n";
  EXPECT_TRUE(contains(readError(), yamlPath())) << readError();
}

TEST_F(CaptureBadInput, UnknownFormatVersion) {
  replaceOnce(yaml_, "format: tactex-capture/1", "format: tactex-capture/2");
  const std::string what = readError();
  EXPECT_EQ(what.rfind(yamlPath() + ":1: ", 0), 0u) << what;
  EXPECT_TRUE(contains(what, "tactex-capture/2")) << what;
  EXPECT_TRUE(contains(what, "tactex-capture/1")) << what;
}

TEST_F(CaptureBadInput, OtherFormat) {
  replaceOnce(yaml_, "format: tactex-capture/1", "format: tactex-scene/1");
  const std::string what = readError();
  EXPECT_TRUE(contains(what, "tactex-scene/1")) << what;
  EXPECT_TRUE(contains(what, "tactex-capture/1")) << what;
}

TEST_F(CaptureBadInput, MissingFormat) {
  replaceOnce(yaml_, "format: tactex-capture/1\n", "");
  const std::string what = readError();
  EXPECT_TRUE(contains(what, yamlPath())) << what;
  EXPECT_TRUE(contains(what, "format")) << what;
}

TEST_F(CaptureBadInput, UnknownKeys) {
  const std::string original = yaml_;
  yaml_ += "extra: 1\n";
  std::string what = readError();
  EXPECT_EQ(what.rfind(yamlPath() + ":14: ", 0), 0u) << what;
  EXPECT_TRUE(contains(what, "extra: unknown key")) << what;

  yaml_ = original;
  replaceOnce(yaml_, "cy: 1.0,", "cy: 1.0, skew: 0,");
  what = readError();
  EXPECT_EQ(what.rfind(yamlPath() + ":2: ", 0), 0u) << what;
  EXPECT_TRUE(contains(what, "camera.skew: unknown key")) << what;

  yaml_ = original;
  replaceOnce(yaml_, "time: 0.5}", "time: 0.5, exposure: 3}");
  what = readError();
  EXPECT_EQ(what.rfind(yamlPath() + ":6: ", 0), 0u) << what;
  EXPECT_TRUE(contains(what, "frames[1].exposure: unknown key")) << what;

  yaml_ = original;
  replaceOnce(yaml_, "symmetric: false}", "symmetric: false, colour: red}");
  what = readError();
  EXPECT_TRUE(contains(what, "objects[0].colour: unknown key")) << what;
}

TEST_F(CaptureBadInput, MissingOrMistypedKeys) {
  const std::string original = yaml_;
  const auto expectError = [&](const std::string& from, const std::string& to, const std::string& word) {
    yaml_ = original;
    replaceOnce(yaml_, from, to);
    const std::string what = readError();
    EXPECT_EQ(what.rfind(yamlPath() + ":", 0), 0u) << what;
    EXPECT_TRUE(contains(what, word)) << from << " -> " << to << ": " << what;
  };
  expectError("width: 4, ", "", "width");
  expectError("width: 4", "width: 4.5", "width");
  expectError("width: 4", "width: -4", "width");
  expectError("height: 3", "height: \"3\"", "height");
  expectError("fx: 5.0", "fx: 0", "fx");
  expectError("fy: 5.0", "fy: five", "fy");
  expectError("depth_scale: 0.001", "depth_scale: -0.001", "depth_scale");
  expectError("depth_scale: 0.001", "depth_scale: .inf", "depth_scale");
  expectError("{index: 1, state: 1", "{index: 2, state: 1", "index");
  expectError("{index: 1, state: 1", "{index: 1, state: -1", "state");
  expectError("{index: 0, state: 0", "{index: 0, state: 2", "state");  // decreasing
  expectError("depth: depth/000001.png, ", "", "depth");
  expectError("depth: depth/000001.png", "depth: " + folder_ + "/depth/000001.png", "relative");
  expectError("time: 0.5", "time: soon", "time");
  expectError("0, 0, 0, 1]\nframes", "0, 0, 0]\nframes", "T_world_camera");
  expectError("[1, 0, 0, 0.5, 0, 1,", "[2, 0, 0, 0.5, 0, 1,", "rigid");
  expectError("after_state: 0", "after_state: 1", "after_state");  // no state 2 to move to
  expectError("type: push, ", "", "type");
  expectError("force: 5.0", "force: {x: 5}", "force");
  expectError("force: 5.0", "force: [5, a]", "force");
  expectError("mask_value: 1", "mask_value: 0", "mask_value");
  expectError("mask_value: 1", "mask_value: 70000", "mask_value");
  expectError("symmetric: false", "symmetric: maybe", "symmetric");
  expectError("  - {id: mug, mask_value: 1, symmetric: false}\n",
              "  - {id: mug, mask_value: 1, symmetric: false}\n  - {id: box, mask_value: 1}\n", "mask_value");
  expectError("  - {id: mug, mask_value: 1, symmetric: false}\n",
              "  - {id: mug, mask_value: 1, symmetric: false}\n  - {id: mug, mask_value: 2}\n", "mug");
  expectError("    mug: [[", "    cup: [[", "cup");
  expectError("0.05, 0, 0, 0, 1]", "0.05, 0, 0, 0]", "7");
  expectError("ground_truth:\n  poses:", "ground_truth:\n  velocities: 1\n  poses:", "velocities");

  yaml_ = original.substr(0, original.find("frames:")) + "frames: []\n";
  const std::string what = readError();
  EXPECT_EQ(what.rfind(yamlPath() + ":4: ", 0), 0u) << what;
  EXPECT_TRUE(contains(what, "frames is empty")) << what;
}

TEST_F(CaptureBadInput, NonUnitQuaternion) {
  replaceOnce(yaml_, "0, 0, 0.6, 0.8]", "0, 0, 0.6, 0.9]");
  const std::string what = readError();
  EXPECT_EQ(what.rfind(yamlPath() + ":13: ", 0), 0u) << what;
  EXPECT_TRUE(contains(what, "quaternion")) << what;
  EXPECT_TRUE(contains(what, "mug")) << what;
}

TEST_F(CaptureBadInput, WrongNumberOfPoses) {
  replaceOnce(yaml_, ", [0.2, 0.0, 0.05, 0, 0, 0.6, 0.8]]", "]");
  const std::string what = readError();
  EXPECT_EQ(what.rfind(yamlPath() + ":13: ", 0), 0u) << what;
  EXPECT_TRUE(contains(what, "1 poses for 2 states")) << what;
}

}  // namespace
}  // namespace tactex
