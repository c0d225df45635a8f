#pragma once
// The free-space test of a placed model (our addition to the thesis's tracking, Sec. 3.2): a model
// point the view sees through cannot be where the motion put it, since it would hide the surface the
// view measured behind it.

#include <tactex/perception/change_sets.hpp>
#include <tactex/perception/observation.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace tactex::perception {

/// Per point of `points_camera` (the view's camera frame): 1 where the view sees through it (every
/// reliable pixel within `lateral` (m, at the point's depth; at least the 3 x 3 neighbours) of the
/// one the point projects to holds a depth farther than the point by max(min_margin, tau(z)) (m)), 0
/// where it does not, -1 outside the image, on a pixel no frame measured (Observation::unmeasured: a
/// face at grazing light, a range shadow, which the view cannot contradict whatever it measured
/// beside it), or where no pixel of the window is reliable. The lateral tolerance keeps a model a
/// few millimetres off (drift) from counting along its silhouette.
/// With `normals_camera` (one per point, unit or NaN) and `grazing_deg` > 0, also -1 where the point's
/// normal is within grazing_deg of perpendicular to its camera ray: a face seen edge-on covers a pixel
/// or two, and at a depth edge those pixels measure what lies behind it.
std::vector<std::int8_t> seenThrough(const std::vector<Eigen::Vector3f>& points_camera, const Observation& view, const Intrinsics& K,
                                     const ChangeSetSettings& change_sets, double min_margin, double lateral,
                                     const std::vector<Eigen::Vector3f>* normals_camera = nullptr, double grazing_deg = 0.0);

/// The fraction of the counted points (seenThrough >= 0) that the view sees through; 0 when none counts.
double freeSpaceFraction(const std::vector<Eigen::Vector3f>& points_camera, const Observation& view, const Intrinsics& K,
                         const ChangeSetSettings& change_sets, double min_margin, double lateral,
                         const std::vector<Eigen::Vector3f>* normals_camera = nullptr, double grazing_deg = 0.0);

}  // namespace tactex::perception
