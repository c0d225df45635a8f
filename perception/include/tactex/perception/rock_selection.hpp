#pragma once
// Automatic object selection of the rock paper (Sec. 5, Fig. 12; notebooks_docs/rocks.md): an object
// shades the terrain from the projector, so from each range-shadow region and the geometric sensor
// model follow the region R where the occluding object must lie and a starting point S inside it, at
// the nominal distance D from the shadow's near end A. Shadows too small (noise) or too large
// (unmanipulable objects) are dropped.

#include <tactex/models/range_image.hpp>
#include <tactex/models/terrain.hpp>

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

struct StartPoint {
  int u = 0, v = 0;                 // pixel of S
  Vec3 point{0, 0, 0};              // m, world: the measured point at that pixel
  int shadow = -1;                  // index into ObjectSelection::shadows; -1 for an occluding edge's start
};

struct ObjectSelection {
  std::vector<ShadowRegion> shadows;
  int edge_regions = 0, edge_starts = 0;  // occluding-edge regions found, and starts they added
  std::vector<StartPoint> starts;
  double seconds = 0.0;
};

ObjectSelection selectObjects(const RangeImage& image, const RangeSensorGeometry& sensor,
                              const ObjectSelectionSettings& settings = {});

}  // namespace tactex::perception
