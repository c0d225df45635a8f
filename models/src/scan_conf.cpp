#include <tactex/models/scan_conf.hpp>

#include <tactex/models/error.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

namespace tactex {

std::vector<ConfScan> readScanConf(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open the scan list");
  std::vector<ConfScan> scans;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string kind;
    if (!(words >> kind) || kind[0] == '#' || kind == "camera") continue;
    const std::string where = path + ":" + std::to_string(number);
    if (kind != "bmesh") throw InputError(where, "unknown line kind '" + kind + "' (expected bmesh or camera)");
    ConfScan scan;
    double t[3], q[4];
    if (!(words >> scan.file >> t[0] >> t[1] >> t[2] >> q[0] >> q[1] >> q[2] >> q[3]))
      throw InputError(where, "a bmesh line needs FILE tx ty tz qx qy qz qw");
    std::string extra;
    if (words >> extra) throw InputError(where, "unexpected '" + extra + "' after the quaternion");
    const Eigen::Quaterniond rotation(q[3], q[0], q[1], q[2]);  // Eigen's constructor takes (w, x, y, z)
    const double norm = rotation.norm();
    if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-3 || !std::isfinite(t[0] + t[1] + t[2]))
      throw InputError(where, "the quaternion is not of unit length (or a number is not finite)");
    for (const ConfScan& s : scans)
      if (s.file == scan.file) throw InputError(where, scan.file + " is listed twice");
    scan.T_conf_scan.linear() = rotation.normalized().toRotationMatrix().transpose();  // R(q)^T: see the header
    scan.T_conf_scan.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
    scans.push_back(scan);
  }
  if (scans.empty()) throw InputError(path, "lists no scan (no bmesh line)");
  return scans;
}

}  // namespace tactex
