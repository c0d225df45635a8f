#pragma once
// The rock paper's sensor output (Sec. 2): four 256 x 256 images — intensity, and X, Y, Z of each
// pixel's scene point in the fixed reference (world) frame coded on 16 bits — plus the sensor's own
// per-pixel status (range shadows are flagged by the sensor itself). notebooks_docs/rocks.md.

#include <tactex/models/image.hpp>
#include <tactex/models/pose.hpp>

#include <cstdint>
#include <string>

namespace tactex {

enum class RangeStatus : std::uint8_t {
  kValid = 0,
  kShadow = 1,    // the projector cannot light the point: no code, no range
  kNoReturn = 2,  // nothing within the working volume
};

struct RangeImage {
  static constexpr std::uint16_t kNoCode = 65535;
  Image<std::uint8_t> intensity;
  Image<std::uint16_t> x, y, z;  // code = round((c - volume_origin) / code_step); kNoCode without range
  Image<std::uint8_t> status;    // RangeStatus per pixel
  Vec3 volume_origin{0.0, 0.0, 0.0};  // m
  double code_step = 2e-5;            // m per code

  int width() const { return status.width; }
  int height() const { return status.height; }
  bool valid(int u, int v) const { return status(u, v) == static_cast<std::uint8_t>(RangeStatus::kValid); }
  bool shadow(int u, int v) const { return status(u, v) == static_cast<std::uint8_t>(RangeStatus::kShadow); }
  /// The decoded world point of a pixel; NaN where it has no range.
  Eigen::Vector3f point(int u, int v) const;
  /// All decoded points (NaN where no range), row-major.
  Image<Eigen::Vector3f> points() const;
  /// Empty when consistent; else the problem (sizes differ, codes where the status says none...).
  std::string validate() const;
};

/// Codes one coordinate; throws std::out_of_range outside the coded volume.
std::uint16_t encodeCoordinate(double c, double origin, double step);

/// Writes intensity.png, x.png, y.png, z.png (16 bit), status.png and range.yaml (coding) into a
/// folder; reads them back. Reading checks sizes and the coding file: InputError naming the file.
void writeRangeImage(const RangeImage& image, const std::string& folder);
RangeImage readRangeImage(const std::string& folder);

}  // namespace tactex
