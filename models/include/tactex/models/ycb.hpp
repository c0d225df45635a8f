#pragma once
// YCB objects (Calli et al. 2015) as scene objects, from a folder laid out like
// $TACTEX_DATA_DIR/objects/ycb/<Name>/{textured_simple_reoriented.obj, collision_vhacd.obj, model.urdf}.

#include <tactex/models/scene.hpp>

#include <string>
#include <vector>

namespace tactex {

/// The YCB objects of the data folder, in a fixed order.
const std::vector<std::string>& ycbObjectNames();

/// Loads `<ycb_folder>/<name>`: visual mesh, convex collision pieces, mass and lateral friction from
/// the urdf; resting on the table with its mesh's bounding box centred on `spot` (yaw as given).
/// `symmetric` is set for the cylindrical cans (YcbMasterChefCan, YcbTomatoSoupCan), whose rotation
/// about the vertical is unobservable; mask_value and colour are left for the caller. Throws InputError naming the file that is missing
/// or unreadable, or a urdf without a positive mass.
SceneObject loadYcbObject(const std::string& ycb_folder, const std::string& name, Pose2 spot = {});

}  // namespace tactex
