#pragma once
// Amodal completion of a model that rests on its support: what the camera never measured of an
// object's lower sides (a face at grazing light, the band the support margin keeps out of the
// model) is filled by columns of points from the model's lowest points down to the plane. Our
// addition to the thesis's projection (Sec. 3.4), for objects standing on the table.

#include <tactex/perception/support_plane.hpp>

#include <Eigen/Core>
#include <vector>

namespace tactex::perception {

/// The points of vertical columns under the rim of the model's footprint. `plane_obj` is the support
/// in the model's frame (normal up, away from the support). The footprint is gridded in the plane
/// in cells of `step` (m). A cell is on the rim when, on a grid twice as coarse, its cell has a
/// neighbour (of 8) outside: holding no point, with fewer than 5 occupied neighbours itself (a hole
/// among the points is not outside). Under a rim cell's lowest point, from the height of the lowest
/// point in its wide cell (the model holds what is above that within a wide cell), a column
/// descends in steps of `step` to the plane. Cells whose lowest
/// point is within `step` of the plane, and points under the plane, add nothing. Interior cells add
/// nothing either: for an object standing on the support their columns lie inside the rim's.
/// Throws std::invalid_argument when `step` is not positive or the plane's normal is not a unit vector.
std::vector<Eigen::Vector3f> supportColumns(const std::vector<Eigen::Vector3f>& points_obj, const Plane& plane_obj,
                                            double step);

/// The plane n . p + d = 0 of one frame (a) in another (b), given T_a_b (p_a = T_a_b p_b).
Plane planeInFrame(const Plane& plane_a, const Eigen::Isometry3d& T_a_b);

}  // namespace tactex::perception
