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

}  // namespace tactex
