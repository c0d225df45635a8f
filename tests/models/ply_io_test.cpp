// writePointsPly: the header names what follows, the binary body holds exactly the points, normals
// and colours given; mismatched counts throw; an unwritable path is an InputError naming it.

#include <tactex/models/error.hpp>
#include <tactex/models/ply_io.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace tactex {
namespace {

std::string readAll(const fs::path& path) { return test::readText(path.string()); }

TEST(PlyIo, PointsNormalsAndColoursRoundTripThroughTheBinaryBody) {
  const fs::path dir = test::scratchFolder("ply");
  const std::vector<Eigen::Vector3f> points = {{0.1f, -0.2f, 1.5f}, {0.0f, 0.0f, 0.0f}};
  const std::vector<Eigen::Vector3f> normals = {{0.0f, 0.0f, -1.0f}, Eigen::Vector3f::Constant(NAN)};
  const std::vector<Rgb8> colors = {{255, 0, 10}, {1, 2, 3}};
  writePointsPly((dir / "m.ply").string(), points, normals, colors);
  const std::string text = readAll(dir / "m.ply");
  const size_t body = text.find("end_header\n");
  ASSERT_NE(body, std::string::npos);
  const std::string header = text.substr(0, body);
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(header.find("element vertex 2"), std::string::npos);
  EXPECT_NE(header.find("property float nx"), std::string::npos);
  EXPECT_NE(header.find("property uchar red"), std::string::npos);
  const char* data = text.data() + body + std::strlen("end_header\n");
  ASSERT_EQ(text.size() - (body + std::strlen("end_header\n")), 2u * 27u);  // 3 + 3 floats, 3 bytes
  float v[6];
  std::memcpy(v, data, sizeof v);
  EXPECT_FLOAT_EQ(v[0], 0.1f);
  EXPECT_FLOAT_EQ(v[2], 1.5f);
  EXPECT_FLOAT_EQ(v[5], -1.0f);
  EXPECT_EQ(static_cast<unsigned char>(data[24]), 255u);
  std::memcpy(v, data + 27, sizeof v);
  EXPECT_FLOAT_EQ(v[3], 0.0f) << "a NaN normal is written as 0 0 0";
  EXPECT_EQ(static_cast<unsigned char>(data[27 + 26]), 3u);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1) << "no temporary left";
}

TEST(PlyIo, ReadBackWhatWasWrittenAndAsciiFilesWithOtherProperties) {
  const fs::path dir = test::scratchFolder("ply_read");
  const std::vector<Eigen::Vector3f> points = {{0.1f, -0.2f, 1.5f}, {0.0f, 0.25f, 0.0f}};
  const std::vector<Eigen::Vector3f> normals = {{0.0f, 0.0f, -1.0f}, {1.0f, 0.0f, 0.0f}};
  const std::vector<Rgb8> colors = {{255, 0, 10}, {1, 2, 3}};
  writePointsPly((dir / "m.ply").string(), points, normals, colors);
  const PlyPoints back = readPointsPly((dir / "m.ply").string());
  EXPECT_EQ(back.points, points);
  EXPECT_EQ(back.normals, normals);
  EXPECT_EQ(back.colors, colors);
  writePointsPly((dir / "p.ply").string(), points);
  const PlyPoints bare = readPointsPly((dir / "p.ply").string());
  EXPECT_EQ(bare.points, points);
  EXPECT_TRUE(bare.normals.empty());
  EXPECT_TRUE(bare.colors.empty());
  // The Stanford scans' shape: ASCII, CRLF, extra properties, a face element after the vertices.
  {
    std::ofstream out(dir / "scan.ply", std::ios::binary);
    out << "ply\r\nformat ascii 1.0\r\nobj_info num_cols 512\r\nelement vertex 2\r\nproperty float x\r\n"
           "property float y\r\nproperty float z\r\nproperty float confidence\r\nelement range_grid 4\r\n"
           "property list uchar int vertex_indices\r\nend_header\r\n"
           "-0.06 0.12 -0.01 0.5\r\n0.02 0.03 0.04 1\r\n";
  }
  const PlyPoints scan = readPointsPly((dir / "scan.ply").string());
  ASSERT_EQ(scan.points.size(), 2u);
  EXPECT_FLOAT_EQ(scan.points[0].y(), 0.12f);
  EXPECT_FLOAT_EQ(scan.points[1].z(), 0.04f);
  // Bad input names the file and the problem.
  const auto message = [](const std::string& path) {
    try {
      readPointsPly(path);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message((dir / "missing.ply").string()).find("missing.ply"), std::string::npos);
  {
    std::ofstream out(dir / "short.ply", std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
           "property float z\nend_header\n" << std::string(12, '\0');
  }
  EXPECT_NE(message((dir / "short.ply").string()).find("truncated"), std::string::npos);
  {
    std::ofstream out(dir / "noz.ply");
    out << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n";
  }
  EXPECT_NE(message((dir / "noz.ply").string()).find("'z'"), std::string::npos);
}

TEST(PlyIo, PointsOnlyAndMisuse) {
  const fs::path dir = test::scratchFolder("ply_only");
  writePointsPly((dir / "p.ply").string(), {{1.0f, 2.0f, 3.0f}});
  const std::string text = readAll(dir / "p.ply");
  EXPECT_EQ(text.find("property float nx"), std::string::npos);
  EXPECT_EQ(text.size() - (text.find("end_header\n") + std::strlen("end_header\n")), 12u);
  EXPECT_THROW(writePointsPly((dir / "q.ply").string(), {{1.0f, 2.0f, 3.0f}}, {}, {Rgb8{}, Rgb8{}}), std::invalid_argument);
  try {
    writePointsPly((dir / "no" / "such" / "folder" / "r.ply").string(), {{1.0f, 2.0f, 3.0f}});
    FAIL() << "an unwritable path must throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("r.ply"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tactex
