#pragma once
// Stanford-format scan lists (`bun.conf`): `bmesh FILE tx ty tz qx qy qz qw` per scan, optionally a
// `camera ...` line (ignored). The pose brings the scan into the common frame; the convention
// (TACTEX_DATA_DIR/README.md, real/bunny) is p_common = R(q)^T p + t, with R(q) the rotation of the
// unit quaternion (w = qw) acting on column vectors.

#include <tactex/models/pose.hpp>

#include <string>
#include <vector>

namespace tactex {

struct ConfScan {
  std::string file;  // as written, relative to the conf's folder
  Isometry3 T_conf_scan = Isometry3::Identity();  // scan points -> the conf's common frame
};

/// The scans of a conf file, in order. Throws InputError (`PATH:LINE: problem`) when the file cannot
/// be read, a bmesh line is malformed or its quaternion is not (close to) unit length, a file is
/// listed twice, or no scan is listed.
std::vector<ConfScan> readScanConf(const std::string& path);

}  // namespace tactex
