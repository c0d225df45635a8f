#pragma once
// Automatic object selection of the rock paper (Sec. 5, Fig. 12; notebooks_docs/rocks.md): an object
// shades the terrain from the projector, so from each range-shadow region and the geometric sensor
// model follow the region R where the occluding object must lie and a starting point S inside it, at
// the nominal distance D from the shadow's near end A. Shadows too small (noise) or too large
// (unmanipulable objects) are dropped.

#include <tactex/models/range_image.hpp>
#include <tactex/models/terrain.hpp>
#include <tactex/perception/height_basins.hpp>

#include <string>
#include <vector>

namespace tactex::perception {

struct ObjectSelectionSettings {
  double nominal_distance = 0.025;  // m, D: the average expected object radius
  double height_to_radius = 0.6;    // D is at most this times the occluder's implied height
  double min_height = 0.002;        // m, objects implied lower than this cast noise shadows
  double max_height = 0.08;         // m, higher ones are too large for the gripper
  double min_width = 0.005;         // m, the shadow's extent across the light
  double max_width = 0.10;          // m
  int min_shadow_pixels = 3;        // smaller shadow regions are noise
  double merge_distance = 0.02;     // m, starting points closer than this are one object (larger shadow kept)
  double min_start_height = 0.003;  // m: S is taken where the measured point stands this far above the
  int start_samples = 10;           //   terrain at B, the farthest of this many points from A towards A - D l
  // The camera's own occlusions (our addition, rocks.md): where the range jumps between neighbours,
  // the near side is an occluder, by the same geometry as Fig. 12 with C in place of P. Their starts
  // come after the shadows' and are dropped near one.
  bool occluding_edges = true;
  double min_jump = 0.008;          // m, range step between 4-neighbours that makes an occluding edge
  int min_edge_pixels = 3;
  // Height peaks (our addition, rocks.md): a small rock whose shadow and occluding edge are a few
  // pixels stands out of the terrain all the same. The terrain under it is the grey opening of the
  // z image; what rises above it, split at saddles, is one candidate per peak, S at the peak. Their
  // starts come last and are dropped when an earlier start lies on the same piece.
  bool height_peaks = true;
  int peak_window = 31;              // pixels, the opening's square: wider than the rocks it should find (~6 cm)
  double peak_mask_height = 0.003;   // m above the opened terrain: the pieces
  double min_peak_height = 0.007;    // m: a piece's peak stands this high over the sand around it
  int peak_ring = 2;                 // pixels: that sand, the measured pixels this close to the piece
  double min_peak_slope = 0.5;       // that height over half the horizontal extent of the piece's core, its
                                     //   part at least half as high as its peak (crests rise gently)
  int peak_floor_window = 101;       // pixels (~20 cm): the peak stands at most max_height over the lowest sand this near
  int min_peak_pixels = 8;
  HeightBasinSettings peak_basins;

  std::string validate() const;
};

enum class ShadowVerdict { kKept, kTooFewPixels, kNoLitBoundary, kTooSmall, kTooLarge, kMerged, kNoPixelForStart };
const char* toString(ShadowVerdict verdict);

struct ShadowRegion {
  std::vector<int> pixels;         // v * width + u
  Vec3 A{0, 0, 0}, B{0, 0, 0};     // m, world: the shadow's near end (on the occluder) and far end
  Eigen::Vector2d light{1.0, 0.0};  // horizontal unit illumination direction at the shadow
  double implied_height = 0.0;     // m, of the occluder: |B - A| tan(elevation of L_B)
  double width = 0.0;              // m, across the light
  ShadowVerdict verdict = ShadowVerdict::kKept;
};

enum class StartSource { kShadow, kOccludingEdge, kHeightPeak };
const char* toString(StartSource source);

struct StartPoint {
  int u = 0, v = 0;                 // pixel of S
  Vec3 point{0, 0, 0};              // m, world: the measured point at that pixel
  int shadow = -1;                  // index into ObjectSelection::shadows; -1 for the other sources
  StartSource source = StartSource::kShadow;
};

struct ObjectSelection {
  std::vector<ShadowRegion> shadows;
  int edge_regions = 0, edge_starts = 0;  // occluding-edge regions found, and starts they added
  int peak_regions = 0, peak_starts = 0;  // height peaks found, and starts they added
  std::vector<StartPoint> starts;
  double seconds = 0.0;
};

ObjectSelection selectObjects(const RangeImage& image, const RangeSensorGeometry& sensor,
                              const ObjectSelectionSettings& settings = {});

}  // namespace tactex::perception
