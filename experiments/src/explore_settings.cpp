#include "settings_fields.hpp"

#include <tactex/models/error.hpp>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

namespace tactex::experiments {

std::string ExploreLoopSettings::validate() const {
  if (frames < 1) return "frames must be >= 1";
  if (max_pushes < 1) return "max_pushes must be >= 1";
  if (max_objects < 1) return "max_objects must be >= 1";
  if (max_stuck_pushes < 1) return "max_stuck_pushes must be >= 1";
  if (max_landings < 0) return "max_landings must be >= 0";
  if (!std::isfinite(stop_rotation_deg)) return "stop_rotation_deg must be finite";
  if (growth_window < 0) return "growth_window must be >= 0";
  if (!(min_growth >= 0.0)) return "min_growth must be >= 0";
  if (!(known_overlap > 0.0 && known_overlap <= 1.0)) return "known_overlap must be in (0, 1]";
  if (!(tried_distance >= 0.0)) return "tried_distance must be >= 0";
  if (min_model_points < 1) return "min_model_points must be >= 1";
  return "";
}

std::string RefineSection::validate() const {
  if (const std::string p = model.multiview.validate(); !p.empty()) return "solver." + p;  // the YAML's nesting
  return model.validate();
}

perception::SceneTrackerSettings defaultTracking() {
  perception::SceneTrackerSettings t;
  t.projection.see_through_tolerance = 0.015;
  return t;
}

perception::SceneTrackerSettings ExploreSettings::trackerSettings() const {
  perception::SceneTrackerSettings t = tracking;
  t.observation = filter;
  t.plane = perception.plane;
  t.plane.seed = seed;
  t.candidates = perception.candidates;
  return t;
}

perception::ScenePerceptionSettings ExploreSettings::scenePerceptionSettings() const {
  const perception::SceneTrackerSettings t = trackerSettings();
  return {t.observation.noisy_pixels, t.plane, t.candidates};
}

std::string ExploreSettings::validate() const {
  const auto in = [](const char* section, const std::string& p) { return p.empty() ? p : std::string(section) + "." + p; };
  if (std::string p = in("filter", filter.validate()); !p.empty()) return p;
  if (std::string p = in("perception.plane", perception.plane.validate()); !p.empty()) return p;
  if (std::string p = in("perception.candidates", perception.candidates.validate()); !p.empty()) return p;
  if (std::string p = in("perception.initial_push", perception.initial_push.validate()); !p.empty()) return p;
  if (std::string p = in("tracking", tracking.validate()); !p.empty()) return p;
  if (std::string p = in("planner", planning.planner.validate()); !p.empty()) return p;
  if (std::string p = in("planner.push", planning.push.validate()); !p.empty()) return p;
  if (std::string p = in("planner.footprint", planning.footprint.validate()); !p.empty()) return p;
  if (std::string p = in("planner.turn_response", planning.turn_response.validate()); !p.empty()) return p;
  if (!(planning.min_height > 0.0 && planning.max_height >= planning.min_height && planning.height_fraction > 0.0 &&
        planning.tip_fraction > 0.0 && planning.max_rotation_shift > 0.0 &&
        planning.rotation_shift_slack >= 1.0))
    return "planner.push: need 0 < min_height <= max_height, height_fraction > 0, tip_fraction > 0, max_rotation_shift > 0 "
           "and rotation_shift_slack >= 1";
  if (!(planning.obstacles.support_margin >= 0.0 && planning.obstacles.max_height > planning.obstacles.support_margin &&
        planning.obstacles.own_distance >= 0.0 && planning.obstacles.support_tolerance > 0.0))
    return "planner.obstacles: need 0 <= support_margin < max_height, own_distance >= 0, support_tolerance > 0";
  if (std::string p = in("explore", explore.validate()); !p.empty()) return p;
  if (std::string p = in("refine", refine.validate()); !p.empty()) return p;
  return "";
}

namespace {

/// Fills the settings from a YAML document, strictly: every key must be one the visitor knows.
class YamlReader {
 public:
  YamlReader(YAML::Node root, std::string name) : name_(std::move(name)) {
    if (!root.IsMap() && !root.IsNull()) fail(root, "", "the configuration must be a map of sections");
    stack_.push_back({root, "", {}});
  }

  void finish() { checkKeys(); }

  template <typename F>
  void section(const char* key, F body) {
    const std::optional<YAML::Node> n = get(key);
    if (!n || n->IsNull()) return;  // an empty section keeps its defaults
    if (!n->IsMap()) fail(*n, path(key), "expected a map, got " + describe(*n));
    stack_.push_back({*n, path(key), {}});
    body();
    checkKeys();
    stack_.pop_back();
  }

  void value(const char* key, double& x) {
    if (const auto n = get(key)) x = number(*n, path(key));
  }
  void value(const char* key, int& x) {
    if (const auto n = get(key)) x = static_cast<int>(integer(*n, path(key), -2147483647L, 2147483647L));
  }
  void value(const char* key, long& x) {
    if (const auto n = get(key)) x = integer(*n, path(key), -9007199254740991L, 9007199254740991L);
  }
  void value(const char* key, std::uint64_t& x) {
    if (const auto n = get(key)) x = static_cast<std::uint64_t>(integer(*n, path(key), 0, 9007199254740991L));
  }
  void value(const char* key, bool& x) {
    const std::optional<YAML::Node> found = get(key);
    if (!found) return;
    const YAML::Node& n = *found;
    const std::string t = n.IsScalar() ? n.Scalar() : "";
    if (t != "true" && t != "false") fail(n, path(key), "expected true or false, got " + describe(n));
    x = t == "true";
  }
  void value(const char* key, std::string& x) {
    const std::optional<YAML::Node> found = get(key);
    if (!found) return;
    const YAML::Node& n = *found;
    if (!n.IsScalar() || n.Scalar().empty()) fail(n, path(key), "expected a name, got " + describe(n));
    x = n.Scalar();
  }
  void value(const char* key, std::vector<double>& x) {
    const std::optional<YAML::Node> found = get(key);
    if (!found) return;
    const YAML::Node& n = *found;
    if (!n.IsSequence()) fail(n, path(key), "expected a list of numbers, got " + describe(n));
    std::vector<double> out;
    for (size_t i = 0; i < n.size(); ++i) out.push_back(number(n[i], path(key) + "[" + std::to_string(i) + "]"));
    x = std::move(out);
  }
  template <typename E>
  void choice(const char* key, E& x, const Names<E>& names) {
    const std::optional<YAML::Node> found = get(key);
    if (!found) return;
    const YAML::Node& n = *found;
    std::string allowed;
    for (const auto& [name, e] : names) {
      if (n.IsScalar() && n.Scalar() == name) {
        x = e;
        return;
      }
      allowed += (allowed.empty() ? "" : ", ") + std::string(name);
    }
    fail(n, path(key), "unknown value " + describe(n) + " (allowed: " + allowed + ")");
  }

 private:
  struct Level {
    YAML::Node node;
    std::string path;
    std::vector<std::string> known;
  };

  std::string path(const char* key) const {
    return stack_.back().path.empty() ? std::string(key) : stack_.back().path + "." + key;
  }
  std::optional<YAML::Node> get(const char* key) {
    Level& level = stack_.back();
    level.known.emplace_back(key);
    if (!level.node.IsMap()) return std::nullopt;
    for (auto it = level.node.begin(); it != level.node.end(); ++it)
      if (it->first.IsScalar() && it->first.Scalar() == key) return it->second;
    return std::nullopt;
  }
  void checkKeys() const {
    const Level& level = stack_.back();
    if (!level.node.IsMap()) return;
    std::set<std::string> seen;
    for (auto it = level.node.begin(); it != level.node.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : "?";
      const std::string where = level.path.empty() ? key : level.path + "." + key;
      if (!seen.insert(key).second) fail(it->first, where, "repeated key");
      bool known = false;
      for (const std::string& k : level.known) known = known || k == key;
      if (!known) {
        std::string allowed;
        for (const std::string& k : level.known) allowed += (allowed.empty() ? "" : ", ") + k;
        fail(it->first, where, "unknown key (allowed here: " + allowed + ")");
      }
    }
  }
  static std::string describe(const YAML::Node& n) {
    if (n.IsMap()) return "a map";
    if (n.IsSequence()) return "a list";
    if (n.IsNull()) return "nothing";
    return "'" + n.Scalar() + "'";
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& where, const std::string& problem) const {
    const int line = n.Mark().line >= 0 ? n.Mark().line + 1 : 1;
    throw InputError(name_ + ":" + std::to_string(line) + ": " + (where.empty() ? "" : where + ": ") + problem);
  }
  double number(const YAML::Node& n, const std::string& where) const {
    const std::string t = n.IsScalar() ? n.Scalar() : "";
    char* end = nullptr;
    const double x = t.empty() ? NAN : std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(x) || n.Tag() == "!")  // "!": a quoted string
      fail(n, where, "expected a finite number, got " + describe(n));
    return x;
  }
  long integer(const YAML::Node& n, const std::string& where, long lo, long hi) const {
    const std::string t = n.IsScalar() ? n.Scalar() : "";
    char* end = nullptr;
    const long x = t.empty() ? 0 : std::strtol(t.c_str(), &end, 10);
    if (t.empty() || end != t.c_str() + t.size() || n.Tag() == "!") fail(n, where, "expected an integer, got " + describe(n));
    if (x < lo || x > hi) fail(n, where, "out of range (got " + t + ")");
    return x;
  }

  std::string name_;
  std::vector<Level> stack_;
};

/// The settings as JSON, key for key.
class JsonWriter {
 public:
  nlohmann::json root = nlohmann::json::object();

  template <typename F>
  void section(const char* key, F body) {
    stack_.push_back(key);
    body();
    stack_.pop_back();
  }
  template <typename T>
  void value(const char* key, const T& x) {
    at()[key] = x;
  }
  template <typename E>
  void choice(const char* key, const E& x, const Names<E>& names) {
    for (const auto& [name, e] : names)
      if (e == x) at()[key] = name;
  }

 private:
  nlohmann::json& at() {
    nlohmann::json* j = &root;
    for (const char* k : stack_) j = &(*j)[k];
    return *j;
  }
  std::vector<const char*> stack_;
};

}  // namespace

ExploreSettings parseExploreSettings(const std::string& yaml_text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(name + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  ExploreSettings settings;
  YamlReader reader(root, name);
  visitFields(reader, settings);
  reader.finish();
  if (const std::string problem = settings.validate(); !problem.empty()) throw InputError(name, problem);
  return settings;
}

ExploreSettings loadExploreSettings(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot read the configuration file");
  std::ostringstream text;
  text << in.rdbuf();
  return parseExploreSettings(text.str(), path);
}

std::string exploreSettingsJson(const ExploreSettings& settings) {
  JsonWriter writer;
  ExploreSettings copy = settings;  // the visitors take fields by reference; the writer only reads them
  visitFields(writer, copy);
  return writer.root.dump();
}

}  // namespace tactex::experiments
