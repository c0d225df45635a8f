#include <tactex/models/error.hpp>
#include <tactex/models/mesh_io.hpp>
#include <tactex/models/ycb.hpp>

#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;

namespace tactex {

const std::vector<std::string>& ycbObjectNames() {
  static const std::vector<std::string> names = {"YcbCrackerBox",     "YcbMustardBottle", "YcbTomatoSoupCan",
                                                 "YcbPottedMeatCan",  "YcbGelatinBox",    "YcbMasterChefCan",
                                                 "YcbFoamBrick"};
  return names;
}

namespace {

/// The number in the first `<tag value="..."/>` of a urdf, or nullopt (a regex is enough for the
/// YCB urdfs, which hold one link).
std::optional<double> urdfValue(const std::string& urdf, const std::string& tag) {
  std::smatch m;
  if (!std::regex_search(urdf, m, std::regex("<" + tag + "\\s+value\\s*=\\s*\"([^\"]+)\"")))
    return std::nullopt;
  try {
    return std::stod(m[1].str());
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

SceneObject loadYcbObject(const std::string& ycb_folder, const std::string& name, Pose2 spot) {
  const fs::path dir = fs::path(ycb_folder) / name;
  SceneObject object;
  object.id = name;
  object.symmetric = name == "YcbMasterChefCan" || name == "YcbTomatoSoupCan";
  object.shape.type = ShapeSpec::Type::kMesh;
  object.shape.file = (dir / "textured_simple_reoriented.obj").string();
  object.mesh = loadMesh(object.shape.file);
  object.collision_file = (dir / "collision_vhacd.obj").string();
  object.convex_pieces = loadMeshPieces(object.collision_file);

  const std::string urdf_file = (dir / "model.urdf").string();
  std::ifstream in(urdf_file);
  if (!in) throw InputError(urdf_file, "not found or unreadable");
  std::ostringstream urdf;
  urdf << in.rdbuf();
  const auto mass = urdfValue(urdf.str(), "mass");
  if (!mass || !(*mass > 0.0)) throw InputError(urdf_file, "no positive <mass value=\"...\"/>");
  object.mass = *mass;
  if (const auto friction = urdfValue(urdf.str(), "lateral_friction"); friction && *friction > 0.0)
    object.friction = *friction;

  restAtSpot(object, spot);  // the mesh's bounding box centred on the spot
  return object;
}

}  // namespace tactex
