#pragma once
// The rock paper's perception chain on one range image (Sec. 2, 5, 3.1, 3.2): features, automatic
// selection of starting points, a deformable contour from each, a superquadric fitted to each
// contour's points; and its scores against a terrain scene's ground truth (read only there).

#include <tactex/models/range_image.hpp>
#include <tactex/models/terrain.hpp>
#include <tactex/perception/deformable_surface.hpp>
#include <tactex/perception/feature_skeleton.hpp>
#include <tactex/perception/rock_contour.hpp>
#include <tactex/perception/rock_features.hpp>
#include <tactex/perception/rock_selection.hpp>
#include <tactex/solvers/superquadric_fit.hpp>

#include <cstdint>
#include <vector>

namespace tactex::experiments {

struct RockPerceptionSettings {
  perception::RockFeatureSettings features;
  perception::ObjectSelectionSettings selection;
  perception::ContourSettings contour;
  solvers::SuperquadricFitSettings fit = [] {
    solvers::SuperquadricFitSettings f;
    f.max_size = 0.06;  // m: a semi-axis beyond the largest object (R_max 8 cm) is no rock
    // Solina-Bajcsy (the solver's default). kRadial halves the gap to the full-view reference in the
    // median size error but overgrows some fits, and the cycle's grasp success falls below 90 %
    // (notebooks_docs/rocks.md, "The points fitted"); `tactex rocks --fit-error radial` runs it.
    // The fitted semi-axes are raised to the extents the points show along them (our addition; the
    // fit lies inside its partial view): `tactex rocks --no-enclose-points` keeps the fit's own.
    f.enclose_points = true;
    return f;
  }();
  int min_region_points = 30;  // contours enclosing fewer measured points are dropped, not fitted
  int terrain_ring = 4;                   // pixels: the band outside a contour the local terrain is fitted to
  int terrain_refits = 3;  // the plane refitted to the band around the object and the object cut again,
                           // until it stops changing, at most this many times (0: the contour's band only)
  double min_height_above_terrain = 0.0015;  // m: the fit takes the region's points higher than this
  int footprint_stride = 8;  // the fit also takes every this-th point's footprint on the terrain (the exposed
                             // part's bottom; 0: none)
  bool trim_to_object = true;
  // Touching rocks (our addition): the object's pixels above the terrain are split at the saddles
  // between prominent height peaks, and the start's piece is the detection (perception::splitAtSaddles).
  bool split_touching = true;
  perception::HeightBasinSettings basins;
  // Re-centred contours (our addition): a contour is grown again from its object's centre pixel when
  // that lies this far from S, and the second object kept when it holds S and is larger.
  bool recentre = true;
  int recentre_min_pixels = 4;  // pixels
  // Deformable surfaces (Sec. 4): from each detection's points and a band of terrain around it, the
  // feature skeletons' polylines, started at the fitted superquadric's centre.
  bool surfaces = false;
  perception::DeformableSurfaceSettings surface;
  perception::SkeletonSettings skeleton;
  int surface_ring = 3;  // pixels of terrain around the detection the surface also sees    // the detection's region is the contour's part above the terrain (objectInRegion)
};

struct RockDetection {
  perception::StartPoint start;
  perception::ContourResult contour;
  Image<std::uint8_t> region;  // the object within the contour's region (perception::objectInRegion): what is scored
  solvers::SuperquadricFit fit;  // status kTooFewPoints when the region was too small to fit
  perception::DeformableSurfaceResult surface;  // status kNoData unless settings.surfaces
};

struct RockPerceptionResult {
  perception::RockFeatures features;
  perception::ObjectSelection selection;
  perception::FeatureSkeleton skeleton;  // computed with settings.surfaces
  std::vector<RockDetection> detections;
  int duplicates = 0;  // detections dropped as an earlier one's object: each start inside the other's region
  int recentred = 0;   // detections whose contour was grown again from their object's centre
  double seconds_features = 0.0, seconds_selection = 0.0, seconds_contours = 0.0, seconds_fits = 0.0, seconds_surfaces = 0.0;
};

RockPerceptionResult perceiveRocks(const RangeImage& image, const RangeSensorGeometry& sensor,
                                   const RockPerceptionSettings& settings = {});

/// The detection within a contour (settings.trim_to_object; else the contour unchanged): its region
/// cut at the terrain plane fitted around it (perception::cutAtTerrain), the piece standing above it
/// that holds `start` (perception::objectInRegion, split at saddles with settings.split_touching).
/// The plane is then refitted to the band around that piece within the contour's region (the sand
/// the contour took in, nearer the object than the contour's own band on undulating sand), and the
/// piece cut again, until it stops changing (at most settings.terrain_refits times; a band of fewer
/// than 10 points ends the refits, and a cut that leaves fewer than min_region_points is not taken).
perception::ContourResult objectInContour(const RangeImage& image, const perception::ContourResult& contour,
                                          const perception::StartPoint& start, const RockPerceptionSettings& settings = {});

// ---- Scoring (ground truth) ---------------------------------------------------------------------

/// What the paper's gripper can take (Sec. 6): 2-8 cm, buried by at most 30 % of the height.
struct GraspableRule {
  double min_size = 0.02, max_size = 0.08;  // m, largest horizontal extent
  double max_burial = 0.3;
  int min_visible_pixels = 20;  // seen enough to be found at all
};

struct RockTruthScore {
  int rock = -1;                    // index into scene.rocks
  int visible_pixels = 0;
  bool graspable = false;
  int detection = -1;               // the matched detection (IoU >= 0.5, the best one), or -1
};

struct DetectionScore {
  int rock = -1;          // the rock whose visible pixels the region overlaps most, or -1
  double iou = 0.0;       // region against that rock's visible mask
  bool matched = false;   // iou >= 0.5
  double size_error = -1.0;     // mean relative error of 2 a_i against the exposed part's extents along the fitted axes
  double center_error = -1.0;   // m, fitted centre to the exposed part's centroid
  double surface_distance = -1.0;  // m, mean distance of the deformable surface's vertices above the sand to the true rock
  Eigen::Vector3d axis_errors{0, 0, 0};  // signed relative error of 2 a_i per fitted axis (size_error: their mean magnitude)
  // The shape model with a perfect view: size_error of a superquadric fitted (same settings) to the
  // true exposed part's mesh vertices, every side seen and no noise (-1: not computed). Near zero for
  // a smooth superquadric rock; for a bumpy one, what the extents' bumps alone cost (not a bound: a
  // partial view's fit can score lower by chance).
  double size_error_full_view = -1.0;
};

struct RockPerceptionScores {
  std::vector<RockTruthScore> rocks;
  std::vector<DetectionScore> detections;
  int graspable = 0, graspable_detected = 0, detections_matched = 0;
  double recall = 0.0, precision = 0.0;  // fractions; over graspable rocks / over detections
  double contour_iou_median = 0.0;       // over detections overlapping a rock (NaN: none)
  double size_error_median = 0.0, center_error_median = 0.0;  // over matched detections with a fit (NaN: none)
  double size_error_full_view_median = 0.0;  // the same detections' size_error_full_view (NaN: none)
  double surface_distance_median = -1.0;  // m, over matched detections with a surface (-1: none)
};

/// The rock (index into scene.rocks) whose pixels (rock_ids == its mask_value) a region overlaps
/// most, the first such on a tie; -1 when it overlaps none.
struct RegionOverlap {
  int rock = -1;
  int overlap = 0;  // pixels of the region on that rock
  int area = 0;     // pixels of the region
};
RegionOverlap overlapWithRocks(const Image<std::uint8_t>& region, const Image<std::uint16_t>& rock_ids, const TerrainScene& scene);

/// `fit` is the perception's superquadric settings: the full-view fits use them too.
RockPerceptionScores scoreRockPerception(const RockPerceptionResult& result, const TerrainScene& scene,
                                         const Image<std::uint16_t>& rock_ids, const GraspableRule& rule = {},
                                         const solvers::SuperquadricFitSettings& fit = RockPerceptionSettings{}.fit);

}  // namespace tactex::experiments
