#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/ply_io.hpp>

#include <ostream>
#include <stdexcept>

namespace tactex {

void writePointsPly(const std::string& path, const std::vector<Eigen::Vector3f>& points,
                    const std::vector<Eigen::Vector3f>& normals, const std::vector<Rgb8>& colors) {
  if ((!normals.empty() && normals.size() != points.size()) || (!colors.empty() && colors.size() != points.size()))
    throw std::invalid_argument("writePointsPly: normals or colours differ in count from the points");
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment tactex object model, metres\nelement vertex " << points.size()
        << "\nproperty float x\nproperty float y\nproperty float z\n";
    if (!normals.empty()) out << "property float nx\nproperty float ny\nproperty float nz\n";
    if (!colors.empty()) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out << "end_header\n";
    static_assert(sizeof(float) == 4, "PLY floats are 4 bytes");
    for (size_t k = 0; k < points.size(); ++k) {  // x86 and ARM are little-endian: floats as they are
      out.write(reinterpret_cast<const char*>(points[k].data()), 12);
      if (!normals.empty()) {
        const Eigen::Vector3f n = normals[k].allFinite() ? normals[k] : Eigen::Vector3f::Zero();
        out.write(reinterpret_cast<const char*>(n.data()), 12);
      }
      if (!colors.empty()) out.write(reinterpret_cast<const char*>(&colors[k]), 3);
    }
  });
}

}  // namespace tactex
