#include <tactex/models/scene_generator.hpp>

#include <tactex/models/error.hpp>
#include <tactex/models/footprint.hpp>
#include <tactex/models/mesh.hpp>
#include <tactex/models/preview.hpp>
#include <tactex/models/scene_io.hpp>
#include <tactex/models/ycb.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace tactex {

std::string SceneGeneratorSettings::validate() const {
  if (num_objects < 0 || num_objects > 50) return "num_objects must be 0..50";
  if (!procedural && ycb_folder.empty()) return "no object pool: procedural is off and no ycb_folder is given";
  if (!(min_size > 0.0 && max_size >= min_size && min_height > 0.0 && max_height >= min_height))
    return "need 0 < min_size <= max_size and 0 < min_height <= max_height";
  if (!(half_x > 0.0 && half_y > 0.0)) return "half_x and half_y must be positive";
  if (!(min_gap >= 0.0 && reach_margin >= 0.0)) return "min_gap and reach_margin must be >= 0";
  if (attempts < 1 || restarts < 1) return "attempts and restarts must be >= 1";
  return "";
}


Scene generateScene(const Scene& base, const SceneGeneratorSettings& s, std::uint64_t seed) {
  if (const std::string p = s.validate(); !p.empty()) throw std::invalid_argument("SceneGeneratorSettings: " + p);
  std::vector<SceneObject> meshes;  // loaded once, placed many times
  if (!s.ycb_folder.empty())
    for (const std::string& name : ycbObjectNames()) meshes.push_back(loadYcbObject(s.ycb_folder, name));
  const int kinds = (s.procedural ? 2 : 0) + static_cast<int>(meshes.size());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> size(s.min_size, s.max_size), height(s.min_height, s.max_height);
  const double hx = std::max(0.0, std::min(s.half_x, 0.5 * base.table.size.x() - 0.5 * s.max_size));
  const double hy = std::max(0.0, std::min(s.half_y, 0.5 * base.table.size.y() - 0.5 * s.max_size));
  std::uniform_real_distribution<double> x(-hx, hx), y(-hy, hy), yaw(-M_PI, M_PI);
  std::uniform_int_distribution<int> kind(0, kinds - 1);
  for (int restart = 0; restart < s.restarts; ++restart) {
    Scene scene = base;
    scene.objects.clear();
    scene.source = base.source + " (generated: " + std::to_string(s.num_objects) + " objects, seed " + std::to_string(seed) + ")";
    for (int k = 0; k < s.num_objects; ++k) {
      bool placed = false;
      for (int attempt = 0; attempt < s.attempts && !placed; ++attempt) {
        SceneObject o;
        const int which = kind(rng);
        if (s.procedural && which == 0) {
          o.id = "o" + std::to_string(k);
          o.shape.type = ShapeSpec::Type::kBox;
          o.shape.size = Eigen::Vector3d(size(rng), size(rng), height(rng));
          o.mesh = makeBox(o.shape.size);
        } else if (s.procedural && which == 1) {
          o.id = "o" + std::to_string(k);
          o.shape.type = ShapeSpec::Type::kCylinder;
          o.shape.radius = 0.5 * size(rng);
          o.shape.height = height(rng);
          o.mesh = makeCylinder(o.shape.radius, o.shape.height);
        } else {
          o = meshes[static_cast<size_t>(which - (s.procedural ? 2 : 0))];
          o.id += "_" + std::to_string(k);  // the same mesh may come twice
        }
        restAtSpot(o, Pose2{x(rng), y(rng), yaw(rng)});
        o.mask_value = static_cast<std::uint16_t>(k + 1);
        o.color = instanceColor(o.mask_value);
        const double r = std::hypot(o.rest.x - base.robot.base.x(), o.rest.y - base.robot.base.y());
        bool ok = r > base.robot.reach_min + s.reach_margin && r < base.robot.reach_max - s.reach_margin;
        const Polygon2 mine = footprint(o.mesh, o.T_world_object);
        for (const SceneObject& other : scene.objects)
          ok = ok && polygonDistance(mine, footprint(other.mesh, other.T_world_object)) > s.min_gap;
        if (!ok) continue;
        scene.objects.push_back(std::move(o));
        if (checkScene(scene).empty()) placed = true;
        else scene.objects.pop_back();
      }
      if (!placed) break;
    }
    if (static_cast<int>(scene.objects.size()) == s.num_objects) return scene;
  }
  throw InputError(base.source.empty() ? "scene generator" : base.source,
                   "cannot place " + std::to_string(s.num_objects) + " objects " + std::to_string(s.min_gap) + " m apart within reach");
}

}  // namespace tactex
