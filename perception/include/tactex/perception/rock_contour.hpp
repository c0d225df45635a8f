#pragma once
// Deformable contours of the rock paper (Sec. 3.1, Eq. 1-4; notebooks_docs/rocks.md): from a
// starting point inside an object, a closed contour grows outward one pixel at a time under a
// feature force (the nearest feature along 16 directions around its normal), a centre force (no
// overgrowing) and an internal force towards its best-fit ellipse, until no point moves. The
// region it encloses describes the object.

#include <tactex/models/range_image.hpp>
#include <tactex/models/terrain.hpp>
#include <tactex/perception/height_basins.hpp>
#include <tactex/perception/rock_features.hpp>
#include <tactex/perception/rock_selection.hpp>

#include <optional>
#include <string>
#include <vector>

namespace tactex::perception {

struct ContourSettings {
  double max_radius = 0.052;  // m, R_max of Eq. (1)-(2): the largest expected object radius (8 cm rocks, S off centre)
  int directions = 16;            // feature search directions, spread over +-90 deg about the normal
  double K = 0.4;                 // Eq. (4): how far from its ellipse the contour may stray (share of its size)
  double center_onset = 0.5;      // sigma_center starts pulling at this share of R_max
  int initial_radius = 3;         // pixels, the first contour's circle about S
  int max_iterations = 200;
  bool ordering_constraint = true;  // skip shadow features on the projector's side of S (Sec. 3.1)

  std::string validate() const;
};

enum class ContourStatus { kOk, kNotConverged, kNoRange };
const char* toString(ContourStatus status);

struct Ellipse2 {
  Eigen::Vector2d center{0, 0};  // pixels
  Eigen::Matrix2d A = Eigen::Matrix2d::Identity();  // (p - c)^T A (p - c) = 1
  double mean_radius = 0.0;      // pixels
};

struct ContourResult {
  ContourStatus status = ContourStatus::kNoRange;
  std::vector<Eigen::Vector2i> contour;  // the final closed contour, pixels (u, v)
  Image<std::uint8_t> region;            // 1 inside the contour (measured pixels only)
  std::vector<Eigen::Vector3d> points;   // m, world: the region's measured points
  Ellipse2 ellipse;                      // the last best-fit ellipse
  int iterations = 0;
  double seconds = 0.0;
};

/// rock paper Eq. (3): the Sampson approximation of the distance from p to the ellipse, pixels.
double ellipseDistance(const Ellipse2& ellipse, const Eigen::Vector2d& p);

/// A contour's region cut at the terrain around it. The terrain is the plane z = c0 x + c1 y + c2
/// fitted (least squares, then once more without residuals beyond 3 MAD) to the measured points of a
/// `ring`-pixel band outside the region. `above`: the region's points more than `min_height` (m) over
/// it (the rest is sand the contour took in at its edge); `footprint`: those points dropped
/// vertically onto the plane, the bottom of the object's exposed part.
struct TerrainCut {
  std::vector<Eigen::Vector3d> above, footprint;
  Eigen::Vector3d plane{0, 0, 0};  // c0, c1, c2
  bool has_plane = false;          // false: the band had fewer than 10 points; `above` is the region
};
/// With `band_within`, the band is also restricted to its non-zero pixels (a refit inside an earlier,
/// larger region: only the sand that region took in).
TerrainCut cutAtTerrain(const RangeImage& image, const ContourResult& contour, int ring = 4, double min_height = 0.003,
                        const Image<std::uint8_t>* band_within = nullptr);

/// The object within a contour's region: the region's pixels standing above the terrain cut's plane
/// (`cut.above`'s pixels), the connected piece holding `start` (or the largest when the start is
/// not in one), grown back by `margin` pixels within the region to take in the object's foot. The
/// region unchanged when the cut has no plane. With `split`, the pixels above the plane are first
/// divided at the saddles between prominent peaks of their height over it (splitAtSaddles): a
/// touching neighbour the contour took in is its own piece, and the piece holding `start` is kept.
Image<std::uint8_t> objectInRegion(const RangeImage& image, const ContourResult& contour, const TerrainCut& cut,
                                   const StartPoint& start, int margin = 1, double min_height = 0.003,
                                   const std::optional<HeightBasinSettings>& split = std::nullopt);

/// Grows a contour from `start` over `image`'s features (the sensor model gives the pixel size and
/// the light's direction for the ordering constraint).
ContourResult growContour(const RangeImage& image, const RockFeatures& features, const RangeSensorGeometry& sensor,
                          const StartPoint& start, const ContourSettings& settings = {});

}  // namespace tactex::perception
