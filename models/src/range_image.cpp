#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/range_image.hpp>

#include "yaml_check.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <stdexcept>

namespace fs = std::filesystem;

namespace tactex {

Eigen::Vector3f RangeImage::point(int u, int v) const {
  if (!valid(u, v)) return Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  return Eigen::Vector3f(static_cast<float>(volume_origin.x() + code_step * x(u, v)),
                         static_cast<float>(volume_origin.y() + code_step * y(u, v)),
                         static_cast<float>(volume_origin.z() + code_step * z(u, v)));
}

Image<Eigen::Vector3f> RangeImage::points() const {
  Image<Eigen::Vector3f> out(width(), height(), Eigen::Vector3f::Zero());
  for (int v = 0; v < height(); ++v)
    for (int u = 0; u < width(); ++u) out(u, v) = point(u, v);
  return out;
}

std::string RangeImage::validate() const {
  const int W = status.width, H = status.height;
  if (W <= 0 || H <= 0) return "empty range image";
  for (const auto* im : {&x, &y, &z})
    if (!im->sameSize(W, H)) return "coordinate images differ in size from the status image";
  if (!intensity.sameSize(W, H)) return "the intensity image differs in size from the status image";
  if (!(code_step > 0.0) || !volume_origin.allFinite()) return "invalid coding (step must be positive)";
  for (size_t i = 0; i < status.data.size(); ++i) {
    const std::uint8_t s = status.data[i];
    if (s > 2) return "status value " + std::to_string(s) + " at pixel " + std::to_string(i) + " (allowed 0, 1, 2)";
    const bool coded = x.data[i] != kNoCode && y.data[i] != kNoCode && z.data[i] != kNoCode;
    if ((s == 0) != coded) return "pixel " + std::to_string(i) + ": status and coordinate codes disagree";
  }
  return "";
}

std::uint16_t encodeCoordinate(double c, double origin, double step) {
  const double code = std::round((c - origin) / step);
  if (!(code >= 0.0 && code < RangeImage::kNoCode)) throw std::out_of_range("coordinate outside the coded volume");
  return static_cast<std::uint16_t>(code);
}

void writeRangeImage(const RangeImage& image, const std::string& folder) {
  if (const std::string problem = image.validate(); !problem.empty()) throw std::invalid_argument("writeRangeImage: " + problem);
  fs::create_directories(folder);
  const fs::path dir(folder);
  Image<std::uint16_t> wide(image.width(), image.height());
  for (size_t i = 0; i < wide.data.size(); ++i) wide.data[i] = image.intensity.data[i];
  writePng16(wide, (dir / "intensity.png").string());
  writePng16(image.x, (dir / "x.png").string());
  writePng16(image.y, (dir / "y.png").string());
  writePng16(image.z, (dir / "z.png").string());
  for (size_t i = 0; i < wide.data.size(); ++i) wide.data[i] = image.status.data[i];
  writePng16(wide, (dir / "status.png").string());
  writeFileAtomically((dir / "range.yaml").string(), [&](std::ostream& out) {
    out << std::setprecision(17) << "format: tactex-range/1\nvolume_origin: [" << image.volume_origin.x() << ", "
        << image.volume_origin.y() << ", " << image.volume_origin.z() << "]\ncode_step: " << image.code_step
        << "\nstatus: {0: valid, 1: shadow, 2: no_return}\n";
  });
}

RangeImage readRangeImage(const std::string& folder) {
  using namespace yaml_check;
  const fs::path dir(folder);
  const std::string coding = (dir / "range.yaml").string();
  if (!fs::exists(coding)) throw InputError(coding, "file not found");
  const Value root = parse(readFile(coding), {coding, dir});
  const Map m(root, {"format", "volume_origin", "code_step", "status"});
  if (text(m.require("format")) != "tactex-range/1") fail(m.require("format"), "unsupported format (expected tactex-range/1)");
  RangeImage image;
  const std::vector<double> o = numbers(m.require("volume_origin"), 3);
  image.volume_origin = Vec3(o[0], o[1], o[2]);
  image.code_step = number(m.require("code_step"), Bound::kPositive);
  const auto read = [&](const char* name) {
    const std::string path = (dir / name).string();
    if (!fs::exists(path)) throw InputError(path, "file not found");
    return readImage16(path);
  };
  const Image<std::uint16_t> intensity = read("intensity.png"), status = read("status.png");
  image.x = read("x.png");
  image.y = read("y.png");
  image.z = read("z.png");
  image.intensity = Image<std::uint8_t>(intensity.width, intensity.height);
  image.status = Image<std::uint8_t>(status.width, status.height);
  for (size_t i = 0; i < intensity.data.size(); ++i) image.intensity.data[i] = static_cast<std::uint8_t>(std::min<int>(intensity.data[i], 255));
  for (size_t i = 0; i < status.data.size(); ++i) image.status.data[i] = static_cast<std::uint8_t>(std::min<int>(status.data[i], 255));
  if (const std::string problem = image.validate(); !problem.empty()) throw InputError(folder, problem);
  return image;
}

}  // namespace tactex
