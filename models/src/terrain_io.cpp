// Terrain scene files, format "tactex-scene/2" (notebooks_docs/scene-format.md, "Terrain scenes").

#include "yaml_check.hpp"

#include <tactex/models/error.hpp>
#include <tactex/models/terrain_io.hpp>

#include <filesystem>
#include <limits>

namespace fs = std::filesystem;

namespace tactex {
namespace {

using namespace yaml_check;

constexpr const char* kFormat = "tactex-scene/2";
constexpr double kPi = 3.14159265358979323846;

/// [lo, hi] with lo <= hi.
std::pair<double, double> range(const Value& v, Bound bound) {
  const std::vector<double> x = numbers(v, 2, bound);
  if (x[0] > x[1]) fail(v, "expected [min, max] with min <= max");
  return {x[0], x[1]};
}

TerrainSpec readTerrain(const Value& v) {
  const Map m(v, {"size", "cell", "roughness", "roughness_scale", "undulation", "undulation_scale", "friction", "color"});
  TerrainSpec t;
  t.size = vector<2>(m.get("size"), t.size, Bound::kPositive);                                  // m
  t.cell = m.number("cell", t.cell, Bound::kPositive);                                          // m
  t.roughness = m.number("roughness", t.roughness, Bound::kNonNegative);                        // m RMS
  t.roughness_scale = m.number("roughness_scale", t.roughness_scale, Bound::kPositive);         // m
  t.undulation = m.number("undulation", t.undulation, Bound::kNonNegative);                     // m RMS
  t.undulation_scale = m.number("undulation_scale", t.undulation_scale, Bound::kPositive);      // m
  t.friction = m.number("friction", t.friction, Bound::kNonNegative);
  t.color = color(m.get("color"), t.color);
  if (t.size.minCoeff() < 4.0 * t.cell) fail(m.where("cell"), "the patch must span at least 4 cells");
  if (t.size.x() * t.size.y() / (t.cell * t.cell) > 4e6) fail(m.where("cell"), "more than 4 million cells");
  return t;
}

RangeSensorSpec readRangeSensor(const Value& v) {
  const Map m(v, {"width", "height", "fov_deg", "camera_position", "look_at", "projector_offset", "noise",
                  "volume_origin", "code_step"});
  RangeSensorSpec s;
  s.width = m.integer("width", s.width, Bound::kPositive);     // pixels
  s.height = m.integer("height", s.height, Bound::kPositive);  // pixels
  s.fov_deg = m.number("fov_deg", s.fov_deg, Bound::kPositive);
  if (s.fov_deg >= 170.0) fail(m.where("fov_deg"), "must be below 170 degrees");
  s.camera_position = vector<3>(m.get("camera_position"), s.camera_position);  // m
  s.look_at = vector<3>(m.get("look_at"), s.look_at);                          // m
  s.projector_offset = m.number("projector_offset", s.projector_offset);       // m
  if (s.projector_offset == 0.0) fail(m.where("projector_offset"), "must not be 0 (a triangulation sensor)");
  s.noise = m.number("noise", s.noise, Bound::kNonNegative);               // m
  s.volume_origin = vector<3>(m.get("volume_origin"), s.volume_origin);    // m
  s.code_step = m.number("code_step", s.code_step, Bound::kPositive);      // m per code
  try {
    (void)lookAt(s.camera_position, s.look_at);
  } catch (const std::invalid_argument& e) {
    fail(m.where("look_at"), e.what());
  }
  return s;
}

RockGeneratorSpec readGenerator(const Value& v) {
  const Map m(v, {"count", "size", "max_burial", "touching", "placement_radius", "irregularity"});
  RockGeneratorSpec g;
  if (const auto count = m.get("count")) {
    const std::vector<Value> e = items(*count, 2, "integers [min, max]");
    g.min_count = integer(e[0], 0, 100);
    g.max_count = integer(e[1], 0, 100);
    if (g.min_count > g.max_count) fail(*count, "expected [min, max] with min <= max");
  }
  if (const auto size = m.get("size")) std::tie(g.min_size, g.max_size) = range(*size, Bound::kPositive);  // m
  g.max_burial = m.number("max_burial", g.max_burial, Bound::kNonNegative);
  if (g.max_burial >= 1.0) fail(m.where("max_burial"), "must be below 1 (a share of the height)");
  g.touching = m.number("touching", g.touching, Bound::kNonNegative);
  if (g.touching > 1.0) fail(m.where("touching"), "must be a probability in [0, 1]");
  g.placement_radius = m.number("placement_radius", g.placement_radius, Bound::kPositive);  // m
  g.irregularity = m.number("irregularity", g.irregularity, Bound::kNonNegative);
  if (g.irregularity > 0.4) fail(m.where("irregularity"), "must be at most 0.4");
  return g;
}

Rock readRock(const Value& v, const Heightfield& sand, const std::vector<Rock>& earlier) {
  const Map m(v, {"id", "a", "e", "irregularity", "shape_seed", "pose", "burial", "color"});
  Rock rock;
  const Value id = m.require("id");
  rock.id = text(id);
  for (size_t j = 0; j < earlier.size(); ++j)
    if (earlier[j].id == rock.id) fail(id, "duplicate id '" + rock.id + "' (also rocks[" + std::to_string(j) + "])");
  rock.a = vector<3>(m.require("a"), rock.a, Bound::kPositive);  // m, semi-axes
  rock.e = vector<2>(m.get("e"), rock.e, Bound::kPositive);
  if (rock.e.minCoeff() < 0.1 || rock.e.maxCoeff() > 2.0) fail(m.where("e"), "exponents must be in [0.1, 2]");
  rock.irregularity = m.number("irregularity", rock.irregularity, Bound::kNonNegative);
  if (rock.irregularity > 0.4) fail(m.where("irregularity"), "must be at most 0.4");
  rock.shape_seed = static_cast<std::uint64_t>(m.integer("shape_seed", 0, Bound::kNonNegative));
  rock.color = color(m.get("color"), rock.color);
  const double burial = m.number("burial", 0.0, Bound::kNonNegative);
  if (burial >= 1.0) fail(m.where("burial"), "must be below 1 (a share of the height)");
  const Map pose(m.require("pose"), {"x", "y", "yaw_deg"});
  rock.mesh = makeRockMesh(rock);
  buryRock(rock, sand, number(pose.require("x")), number(pose.require("y")), pose.number("yaw_deg", 0.0) * kPi / 180.0,
           burial);
  rock.mass = 2600.0 * std::abs(signedVolume(rock.mesh));
  return rock;
}

}  // namespace

bool isTerrainSceneText(const std::string& yaml_text) {
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    return root.IsMap() && root["format"] && root["format"].IsScalar() && root["format"].Scalar() == kFormat;
  } catch (const YAML::Exception&) {
    return false;
  }
}

TerrainScene parseTerrainScene(const std::string& yaml_text, const std::string& name, std::optional<std::uint64_t> seed) {
  const Value root = parse(yaml_text, {name, fs::current_path()});
  const Map m(root, {"format", "seed", "terrain", "range_sensor", "rocks"});
  const Value format = m.require("format");
  if (text(format) != kFormat)
    fail(format, "unsupported format '" + format.node.Scalar() + "' (a terrain scene is " + kFormat + ")");
  TerrainScene scene;
  scene.source = name;
  scene.seed = seed ? *seed : static_cast<std::uint64_t>(m.integer("seed", 0, Bound::kNonNegative));
  scene.terrain = readTerrain(m.require("terrain"));
  scene.heightfield = makeHeightfield(scene.terrain, scene.seed);
  if (const auto sensor = m.get("range_sensor")) scene.sensor = readRangeSensor(*sensor);
  if (const auto rocks = m.get("rocks")) {
    if (rocks->node.IsMap()) {
      const Map r(*rocks, {"generate"});
      scene.rocks = generateRocks(readGenerator(r.require("generate")), scene.heightfield, scene.seed);
    } else {
      const std::vector<Value> list = items(*rocks, "rocks (or a map {generate: ...})");
      for (const Value& item : list) {
        scene.rocks.push_back(readRock(item, scene.heightfield, scene.rocks));
        scene.rocks.back().mask_value = static_cast<std::uint16_t>(scene.rocks.size());
      }
    }
  }
  if (const std::string problem = checkTerrainScene(scene); !problem.empty()) throw InputError(name, problem);
  return scene;
}

TerrainScene loadTerrainScene(const std::string& path, std::optional<std::uint64_t> seed) {
  if (!fs::exists(path)) throw InputError(path, "file not found");
  if (!fs::is_regular_file(path)) throw InputError(path, "not a regular file");
  return parseTerrainScene(readFile(path), path, seed);
}

}  // namespace tactex
