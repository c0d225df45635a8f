#pragma once
// The 3-D polygonal approximation of each feature region's skeleton (rock paper, end of Sec. 2 and
// Sec. 4: "we represent each feature F by the 3-D polygonal approximation of its skeleton which is a
// set of 3-D line segments"; notebooks_docs/rocks.md, "Features", item 4).
//
// Per region: Zhang-Suen thinning of the region's mask, a clean-up to an 8-connected one-pixel
// skeleton, tracing into pixel chains between end points and junctions, spur pruning, each pixel's
// measured 3-D point (or the nearest measured one within 3 pixels: shadow pixels have no range), and
// Douglas-Peucker in 3-D. Deterministic: the same input gives the same polylines in the same order.

#include <tactex/models/range_image.hpp>
#include <tactex/perception/rock_features.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace tactex::perception {

struct SkeletonSettings {
  double tolerance = 0.002;  // m, Douglas-Peucker tolerance in 3-D
  int min_pixels = 3;        // skeleton branches (end point to junction) shorter than this (pixels) are dropped (spurs)

  std::string validate() const;
};

/// Pixels without a measured point take the nearest measured pixel within this radius (pixels).
inline constexpr int kSkeletonRangeSearchRadius = 3;

struct FeaturePolyline {
  int region = -1;                      // index into RockFeatures::regions
  std::uint8_t kinds = 0;               // FeatureKind bits of the skeleton pixels it was traced from
  std::vector<Eigen::Vector3d> points;  // m, world frame, >= 2 points; a closed loop ends on its first point
};

struct FeatureSkeleton {
  Image<std::uint8_t> skeleton;  // 1 on the final (pruned) skeleton's pixels, 0 elsewhere
  std::vector<FeaturePolyline> polylines;  // by region, then in tracing order
  double seconds = 0.0;
};

/// The skeleton polylines of every region of `features` (extracted from `image`).
/// Throws std::invalid_argument on invalid settings, an invalid image, or features of another size.
FeatureSkeleton skeletonizeFeatures(const RangeImage& image, const RockFeatures& features,
                                    const SkeletonSettings& settings = {});

/// The closest point to p on the polylines' segments, its distance and the polyline it lies on (rock
/// paper Eq. 10: r(F), the projection on the set of segments, for part II's deformable surfaces).
/// A one-point polyline counts as that point. Without any point: NaN point, infinite distance, -1.
struct PolylineProjection {
  Eigen::Vector3d point;
  double distance;
  int polyline = -1;
};
PolylineProjection projectOnPolylines(const std::vector<FeaturePolyline>& polylines, const Eigen::Vector3d& p);

}  // namespace tactex::perception
