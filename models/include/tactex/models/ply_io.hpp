#pragma once
// Point clouds as PLY files (binary little-endian): x y z, optional nx ny nz, optional red green blue.

#include <tactex/models/image.hpp>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace tactex {

/// Writes the points (with normals and colours when those are not empty: one per point) atomically
/// (a temporary file renamed onto `path`). NaN normals are written as 0 0 0. Throws
/// std::invalid_argument when counts differ, InputError naming the file when it cannot be written.
void writePointsPly(const std::string& path, const std::vector<Eigen::Vector3f>& points,
                    const std::vector<Eigen::Vector3f>& normals = {}, const std::vector<Rgb8>& colors = {});

/// Points of a PLY file's vertex element (ascii or binary_little_endian; x, y, z of any numeric
/// type; nx ny nz and red green blue when present, else those outputs come back empty; other
/// properties and elements are skipped). Throws InputError naming the file and the problem
/// (missing, not PLY, unsupported format, no x y z, truncated, list properties in the vertex element).
struct PlyPoints {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Rgb8> colors;
};
PlyPoints readPointsPly(const std::string& path);

}  // namespace tactex
