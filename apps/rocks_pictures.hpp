#pragma once
// The rock paper's pictures (rocks.md): features (Fig. 6), selection (Fig. 12), contours (Fig. 8),
// superquadric wireframes (Fig. 9), deformable surfaces' evolution (Fig. 11), and a contact sheet of
// the cycle's grasps. All over the range image's intensity image.

#include <tactex/experiments/rock_cycle.hpp>
#include <tactex/models/image.hpp>

#include <string>
#include <vector>

namespace tactex {

Image<Rgb8> grey(const RangeImage& image);
Image<Rgb8> featurePicture(const RangeImage& image, const perception::RockFeatures& f);
Image<Rgb8> selectionPicture(const RangeImage& image, const RangeSensorGeometry& sensor, const perception::ObjectSelection& s);
Image<Rgb8> contourPicture(const RangeImage& image, const experiments::RockPerceptionResult& r);
Image<Rgb8> superquadricPicture(const RangeImage& image, const RangeSensorGeometry& sensor,
                                const experiments::RockPerceptionResult& r);
Image<Rgb8> surfacePicture(const RangeImage& image, const RangeSensorGeometry& sensor, const experiments::RockPerceptionResult& r);

/// One tile of the grasp contact sheet: the step's image cropped around the candidate (upscaled),
/// its model's outline, the open jaws' rims at the planned pose, and `label` (the outcome).
Image<Rgb8> graspTile(const experiments::RockCycleStep& step, int candidate, const RangeSensorGeometry& sensor,
                      const planning::ClamshellGraspSettings& grasp, const std::string& label, Rgb8 label_color);

}  // namespace tactex
