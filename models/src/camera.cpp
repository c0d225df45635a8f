#include <tactex/models/camera.hpp>

#include <cmath>

namespace tactex {

std::string Intrinsics::validate() const {
  if (width <= 0 || height <= 0) return "image size must be positive";
  if (!(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0)) return "fx and fy must be positive";
  if (!(std::isfinite(cx) && std::isfinite(cy))) return "cx and cy must be finite";
  return "";
}

}  // namespace tactex
