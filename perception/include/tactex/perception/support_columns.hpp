#pragma once
// Amodal completion of a model that rests on its support: what the camera never measured of an
// object's lower sides (a face at grazing light, the band the support margin keeps out of the
// model) is filled by columns of points from the model's lowest points down to the plane. Our
// addition to the thesis's projection (Sec. 3.4), for objects standing on the table.

#include <tactex/perception/observation.hpp>
#include <tactex/perception/projection.hpp>
#include <tactex/perception/support_plane.hpp>

#include <Eigen/Core>
#include <string>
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

struct SupportFillSettings {
  double support_margin = 0.008;   // m: a measured point this close to the plane is the support's
  double depth_tolerance = 0.01;   // m: a measured point this close to a column's depth is on it
  int min_dark_width = 3;          // px: unmeasured regions narrower than this are range shadows
  bool by_color = true;            // decide by colour where depth cannot: the foot, and the unmeasured
                                   // pixels the width rule leaves
  double foot_object_band = 0.03;  // m above support_margin: the object's pixels whose mean colour is its
  int foot_support_ring = 8;       // px around the columns' bounding box: the support's pixels
  int foot_min_pixels = 20;        // either mean from fewer pixels: no decision
  std::string validate() const;
};

/// Adds to `mask` (a model's projection into `view`, occlusion-tested) the pixels of `columns` (the
/// projection of its supportColumns, one-pixel splats) that the view does not contradict:
/// - measured above the support (by support_margin: not the table in front of an object whose
///   sides curve in under it) within depth_tolerance of the column;
/// - measured nothing (a face at grazing light), inside the columns' silhouette less a pixel (it
///   overhangs the object's by the model's noise), in regions at least min_dark_width wide (an
///   opening: the thinner strips along a silhouette are the object's range shadow on the table);
/// - with by_color, where depth cannot decide, by colour: pixels measured at the support's height
///   within depth_tolerance of the column and inside its silhouette less a pixel (the object's
///   foot), and the unmeasured column pixels the rule above leaves (a strip along the silhouette: the
///   object's own side at grazing light, or its range shadow on the table). Such a pixel is taken
///   when its colour is nearer the mean of the mask's pixels just above the support (up to
///   foot_object_band over support_margin) than the mean of the support's pixels within
///   foot_support_ring of the columns' bounding box (outside them and the mask). No colour image,
///   or either mean from fewer than foot_min_pixels: nothing taken there.
/// `plane_camera` is the support in the view's frame. Throws std::invalid_argument on sizes that
/// differ or invalid settings.
void fillToSupport(ProjectedMask& mask, const ProjectedMask& columns, const Observation& view, const Plane& plane_camera,
                   const SupportFillSettings& settings = {});

}  // namespace tactex::perception
