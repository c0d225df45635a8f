#pragma once
// Internal to tactex::sim: what every generated MuJoCo model shares — numbers written as MJCF
// attribute text, and loading MJCF text from memory.

#include <tactex/models/pose.hpp>

#include <mujoco/mujoco.h>

#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

namespace tactex::sim::mjcf {

/// "x y z" (9 significant digits).
inline std::string vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << std::setprecision(9) << v.x() << ' ' << v.y() << ' ' << v.z();
  return s.str();
}

/// MJCF quaternions are (w, x, y, z).
inline std::string quat(const Mat3& R) {
  const Eigen::Quaterniond q(R);
  std::ostringstream s;
  s << std::setprecision(12) << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z();
  return s.str();
}

/// A mesh's vertex attribute: "x y z x y z ..." (8 significant digits).
template <typename Points>
std::string vertexList(const Points& points) {
  std::ostringstream s;
  s << std::setprecision(8);
  for (const auto& p : points) s << p.x() << ' ' << p.y() << ' ' << p.z() << ' ';
  return s.str();
}

/// Compiles MJCF text through an in-memory file `name` (installing the box-box guard first,
/// box_box_guard.hpp). Null with MuJoCo's message in `error` when
/// it rejects the model (callers name the scene in their own exception).
mjModel* loadMjcfText(const std::string& xml, const char* name, std::string& error);

}  // namespace tactex::sim::mjcf
