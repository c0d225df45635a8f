#include <tactex/solvers/correspondence.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tactex::solvers {

ProjectiveTarget::ProjectiveTarget(const Intrinsics& intrinsics, const std::vector<Eigen::Vector3f>& points,
                                   const std::vector<Eigen::Vector3f>& normals,
                                   const std::vector<std::uint8_t>& use, int window)
    // Empty normals / use are not kept: they may be temporaries (the default argument `use = {}`
    // is one), and a pointer to them would dangle after this constructor.
    : K_(intrinsics), points_(&points), normals_(normals.empty() ? nullptr : &normals),
      use_(use.empty() ? nullptr : &use), window_(window), has_normals_(!normals.empty()) {
  const std::string problem = intrinsics.validate();
  if (!problem.empty()) throw std::invalid_argument("ProjectiveTarget: intrinsics: " + problem);
  const size_t pixels = static_cast<size_t>(intrinsics.width) * static_cast<size_t>(intrinsics.height);
  if (pixels > static_cast<size_t>(std::numeric_limits<std::int32_t>::max()))
    throw std::invalid_argument("ProjectiveTarget: more than 2^31 pixels");
  if (points.size() != pixels)
    throw std::invalid_argument("ProjectiveTarget: " + std::to_string(points.size()) + " points for a " +
                                std::to_string(intrinsics.width) + " x " + std::to_string(intrinsics.height) +
                                " image");
  if (!normals.empty() && normals.size() != pixels)
    throw std::invalid_argument("ProjectiveTarget: " + std::to_string(normals.size()) + " normals for " +
                                std::to_string(pixels) + " pixels");
  if (!use.empty() && use.size() != pixels)
    throw std::invalid_argument("ProjectiveTarget: " + std::to_string(use.size()) + " use flags for " +
                                std::to_string(pixels) + " pixels");
  if (window < 0) throw std::invalid_argument("ProjectiveTarget: window must not be negative");
}

size_t ProjectiveTarget::size() const {  // counted when asked: the target is rebuilt per frame, size() is rare
  size_t finite = 0;
  for (size_t i = 0; i < points_->size(); ++i)
    if ((*points_)[i].allFinite() && (use_ == nullptr || (*use_)[i] != 0)) ++finite;
  return finite;
}

bool ProjectiveTarget::find(const Eigen::Vector3f& query, float max_distance, TargetPoint& out) const {
  if (!(query.z() > 0.0f) || !query.allFinite()) return false;  // behind the camera, or NaN
  if (!(max_distance >= 0.0f)) return false;
  // Pixel centres are at integer (u, v) (conventions.md, Depth): round to the nearest one.
  const double u = K_.fx * query.x() / query.z() + K_.cx;
  const double v = K_.fy * query.y() / query.z() + K_.cy;
  if (!(u > -0.5 && u < K_.width - 0.5 && v > -0.5 && v < K_.height - 0.5)) return false;
  const int uc = static_cast<int>(std::lround(u));
  const int vc = static_cast<int>(std::lround(v));
  const int u0 = std::max(0, uc - window_), u1 = std::min(K_.width - 1, uc + window_);
  const int v0 = std::max(0, vc - window_), v1 = std::min(K_.height - 1, vc + window_);
  const std::vector<Eigen::Vector3f>& points = *points_;
  const std::uint8_t* use = use_ != nullptr ? use_->data() : nullptr;
  float best_sq = std::nextafter(max_distance * max_distance, std::numeric_limits<float>::infinity());
  size_t best = 0;
  bool found = false;
  for (int y = v0; y <= v1; ++y) {
    const size_t row = static_cast<size_t>(y) * static_cast<size_t>(K_.width);
    for (int x = u0; x <= u1; ++x) {
      const size_t i = row + static_cast<size_t>(x);
      if (use != nullptr && use[i] == 0) continue;
      const float d = (points[i] - query).squaredNorm();  // NaN for invalid pixels: never below best_sq
      if (d < best_sq) {
        best_sq = d;
        best = i;
        found = true;
      }
    }
  }
  if (!found) return false;
  out.point = points[best];
  out.normal = has_normals_ ? (*normals_)[best] : Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  out.squared_distance = best_sq;
  out.index = static_cast<std::int32_t>(best);
  return true;
}

}  // namespace tactex::solvers
