// Stanford scan lists: the README's convention (p_common = R(q)^T p + t), CRLF lines, the camera
// line skipped, and malformed lists as one-line errors naming the line.

#include <tactex/models/scan_conf.hpp>

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace tactex {
namespace {

TEST(ScanConf, ReadsPosesWithTheTransposedQuaternionConvention) {
  const std::string path = test::scratchFolder("scan_conf") + "/bun.conf";
  // 90 degrees about y: q = (0, sin 45, 0, cos 45).
  const double s = std::sqrt(0.5);
  test::writeText(path, "camera 0 0 -0.7 0 1 0 0\r\nbmesh a.ply 0 0 0 0 0 0 1\r\nbmesh b.ply 0.1 0.2 0.3 0 " + std::to_string(s) +
                            " 0 " + std::to_string(s) + "\r\n");
  const std::vector<ConfScan> scans = readScanConf(path);
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].file, "a.ply");
  EXPECT_TRUE(scans[0].T_conf_scan.isApprox(Isometry3::Identity()));
  EXPECT_EQ(scans[1].file, "b.ply");
  // R(q) maps x to -z; its transpose maps x to +z.
  EXPECT_TRUE((scans[1].T_conf_scan.linear() * Vec3::UnitX()).isApprox(Vec3::UnitZ(), 1e-5));
  EXPECT_TRUE(scans[1].T_conf_scan.translation().isApprox(Vec3(0.1, 0.2, 0.3)));
}

TEST(ScanConf, MalformedListsNameTheLine) {
  const std::string folder = test::scratchFolder("scan_conf_bad");
  const auto errorOf = [&](const std::string& text) {
    test::writeText(folder + "/bun.conf", text);
    return test::inputError([&] { readScanConf(folder + "/bun.conf"); });
  };
  EXPECT_NE(errorOf("bmesh a.ply 0 0 0 0 0 0\n").find("bun.conf:1: a bmesh line needs"), std::string::npos);
  EXPECT_NE(errorOf("bmesh a.ply 0 0 0 0 0 0 2\n").find("bun.conf:1: the quaternion is not of unit length"), std::string::npos);
  EXPECT_NE(errorOf("bmesh a.ply 0 0 0 0 0 0 1\nbmesh a.ply 0 0 0 0 0 0 1\n").find("bun.conf:2: a.ply is listed twice"),
            std::string::npos);
  EXPECT_NE(errorOf("mesh a.ply\n").find("bun.conf:1: unknown line kind 'mesh'"), std::string::npos);
  EXPECT_NE(errorOf("camera 0 0 0 0 0 0 1\n").find("lists no scan"), std::string::npos);
  EXPECT_NE(test::inputError([&] { readScanConf(folder + "/missing.conf"); }).find("missing.conf: cannot open"), std::string::npos);
}

}  // namespace
}  // namespace tactex
