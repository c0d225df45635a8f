#pragma once
// PCL's .pcd point cloud files (v0.5 / v0.7; DATA ascii, binary and binary_compressed), read by our
// own parser: no PCL dependency.

#include <tactex/models/point_cloud.hpp>

#include <string>

namespace tactex {

/// Reads a .pcd file. Fields x y z are required (float32 or float64); an rgb or rgba field
/// (float32 or uint32 packing 0x00RRGGBB / 0xAARRGGBB) fills `colors`; other fields are skipped.
/// Points with a non-finite coordinate are all NaN. The cloud is width x height as in the header
/// (height 1 for an unorganized cloud), in the camera frame (kCamera). The VIEWPOINT is ignored.
/// Throws InputError naming the file for a missing file, a bad header, missing x/y/z, POINTS !=
/// WIDTH * HEIGHT, truncated data, corrupt LZF data or an unsupported TYPE/SIZE for x y z or rgb.
OrganizedCloud readPcd(const std::string& path);

}  // namespace tactex
