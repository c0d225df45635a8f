// PCD reader on small synthetic files: ascii, binary and binary_compressed (LZF, field by field)
// give the same 3 x 2 cloud; every defect is a one-line InputError naming the file.

#include <tactex/models/error.hpp>
#include <tactex/models/pcd_io.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace tactex {
namespace {

struct P {
  float x, y, z;
  std::uint32_t rgb;
};

const float kNan = std::numeric_limits<float>::quiet_NaN();

// 3 x 2 organized, point 4 missing (NaN).
const std::vector<P>& points() {
  static const std::vector<P> p = {{0.1f, -0.2f, 0.5f, 0xff0000u}, {0.2f, -0.2f, 0.6f, 0x00ff00u},
                                   {0.3f, -0.2f, 0.7f, 0x0000ffu}, {0.1f, 0.2f, 1.5f, 0x102030u},
                                   {kNan, kNan, kNan, 0u},         {0.3f, 0.2f, 2.0f, 0xff80407fu}};
  return p;
}

std::string header(const std::string& data, const std::string& fields = "x y z rgb", const std::string& size = "4 4 4 4",
                   const std::string& type = "F F F U", const std::string& count = "1 1 1 1", int width = 3,
                   int height = 2, int npoints = 6) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + size +
         "\nTYPE " + type + "\nCOUNT " + count + "\nWIDTH " + std::to_string(width) + "\nHEIGHT " +
         std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(npoints) + "\nDATA " + data +
         "\n";
}

template <typename T>
void put(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

std::string asciiBody() {
  std::string s;
  for (const auto& p : points()) {
    if (std::isnan(p.x)) s += "nan nan nan 0\n";
    else s += std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + " " + std::to_string(p.rgb) + "\n";
  }
  return s;
}

std::string binaryBody() {
  std::string s;
  for (const auto& p : points()) {
    put(s, p.x);
    put(s, p.y);
    put(s, p.z);
    put(s, p.rgb);
  }
  return s;
}

// Field by field, as PCL stores binary_compressed data.
std::string soaBody() {
  std::string s;
  for (const auto& p : points()) put(s, p.x);
  for (const auto& p : points()) put(s, p.y);
  for (const auto& p : points()) put(s, p.z);
  for (const auto& p : points()) put(s, p.rgb);
  return s;
}

// Valid LZF made only of literal runs (ctrl = run length - 1, at most 32 bytes a run).
std::string lzfLiterals(const std::string& raw) {
  std::string out;
  for (std::size_t i = 0; i < raw.size(); i += 32) {
    const std::size_t len = std::min<std::size_t>(32, raw.size() - i);
    out += static_cast<char>(len - 1);
    out += raw.substr(i, len);
  }
  return out;
}

std::string compressedBlock(const std::string& lzf, std::uint32_t uncompressed) {
  std::string s;
  put(s, static_cast<std::uint32_t>(lzf.size()));
  put(s, uncompressed);
  return s + lzf;
}

void expectReference(const OrganizedCloud& c, bool colours = true) {
  ASSERT_EQ(c.width, 3);
  ASSERT_EQ(c.height, 2);
  ASSERT_EQ(c.points.size(), 6u);
  EXPECT_EQ(c.frame, OrganizedCloud::Frame::kCamera);
  ASSERT_EQ(c.colors.size(), colours ? 6u : 0u);
  EXPECT_EQ(c.finiteCount(), 5u);
  for (std::size_t i = 0; i < 6; ++i) {
    const P& p = points()[i];
    if (std::isnan(p.x)) {
      EXPECT_TRUE(c.points[i].array().isNaN().all()) << i;
      continue;
    }
    EXPECT_NEAR(c.points[i].x(), p.x, 1e-6) << i;
    EXPECT_NEAR(c.points[i].y(), p.y, 1e-6) << i;
    EXPECT_NEAR(c.points[i].z(), p.z, 1e-6) << i;
    if (colours) {
      EXPECT_EQ(c.colors[i].r, (p.rgb >> 16) & 0xff) << i;
      EXPECT_EQ(c.colors[i].g, (p.rgb >> 8) & 0xff) << i;
      EXPECT_EQ(c.colors[i].b, p.rgb & 0xff) << i;
    }
  }
  EXPECT_NEAR(c.at(2, 1).z(), 2.0f, 1e-6);
}

std::string write(const std::string& name, const std::string& text) {
  const std::string path = test::scratchFolder("pcd") + "/" + name;
  test::writeText(path, text);
  return path;
}

// The InputError of reading `text` as a file; checks it names the file and mentions `expected`.
void expectError(const std::string& text, const std::string& expected) {
  const std::string path = write("bad.pcd", text);
  const std::string what = test::inputError([&] { readPcd(path); });
  EXPECT_NE(what.find(path), std::string::npos) << what;
  EXPECT_NE(what.find(expected), std::string::npos) << what;
}

TEST(PcdIo, AsciiOrganizedWithRgbAndNan) {
  expectReference(readPcd(write("a.pcd", header("ascii") + asciiBody())));
}

TEST(PcdIo, AsciiFloatPackedRgbAndCrlf) {
  std::string body;
  for (const auto& p : points()) {
    const std::uint32_t rgb = p.rgb & 0xffffffu;  // alpha 0xff would make the float a NaN
    float packed;
    std::memcpy(&packed, &rgb, sizeof packed);
    char line[200];
    std::snprintf(line, sizeof line, "%.9g %.9g %.9g %.9g\r\n", static_cast<double>(p.x), static_cast<double>(p.y),
                  static_cast<double>(p.z), static_cast<double>(packed));
    body += line;
  }
  std::string h = header("ascii", "x y z rgb", "4 4 4 4", "F F F F");
  std::string crlf;
  for (char ch : h) {
    if (ch == '\n') crlf += '\r';
    crlf += ch;
  }
  expectReference(readPcd(write("f.pcd", crlf + body)));
}

TEST(PcdIo, Binary) { expectReference(readPcd(write("b.pcd", header("binary") + binaryBody()))); }

TEST(PcdIo, BinaryCompressedFieldByField) {
  const std::string raw = soaBody();
  expectReference(readPcd(
      write("c.pcd", header("binary_compressed") + compressedBlock(lzfLiterals(raw), static_cast<std::uint32_t>(raw.size())))));
}

TEST(PcdIo, LzfBackReferences) {
  // 5 literal bytes "abcab", then a back-reference of length 9 at distance 3 ("cab" repeated, overlapping)
  // and a long one (len field 7 + extra byte): expands into 24 bytes = 6 floats (x, y, z of 2 points).
  std::string lzf;
  lzf += static_cast<char>(4);
  lzf += "abcab";
  lzf += static_cast<char>((7 << 5) | 0);  // length 7 + extra + 2
  lzf += static_cast<char>(1);             // extra: total length 10
  lzf += static_cast<char>(2);             // distance 3
  lzf += static_cast<char>((7 << 5) | 0);
  lzf += static_cast<char>(0);  // length 9
  lzf += static_cast<char>(2);  // distance 3
  // 5 + 10 + 9 = 24 bytes: "abcab" + "cabcabcabc" + "abcabcabc"
  const std::string expected = "abcabcabcabcabcabcabcabc";
  const std::string path = write("lzf.pcd", header("binary_compressed", "x y z", "4 4 4", "F F F", "1 1 1", 2, 1, 2) +
                                                compressedBlock(lzf, 24));
  const OrganizedCloud c = readPcd(path);
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_TRUE(c.colors.empty());
  EXPECT_EQ(c.height, 1);
  float v[6];
  std::memcpy(v, expected.data(), sizeof v);
  // Field by field: x of both points, then y, then z.
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(c.points[static_cast<std::size_t>(i)].x(), v[i]);
    EXPECT_EQ(c.points[static_cast<std::size_t>(i)].y(), v[2 + i]);
    EXPECT_EQ(c.points[static_cast<std::size_t>(i)].z(), v[4 + i]);
  }
}

TEST(PcdIo, SkipsOtherFieldsAndReadsDoublesAndVersion05) {
  // v0.5 header without COUNT/VIEWPOINT; extra fields: normal (F4 x3 via COUNT is not possible
  // without COUNT, so separate), an 8-byte double intensity, a one-byte label; x y z as float64.
  std::string text =
      "VERSION .5\nFIELDS intensity x y z label rgba\nSIZE 8 8 8 8 1 4\nTYPE F F F F U U\nWIDTH 6\nHEIGHT 1\n"
      "POINTS 6\nDATA binary\n";
  for (const auto& p : points()) {
    put(text, 42.0);
    put(text, static_cast<double>(p.x));
    put(text, static_cast<double>(p.y));
    put(text, static_cast<double>(p.z));
    put(text, static_cast<std::uint8_t>(7));
    put(text, p.rgb);
  }
  const OrganizedCloud c = readPcd(write("d.pcd", text));
  EXPECT_EQ(c.width, 6);
  EXPECT_EQ(c.height, 1);
  ASSERT_EQ(c.colors.size(), 6u);
  EXPECT_EQ(c.finiteCount(), 5u);
  EXPECT_NEAR(c.points[5].z(), 2.0f, 1e-6);
  EXPECT_EQ(c.colors[5], (Rgb8{0x80, 0x40, 0x7f}));
}

TEST(PcdIo, SkipsMultiCountFieldsInAsciiAndCompressed) {
  // A COUNT 3 field in front of x y z.
  std::string ascii = header("ascii", "normal x y z", "4 4 4 4", "F F F F", "3 1 1 1", 2, 1, 2) +
                      "9 9 9 1 2 3\n\n9 9 9 4 5 inf\n";
  const OrganizedCloud a = readPcd(write("e.pcd", ascii));
  ASSERT_EQ(a.points.size(), 2u);
  EXPECT_EQ(a.points[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_TRUE(a.points[1].array().isNaN().all());  // non-finite z: the whole point is NaN

  std::string raw;
  for (int i = 0; i < 6; ++i) put(raw, 9.0f);  // normal of 2 points (3 floats each)
  put(raw, 1.0f);
  put(raw, 4.0f);
  put(raw, 2.0f);
  put(raw, 5.0f);
  put(raw, 3.0f);
  put(raw, 6.0f);
  const OrganizedCloud c =
      readPcd(write("g.pcd", header("binary_compressed", "normal x y z", "4 4 4 4", "F F F F", "3 1 1 1", 2, 1, 2) +
                                 compressedBlock(lzfLiterals(raw), static_cast<std::uint32_t>(raw.size()))));
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_EQ(c.points[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(c.points[1], Eigen::Vector3f(4, 5, 6));
}

TEST(PcdIo, MissingFile) {
  const std::string path = test::scratchFolder("pcd") + "/none.pcd";
  const std::string what = test::inputError([&] { readPcd(path); });
  EXPECT_NE(what.find(path), std::string::npos) << what;
  EXPECT_NE(what.find("not found"), std::string::npos) << what;
}

TEST(PcdIo, BadHeaderLines) {
  expectError("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nBOGUS 1\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
              "unknown keyword 'BOGUS'");
  expectError(header("ascii", "x y z", "4 4", "F F F", "1 1 1", 1, 1, 1) + "1 2 3\n", "SIZE has 2 entries");
  expectError(header("ascii", "x y z", "4 4 3", "F F F", "1 1 1", 1, 1, 1) + "1 2 3\n", "SIZE '3'");
  expectError(header("ascii", "x y z", "4 4 4", "F F Q", "1 1 1", 1, 1, 1) + "1 2 3\n", "TYPE 'Q'");
  expectError(header("ascii", "x y z", "4 4 4", "F F F", "1 0 1", 1, 1, 1) + "1 2 3\n", "COUNT '0'");
  expectError("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH -1\nPOINTS 1\nDATA ascii\n1 2 3\n", "WIDTH");
  expectError("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nVIEWPOINT 0 0 0\nDATA ascii\n1 2 3\n",
              "VIEWPOINT");
  expectError(header("lzma", "x y z", "4 4 4", "F F F", "1 1 1", 1, 1, 1) + "1 2 3\n", "unknown DATA 'lzma'");
  expectError("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\n", "no DATA line");
  expectError("VERSION 0.7\nFIELDS x y z\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n", "no SIZE line");
  expectError("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nDATA ascii\n1 2 3\n", "no WIDTH line");
  expectError("", "no DATA line");
}

TEST(PcdIo, MissingCoordinate) {
  expectError(header("ascii", "x y rgb", "4 4 4", "F F U", "1 1 1", 1, 1, 1) + "1 2 3\n", "lacks x, y or z");
}

TEST(PcdIo, PointsMismatch) {
  expectError(header("ascii", "x y z rgb", "4 4 4 4", "F F F U", "1 1 1 1", 3, 2, 5) + asciiBody(),
              "POINTS 5 != WIDTH * HEIGHT 3 * 2");
}

TEST(PcdIo, UnsupportedCoordinateType) {
  expectError(header("ascii", "x y z", "4 4 4", "F U F", "1 1 1", 1, 1, 1) + "1 2 3\n", "field y has unsupported");
  expectError(header("ascii", "x y z", "4 4 2", "F F F", "1 1 1", 1, 1, 1) + "1 2 3\n", "field z has unsupported");
  expectError(header("ascii", "x y z", "4 4 4", "F F F", "2 1 1", 1, 1, 1) + "1 1 2 3\n", "field x has unsupported");
  expectError(header("ascii", "x y z rgb", "4 4 4 2", "F F F U", "1 1 1 1", 1, 1, 1) + "1 2 3 4\n",
              "field rgb has unsupported");
}

TEST(PcdIo, TruncatedData) {
  const std::string bin = binaryBody();
  expectError(header("binary") + bin.substr(0, bin.size() - 1), "truncated data");
  std::string ascii = asciiBody();
  ascii = ascii.substr(0, ascii.rfind('\n', ascii.size() - 2) + 1);  // drop the last line
  expectError(header("ascii") + ascii, "truncated data");
  expectError(header("ascii") + "1 2 3\n", "data line 1 has 3 values, 4 expected");
  expectError(header("ascii") + "1 2 zz 4\n", "'zz' is not a number");
  const std::string raw = soaBody();
  const std::string block = compressedBlock(lzfLiterals(raw), static_cast<std::uint32_t>(raw.size()));
  expectError(header("binary_compressed") + block.substr(0, block.size() - 1), "truncated data");
  expectError(header("binary_compressed") + block.substr(0, 5), "truncated data");
}

TEST(PcdIo, CorruptLzf) {
  const std::string raw = soaBody();
  const std::string lzf = lzfLiterals(raw);
  const auto n = static_cast<std::uint32_t>(raw.size());
  // Uncompressed size not matching the points.
  expectError(header("binary_compressed") + compressedBlock(lzf, n + 4), "corrupt compressed data");
  // A stream that decompresses into fewer bytes than announced.
  expectError(header("binary_compressed") + compressedBlock(lzf.substr(0, lzf.size() - 33), n), "corrupt compressed data");
  // A literal run that leaves the input.
  expectError(header("binary_compressed") + compressedBlock(lzf.substr(0, lzf.size() - 1), n), "corrupt compressed data");
  // A back-reference before the start of the output.
  std::string bad = lzf;
  bad[0] = static_cast<char>((1 << 5) | 0);
  bad[1] = static_cast<char>(5);
  expectError(header("binary_compressed") + compressedBlock(bad, n), "corrupt compressed data");
  // A back-reference writing past the end of the output.
  std::string over = lzfLiterals(raw.substr(0, raw.size() - 4));
  over += static_cast<char>((7 << 5) | 0);
  over += static_cast<char>(20);
  over += static_cast<char>(0);
  expectError(header("binary_compressed") + compressedBlock(over, n), "corrupt compressed data");
}

}  // namespace
}  // namespace tactex
