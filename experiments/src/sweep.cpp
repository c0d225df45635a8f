#include <tactex/experiments/sweep.hpp>

#include <tactex/models/error.hpp>
#include <tactex/models/scene_generator.hpp>
#include <tactex/models/scene_io.hpp>
#include <tactex/models/terrain_io.hpp>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace tactex::experiments {

namespace fs = std::filesystem;

namespace {

std::string readFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, what + " not found or unreadable");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

[[noreturn]] void fail(const std::string& name, const YAML::Node& at, const std::string& key, const std::string& problem) {
  const int line = at.IsDefined() ? at.Mark().line + 1 : 0;
  throw InputError(name + (line > 0 ? ":" + std::to_string(line) : "") + ": " + key + ": " + problem);
}

/// 64-bit FNV-1a of the text, then SplitMix64's finaliser (well-mixed bits for seeds and ids).
std::uint64_t hashText(const std::string& text, std::uint64_t salt) {
  std::uint64_t h = 1469598103934665603ull ^ salt;
  for (const unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  h += 0x9e3779b97f4a7c15ull;
  h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
  h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
  return h ^ (h >> 31);
}

/// Sets `dotted` (below the file's own word) in a YAML document, creating maps on the way; the
/// value is parsed as YAML (so "0.5" is a number, "[1, 2]" a list).
void setPath(YAML::Node root, const std::vector<std::string>& path, const std::string& value) {
  YAML::Node node = root;
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    YAML::Node child = node[path[k]];
    if (!child.IsDefined() || child.IsNull()) node[path[k]] = YAML::Node(YAML::NodeType::Map);
    node.reset(node[path[k]]);
  }
  node[path.back()] = YAML::Load(value);
}

std::vector<std::string> split(const std::string& dotted) {
  std::vector<std::string> out;
  std::string part;
  std::istringstream in(dotted);
  while (std::getline(in, part, '.')) out.push_back(part);
  return out;
}

/// base.generator (with the trial's values) as generator settings, strictly.
SceneGeneratorSettings readGenerator(const YAML::Node& node, const std::string& context, const std::string& data_dir) {
  SceneGeneratorSettings g;
  g.procedural = false;
  bool objects_given = false;
  for (const auto& item : node) {
    const std::string key = item.first.as<std::string>();
    const YAML::Node& v = item.second;
    const auto number = [&]() {
      try {
        return v.as<double>();
      } catch (const YAML::Exception&) {
        fail(context, v, "generator." + key, "expected a number");
      }
    };
    if (key == "num_objects") {
      const double n = number();
      if (n != std::floor(n)) fail(context, v, "generator.num_objects", "expected an integer");
      g.num_objects = static_cast<int>(n);
    } else if (key == "objects_from") {
      if (!v.IsSequence() || v.size() == 0) fail(context, v, "generator.objects_from", "expected a list of procedural / ycb");
      objects_given = true;
      for (const auto& o : v) {
        const std::string from = o.IsScalar() ? o.Scalar() : "";
        if (from == "procedural") g.procedural = true;
        else if (from == "ycb") {
          if (data_dir.empty()) fail(context, o, "generator.objects_from", "ycb needs TACTEX_DATA_DIR (objects/ycb)");
          g.ycb_folder = (fs::path(data_dir) / "objects" / "ycb").string();
        } else {
          fail(context, o, "generator.objects_from", "unknown source '" + from + "' (procedural, ycb)");
        }
      }
    } else if (key == "min_size") g.min_size = number();
    else if (key == "max_size") g.max_size = number();
    else if (key == "min_height") g.min_height = number();
    else if (key == "max_height") g.max_height = number();
    else if (key == "min_gap") g.min_gap = number();
    else if (key == "reach_margin") g.reach_margin = number();
    else fail(context, v, "generator." + key,
              "unknown key (num_objects, objects_from, min_size, max_size, min_height, max_height, min_gap, reach_margin)");
  }
  if (!objects_given) g.procedural = true;
  if (const std::string p = g.validate(); !p.empty()) throw InputError(context, "generator: " + p);
  return g;
}

}  // namespace

SweepSpec parseSweep(const std::string& yaml_text, const std::string& name, const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(name + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(name, "a sweep must be a map with base and parameters");
  SweepSpec spec;
  spec.source = name;
  const auto path = [&](const std::string& p) { return fs::absolute(fs::path(base_dir) / p).lexically_normal().string(); };
  for (const auto& item : root) {
    const std::string key = item.first.as<std::string>();
    const YAML::Node& v = item.second;
    if (key == "base") {
      if (!v.IsMap()) fail(name, v, "base", "expected a map");
      for (const auto& b : v) {
        const std::string k = b.first.as<std::string>();
        const YAML::Node& bv = b.second;
        if (k == "generator") {
          if (!bv.IsMap()) fail(name, bv, "base.generator", "expected a map (num_objects, objects_from, ...)");
          YAML::Emitter e;
          e << bv;
          spec.generator = e.c_str();
          continue;
        }
        if (!bv.IsScalar() || bv.Scalar().empty()) fail(name, bv, "base." + k, "expected a name");
        if (k == "pushes") {
          int n = 0;
          try {
            n = bv.as<int>();
          } catch (const YAML::Exception&) {
          }
          if (n < 1) fail(name, bv, "base.pushes", "expected an integer >= 1");
          spec.pushes = n;
          continue;
        }
        if (k == "model") {
          spec.model = bv.Scalar();
          if (spec.model != "superquadric" && spec.model != "surface") fail(name, bv, "base.model", "expected superquadric or surface");
          continue;
        }
        if (k == "scene") spec.scene = path(bv.Scalar());
        else if (k == "config") spec.config = path(bv.Scalar());
        else if (k == "command") spec.command = bv.Scalar();
        else fail(name, bv, "base." + k, "unknown key (scene, config, command, generator, pushes, model)");
      }
    } else if (key == "parameters") {
      if (!v.IsMap()) fail(name, v, "parameters", "expected a map of dotted keys to lists of values");
      for (const auto& p : v) {
        SweepParameter parameter;
        parameter.key = p.first.as<std::string>();
        const std::string file = parameter.key.substr(0, parameter.key.find('.'));
        if ((file != "config" && file != "scene" && file != "generator") || parameter.key.find('.') == std::string::npos)
          fail(name, p.second, "parameters." + parameter.key, "a parameter must start with config., scene. or generator.");
        if (!p.second.IsSequence() || p.second.size() == 0)
          fail(name, p.second, "parameters." + parameter.key, "expected a non-empty list of values");
        for (const auto& value : p.second) {
          if (!value.IsScalar()) fail(name, value, "parameters." + parameter.key, "values must be scalars");
          parameter.values.push_back(value.Scalar());
        }
        spec.parameters.push_back(std::move(parameter));
      }
    } else if (key == "mode") {
      const std::string m = v.IsScalar() ? v.Scalar() : "";
      if (m == "grid") spec.mode = SweepSpec::Mode::kGrid;
      else if (m == "list") spec.mode = SweepSpec::Mode::kList;
      else fail(name, v, "mode", "expected grid or list");
    } else if (key == "repetitions" || key == "seed") {
      long n = -1;
      try {
        n = v.IsScalar() ? v.as<long>() : -1;
      } catch (const YAML::Exception&) {
      }
      if (key == "repetitions" && n < 1) fail(name, v, key, "expected an integer >= 1");
      if (key == "seed" && n < 0) fail(name, v, key, "expected an integer >= 0");
      if (key == "repetitions") spec.repetitions = static_cast<int>(n);
      else spec.seed = static_cast<std::uint64_t>(n);
    } else {
      fail(name, v, key, "unknown key (base, parameters, mode, repetitions, seed)");
    }
  }
  if (spec.command != "explore" && spec.command != "push-test" && spec.command != "noise-test" && spec.command != "inspect" &&
      spec.command != "rocks")
    throw InputError(name, "base.command: '" + spec.command + "' cannot be swept (explore, push-test, noise-test, inspect, rocks)");
  if (spec.command == "rocks") {  // a terrain scene and its seed: no configuration, no table-top generator
    if (spec.scene.empty()) throw InputError(name, "base.scene: rocks needs a terrain scene (tactex-scene/2)");
    if (!spec.config.empty() || !spec.generator.empty())
      throw InputError(name, "base: rocks takes no config or generator (the terrain scene's rocks.generate draws the rocks)");
    for (const SweepParameter& p : spec.parameters)
      if (p.key.rfind("scene.", 0) != 0) throw InputError(name, "parameters." + p.key + ": rocks sweeps change scene. keys only");
  }
  if (spec.mode == SweepSpec::Mode::kList)
    for (const SweepParameter& p : spec.parameters)
      if (p.values.size() != spec.parameters.front().values.size())
        throw InputError(name, "parameters." + p.key + ": list mode needs lists of equal length (" + std::to_string(p.values.size()) +
                                   " values, " + spec.parameters.front().key + " has " +
                                   std::to_string(spec.parameters.front().values.size()) + ")");
  std::set<std::string> seen;
  for (const SweepParameter& p : spec.parameters) {
    if (!seen.insert(p.key).second) throw InputError(name, "parameters." + p.key + ": given twice");
    if (p.key.rfind("generator.", 0) == 0 && spec.generator.empty())
      throw InputError(name, "parameters." + p.key + ": the sweep has no base.generator");
  }
  return spec;
}

SweepSpec loadSweep(const std::string& path) {
  return parseSweep(readFile(path, "sweep file"), path, fs::path(path).parent_path().string());
}

std::vector<Trial> sweepTrials(const SweepSpec& spec) {
  std::vector<std::vector<std::pair<std::string, std::string>>> combinations{{}};
  if (spec.mode == SweepSpec::Mode::kGrid) {
    for (const SweepParameter& p : spec.parameters) {
      std::vector<std::vector<std::pair<std::string, std::string>>> next;
      for (const auto& c : combinations)
        for (const std::string& v : p.values) {
          next.push_back(c);
          next.back().emplace_back(p.key, v);
        }
      combinations = std::move(next);
    }
  } else if (!spec.parameters.empty()) {
    combinations.assign(spec.parameters.front().values.size(), {});
    for (size_t i = 0; i < combinations.size(); ++i)
      for (const SweepParameter& p : spec.parameters) combinations[i].emplace_back(p.key, p.values[i]);
  }
  std::vector<Trial> trials;
  for (const auto& c : combinations)
    for (int r = 0; r < spec.repetitions; ++r) {
      Trial t;
      t.values = c;
      t.repetition = r;
      for (const auto& [k, v] : c) t.key += k + "=" + v + " ";
      t.key += "rep=" + std::to_string(r);
      char id[17];
      std::snprintf(id, sizeof id, "%016llx", static_cast<unsigned long long>(hashText(t.key, 0)));
      t.id = id;
      t.seed = hashText(t.key, spec.seed) >> 11;  // 53 bits: exact in JSON and YAML readers
      trials.push_back(std::move(t));
    }
  return trials;
}

std::vector<Trial> shardTrials(const std::vector<Trial>& trials, int index, int count) {
  if (count < 1 || index < 0 || index >= count)
    throw std::invalid_argument("shardTrials: shard " + std::to_string(index) + " of " + std::to_string(count));
  std::vector<Trial> out;
  for (size_t k = static_cast<size_t>(index); k < trials.size(); k += static_cast<size_t>(count)) out.push_back(trials[k]);
  return out;
}

TrialInputs trialInputs(const SweepSpec& spec, const Trial& trial, const TrialContext& context) {
  YAML::Node scene = YAML::Load(spec.scene.empty() ? context.embedded_scene_yaml : readFile(spec.scene, "scene file"));
  YAML::Node config = spec.config.empty() ? YAML::Node(YAML::NodeType::Map) : YAML::Load(readFile(spec.config, "configuration"));
  if (config.IsNull()) config = YAML::Node(YAML::NodeType::Map);
  YAML::Node generator = spec.generator.empty() ? YAML::Node() : YAML::Load(spec.generator);
  for (const auto& [key, value] : trial.values) {
    std::vector<std::string> path = split(key);
    const std::string file = path.front();
    path.erase(path.begin());
    try {
      setPath(file == "scene" ? scene : file == "config" ? config : generator, path, value);
    } catch (const YAML::Exception& e) {
      throw InputError(spec.source, "parameters." + key + ": cannot set " + value + " (" + e.msg + ")");
    }
  }
  TrialInputs in;
  const std::string where = spec.source + " (trial " + trial.key + ")";
  if (spec.command == "rocks") {
    YAML::Emitter text;
    text << scene;
    in.terrain_yaml = text.c_str();
    in.scene_name = spec.scene + " [" + trial.key + "]";
    in.settings.seed = trial.seed;
    (void)parseTerrainScene(in.terrain_yaml, where, trial.seed);  // every value checked before the trial runs
    return in;
  }
  const std::string scene_dir = spec.scene.empty() ? "." : fs::path(spec.scene).parent_path().string();
  in.scene_name = (spec.scene.empty() ? std::string("tabletop.yaml (embedded)") : spec.scene) + " [" + trial.key + "]";
  YAML::Emitter scene_text, config_text;
  scene_text << scene;
  config_text << config;
  in.scene = parseScene(scene_text.c_str(), where, scene_dir);
  if (generator.IsDefined() && !generator.IsNull())
    in.scene = generateScene(in.scene, readGenerator(generator, where, context.data_dir), trial.seed);
  in.settings = parseExploreSettings(config_text.c_str(), where);
  in.settings.seed = trial.seed;
  if (const std::string p = in.settings.validate(); !p.empty()) throw InputError(where, p);
  return in;
}

}  // namespace tactex::experiments
