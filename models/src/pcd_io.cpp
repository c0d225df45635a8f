#include <tactex/models/error.hpp>
#include <tactex/models/pcd_io.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;

namespace tactex {

namespace {

struct Field {
  std::string name;
  std::size_t size = 0;
  char type = 0;
  std::size_t count = 1;
  std::size_t offset = 0;  // byte offset inside one point (binary) / first token index (ascii)
  std::size_t token = 0;
};

enum class DataKind { kAscii, kBinary, kBinaryCompressed };

struct Header {
  std::vector<Field> fields;
  bool have_size = false, have_type = false, have_count = false;
  bool have_width = false, have_height = false, have_points = false;
  std::uint64_t width = 0, height = 1, points = 0;
  DataKind data = DataKind::kAscii;
  std::size_t data_offset = 0;  // first byte after the DATA line
};

std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  std::string w;
  while (in >> w) out.push_back(w);
  return out;
}

bool parseUnsigned(const std::string& s, std::uint64_t& value) {
  const char* end = s.data() + s.size();
  const auto result = std::from_chars(s.data(), end, value);
  return result.ec == std::errc() && result.ptr == end;
}

bool parseDouble(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  (void)std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

[[noreturn]] void badLine(const std::string& path, std::size_t number, const std::string& why) {
  throw InputError(path, "bad header line " + std::to_string(number) + ": " + why);
}

Header parseHeader(const std::string& path, const std::string& bytes) {
  Header h;
  std::size_t pos = 0;
  std::size_t number = 0;
  bool have_fields = false;
  while (true) {
    if (pos >= bytes.size()) throw InputError(path, "header has no DATA line");
    std::size_t eol = bytes.find('\n', pos);
    const std::size_t next = eol == std::string::npos ? bytes.size() : eol + 1;
    if (eol == std::string::npos) eol = bytes.size();
    std::string line = bytes.substr(pos, eol - pos);
    pos = next;
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto w = words(line);
    if (w.empty() || w[0][0] == '#') continue;
    const std::string& key = w[0];
    const std::size_t n = w.size() - 1;
    auto needFields = [&] {
      if (!have_fields) badLine(path, number, key + " before FIELDS");
      if (n != h.fields.size())
        badLine(path, number, key + " has " + std::to_string(n) + " entries for " +
                                  std::to_string(h.fields.size()) + " fields");
    };
    auto oneNumber = [&](std::uint64_t& value) {
      if (n != 1 || !parseUnsigned(w[1], value)) badLine(path, number, key + " needs one non-negative integer");
    };
    if (key == "VERSION") {
      if (n != 1 || !parseDouble(w[1])) badLine(path, number, "VERSION needs one number");
    } else if (key == "FIELDS" || key == "COLUMNS") {
      if (n == 0) badLine(path, number, "FIELDS is empty");
      if (have_fields) badLine(path, number, "second FIELDS line");
      have_fields = true;
      for (std::size_t i = 1; i <= n; ++i) h.fields.push_back(Field{w[i], 0, 0, 1, 0, 0});
    } else if (key == "SIZE") {
      needFields();
      h.have_size = true;
      for (std::size_t i = 0; i < n; ++i) {
        std::uint64_t v = 0;
        if (!parseUnsigned(w[i + 1], v) || (v != 1 && v != 2 && v != 4 && v != 8))
          badLine(path, number, "SIZE '" + w[i + 1] + "' is not 1, 2, 4 or 8");
        h.fields[i].size = static_cast<std::size_t>(v);
      }
    } else if (key == "TYPE") {
      needFields();
      h.have_type = true;
      for (std::size_t i = 0; i < n; ++i) {
        if (w[i + 1].size() != 1 || (w[i + 1][0] != 'F' && w[i + 1][0] != 'U' && w[i + 1][0] != 'I'))
          badLine(path, number, "TYPE '" + w[i + 1] + "' is not F, U or I");
        h.fields[i].type = w[i + 1][0];
      }
    } else if (key == "COUNT") {
      needFields();
      h.have_count = true;
      for (std::size_t i = 0; i < n; ++i) {
        std::uint64_t v = 0;
        if (!parseUnsigned(w[i + 1], v) || v == 0 || v > 1000000)
          badLine(path, number, "COUNT '" + w[i + 1] + "' is not a positive integer");
        h.fields[i].count = static_cast<std::size_t>(v);
      }
    } else if (key == "WIDTH") {
      oneNumber(h.width);
      h.have_width = true;
    } else if (key == "HEIGHT") {
      oneNumber(h.height);
      h.have_height = true;
    } else if (key == "POINTS") {
      oneNumber(h.points);
      h.have_points = true;
    } else if (key == "VIEWPOINT") {
      if (n != 7) badLine(path, number, "VIEWPOINT needs 7 numbers");
      for (std::size_t i = 1; i <= n; ++i)
        if (!parseDouble(w[i])) badLine(path, number, "VIEWPOINT value '" + w[i] + "' is not a number");
    } else if (key == "DATA") {
      if (n != 1) badLine(path, number, "DATA needs one of ascii, binary, binary_compressed");
      if (w[1] == "ascii") h.data = DataKind::kAscii;
      else if (w[1] == "binary") h.data = DataKind::kBinary;
      else if (w[1] == "binary_compressed") h.data = DataKind::kBinaryCompressed;
      else badLine(path, number, "unknown DATA '" + w[1] + "'");
      h.data_offset = pos;
      break;
    } else {
      badLine(path, number, "unknown keyword '" + key + "'");
    }
  }
  if (!have_fields) throw InputError(path, "header has no FIELDS line");
  if (!h.have_size) throw InputError(path, "header has no SIZE line");
  if (!h.have_type) throw InputError(path, "header has no TYPE line");
  if (!h.have_width) throw InputError(path, "header has no WIDTH line");
  const std::uint64_t limit = std::uint64_t{1} << 32;
  if (h.width >= limit || h.height >= limit) throw InputError(path, "WIDTH or HEIGHT is too large");
  if (h.height == 0) throw InputError(path, "HEIGHT is 0");
  const std::uint64_t expected = h.width * h.height;
  if (!h.have_points) h.points = expected;
  if (h.points != expected)
    throw InputError(path, "POINTS " + std::to_string(h.points) + " != WIDTH * HEIGHT " +
                               std::to_string(h.width) + " * " + std::to_string(h.height));
  std::size_t offset = 0, token = 0;
  for (auto& f : h.fields) {
    f.offset = offset;
    f.token = token;
    offset += f.size * f.count;
    token += f.count;
  }
  return h;
}

/// LZF decompression (liblzf format). Returns the number of bytes written, or SIZE_MAX when the
/// input is corrupt (a run or back-reference leaving the input or the output).
std::size_t lzfDecompress(const unsigned char* in, std::size_t in_size, unsigned char* out, std::size_t out_size) {
  constexpr std::size_t kCorrupt = std::numeric_limits<std::size_t>::max();
  std::size_t ip = 0, op = 0;
  while (ip < in_size) {
    const std::size_t ctrl = in[ip++];
    if (ctrl < 32) {
      const std::size_t len = ctrl + 1;
      if (len > in_size - ip || len > out_size - op) return kCorrupt;
      std::memcpy(out + op, in + ip, len);
      ip += len;
      op += len;
    } else {
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in_size) return kCorrupt;
        len += in[ip++];
      }
      if (ip >= in_size) return kCorrupt;
      const std::size_t back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
      if (back > op) return kCorrupt;
      len += 2;
      if (len > out_size - op) return kCorrupt;
      std::size_t ref = op - back;
      for (std::size_t i = 0; i < len; ++i) out[op++] = out[ref++];  // may overlap: byte by byte
    }
  }
  return op;
}

template <typename T>
T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

float coordinate(const Field& f, const unsigned char* p) {
  return f.size == 4 ? load<float>(p) : static_cast<float>(load<double>(p));
}

Rgb8 unpack(std::uint32_t v) {
  return Rgb8{static_cast<std::uint8_t>((v >> 16) & 0xff), static_cast<std::uint8_t>((v >> 8) & 0xff),
              static_cast<std::uint8_t>(v & 0xff)};
}

std::string readAll(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path, "point cloud file not found");
  if (!fs::is_regular_file(path)) throw InputError(path, "point cloud path is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open point cloud file");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path, "cannot read point cloud file");
  return bytes;
}

void setPoint(OrganizedCloud& cloud, std::size_t i, float x, float y, float z) {
  if (std::isfinite(x) && std::isfinite(y) && std::isfinite(z)) cloud.points[i] = Eigen::Vector3f(x, y, z);
}

}  // namespace

OrganizedCloud readPcd(const std::string& path) {
  const std::string bytes = readAll(path);
  const Header h = parseHeader(path, bytes);

  const Field* fx = nullptr;
  const Field* fy = nullptr;
  const Field* fz = nullptr;
  const Field* fc = nullptr;
  for (const auto& f : h.fields) {
    if (f.name == "x" && fx == nullptr) fx = &f;
    else if (f.name == "y" && fy == nullptr) fy = &f;
    else if (f.name == "z" && fz == nullptr) fz = &f;
    else if ((f.name == "rgb" || f.name == "rgba") && fc == nullptr) fc = &f;
  }
  if (fx == nullptr || fy == nullptr || fz == nullptr) throw InputError(path, "FIELDS lacks x, y or z");
  for (const Field* f : {fx, fy, fz})
    if (f->type != 'F' || (f->size != 4 && f->size != 8) || f->count != 1)
      throw InputError(path, "field " + f->name + " has unsupported TYPE " + std::string(1, f->type) + " SIZE " +
                                 std::to_string(f->size) + " COUNT " + std::to_string(f->count) +
                                 " (needs F 4 or F 8, COUNT 1)");
  if (fc != nullptr && (fc->size != 4 || fc->count != 1))
    throw InputError(path, "field " + fc->name + " has unsupported SIZE " + std::to_string(fc->size) +
                               " COUNT " + std::to_string(fc->count) + " (needs SIZE 4, COUNT 1)");

  const std::size_t n = static_cast<std::size_t>(h.points);
  std::size_t stride = 0, tokens = 0;
  for (const auto& f : h.fields) {
    stride += f.size * f.count;
    tokens += f.count;
  }
  const std::size_t available = bytes.size() - h.data_offset;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data()) + h.data_offset;

  // Check sizes before allocating so a bogus header cannot ask for gigabytes.
  std::vector<unsigned char> decompressed;
  if (h.data == DataKind::kAscii) {
    if (n > available) throw InputError(path, "truncated data: " + std::to_string(n) + " points expected");
  } else if (h.data == DataKind::kBinary) {
    if (n > available / stride || n * stride > available)
      throw InputError(path, "truncated data: " + std::to_string(n * stride) + " bytes expected, " +
                                 std::to_string(available) + " found");
  } else {
    if (available < 8) throw InputError(path, "truncated data: no compressed-size header");
    const std::size_t compressed = load<std::uint32_t>(data);
    const std::size_t uncompressed = load<std::uint32_t>(data + 4);
    if (compressed > available - 8)
      throw InputError(path, "truncated data: " + std::to_string(compressed) + " compressed bytes expected, " +
                                 std::to_string(available - 8) + " found");
    if (n > std::numeric_limits<std::uint32_t>::max() / stride || uncompressed != n * stride)
      throw InputError(path, "corrupt compressed data: uncompressed size " + std::to_string(uncompressed) +
                                 " != " + std::to_string(n) + " points * " + std::to_string(stride) + " bytes");
    // LZF expands at most 264 bytes per 3 input bytes.
    if (uncompressed > compressed * 88 + 8)
      throw InputError(path, "corrupt compressed data: uncompressed size " + std::to_string(uncompressed) +
                                 " is impossible for " + std::to_string(compressed) + " compressed bytes");
    decompressed.resize(uncompressed);
    const std::size_t got = lzfDecompress(data + 8, compressed, decompressed.data(), decompressed.size());
    if (got != uncompressed)
      throw InputError(path, got == std::numeric_limits<std::size_t>::max()
                                 ? std::string("corrupt compressed data: LZF stream is invalid")
                                 : "corrupt compressed data: LZF gave " + std::to_string(got) + " bytes, " +
                                       std::to_string(uncompressed) + " expected");
  }

  OrganizedCloud cloud;
  cloud.width = static_cast<int>(h.width);
  cloud.height = static_cast<int>(h.height);
  cloud.frame = OrganizedCloud::Frame::kCamera;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.points.assign(n, Eigen::Vector3f(nan, nan, nan));
  if (fc != nullptr) cloud.colors.assign(n, Rgb8{});

  if (h.data == DataKind::kBinary) {
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned char* p = data + i * stride;
      setPoint(cloud, i, coordinate(*fx, p + fx->offset), coordinate(*fy, p + fy->offset),
               coordinate(*fz, p + fz->offset));
      if (fc != nullptr) cloud.colors[i] = unpack(load<std::uint32_t>(p + fc->offset));
    }
  } else if (h.data == DataKind::kBinaryCompressed) {
    // Field by field: all values of the first field, then all of the second, ...
    const unsigned char* d = decompressed.data();
    auto at = [&](const Field& f, std::size_t i) { return d + f.offset * n + i * f.size * f.count; };
    for (std::size_t i = 0; i < n; ++i) {
      setPoint(cloud, i, coordinate(*fx, at(*fx, i)), coordinate(*fy, at(*fy, i)), coordinate(*fz, at(*fz, i)));
      if (fc != nullptr) cloud.colors[i] = unpack(load<std::uint32_t>(at(*fc, i)));
    }
  } else {
    const std::string text = bytes.substr(h.data_offset);
    std::size_t pos = 0, line_number = 0, i = 0;
    std::vector<std::string> w;
    auto number = [&](const Field& f) -> std::string {
      return "data line " + std::to_string(line_number) + ": field " + f.name;
    };
    while (i < n) {
      if (pos >= text.size())
        throw InputError(path, "truncated data: " + std::to_string(n) + " points expected, " + std::to_string(i) +
                                   " found");
      std::size_t eol = text.find('\n', pos);
      if (eol == std::string::npos) eol = text.size();
      w = words(text.substr(pos, eol - pos));
      pos = eol + 1;
      ++line_number;
      if (w.empty()) continue;
      if (w.size() < tokens)
        throw InputError(path, "data line " + std::to_string(line_number) + " has " + std::to_string(w.size()) +
                                   " values, " + std::to_string(tokens) + " expected");
      auto real = [&](const Field& f) {
        const std::string& s = w[f.token];
        char* end = nullptr;
        const float v = std::strtof(s.c_str(), &end);
        if (end != s.c_str() + s.size()) throw InputError(path, number(f) + " '" + s + "' is not a number");
        return v;
      };
      setPoint(cloud, i, real(*fx), real(*fy), real(*fz));
      if (fc != nullptr) {
        const std::string& s = w[fc->token];
        std::uint32_t packed = 0;
        if (fc->type == 'F') {
          const float v = real(*fc);
          std::memcpy(&packed, &v, sizeof packed);
        } else {
          std::int64_t v = 0;
          const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
          if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v < std::numeric_limits<std::int32_t>::min() ||
              v > std::numeric_limits<std::uint32_t>::max())
            throw InputError(path, number(*fc) + " '" + s + "' is not a 32-bit integer");
          packed = static_cast<std::uint32_t>(v);
        }
        cloud.colors[i] = unpack(packed);
      }
      ++i;
    }
  }
  return cloud;
}

}  // namespace tactex
