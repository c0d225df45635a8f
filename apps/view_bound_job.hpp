#pragma once
// `tactex view-bound`: the completeness (exploration issue) that the scene's static camera allows
// each movable object, whatever the pushes: the object alone on the table at its scene pose, sensed
// from one view, turned through a full circle about the vertical through its centroid, moved across
// the view without turning, and both. Its reliable depth points on its true mask (as explore's
// completeness_oracle) placed by the true poses, i.e. perfect segmentation and tracking. Simulation
// only: it reads the true meshes.

#include <tactex/models/scene.hpp>
#include <tactex/perception/observation.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tactex {

struct ViewBoundOptions {
  std::string out;                         // output folder (view_bound.json; replaced atomically)
  double step_deg = 15.0;                  // deg between the views of a full turn
  double shift = 0.2;                      // m: the moved views stand this far either side along the
                                           // camera's horizontal image axis (0: none)
  int frames = 5;                          // per view, filtered as explore's states (config `filter`)
  std::uint64_t seed = 0;                  // sensor noise
  perception::ObservationSettings filter;  // config section `filter`
  std::string validate() const;
};

struct ViewBoundObject {
  std::string id;
  bool symmetric = false;
  double one_view = 0.0;          // completeness from the scene pose alone
  double turned = 0.0;            // ... and the full turn there (360 / step_deg views)
  double moved = NAN;             // the scene pose and the two moved poses, not turned (NaN: shift 0)
  double turned_and_moved = NAN;  // the full turn at all three places
  int views_without_points = 0;   // views in which no reliable point fell on the object (out of view)
};

struct ViewBoundSummary {
  std::vector<ViewBoundObject> objects;  // the scene's movable objects, in scene order
  double seconds = 0.0;
};

ViewBoundSummary runViewBound(const Scene& scene, const ViewBoundOptions& options);

}  // namespace tactex
