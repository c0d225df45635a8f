#pragma once
// Strict YAML reading shared by the models library's file formats (scene, capture). Private to
// models: yaml-cpp stays out of the public headers. Every problem is an InputError on one line,
// "NAME:LINE: KEY.PATH: problem".
//
// Scalar rules: quoted scalars are strings. Numbers follow the YAML 1.2 core schema (1, -2.5, .5,
// 1.0e-3, .inf, .nan) and must be finite; integers are digits with an optional sign; only true and
// false are booleans; anything else unquoted is a string.

#include <tactex/models/image.hpp>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tactex::yaml_check {

/// The document being read: its name in messages and the folder its relative paths start from.
struct Source {
  std::string name;
  std::filesystem::path dir;
};

/// A YAML node with its key path (e.g. "objects[2].shape.size") and its 1-based line.
struct Value {
  YAML::Node node;
  std::string path;
  int line = 1;
  std::shared_ptr<const Source> source;
};

/// The file's text; InputError "PATH: cannot read file".
std::string readFile(const std::string& path);
/// The document's root; malformed YAML is an InputError "NAME:LINE: malformed YAML: ...".
Value parse(const std::string& text, Source source);

[[noreturn]] void fail(const Value& v, const std::string& problem);
/// "a string", "a list of 2", "a number (3.5)", ... for "expected X, got Y".
std::string describe(const YAML::Node& n);
std::string join(const std::vector<std::string>& names);  // "a, b, c"

bool isNumber(const YAML::Node& n);  // also .inf and .nan, which number() rejects
bool isText(const YAML::Node& n);    // a scalar that is neither a number nor a boolean

enum class Bound { kAny, kPositive, kNonNegative };

double number(const Value& v, Bound bound = Bound::kAny);
int integer(const Value& v, Bound bound = Bound::kAny);
int integer(const Value& v, int lo, int hi);  // "must be in LO..HI (got X)"
bool boolean(const Value& v);
std::string text(const Value& v);  // a non-empty string

/// One of a fixed set of names, e.g. a sensor model; `what` names the set in messages.
template <typename E>
E choice(const Value& v, const std::string& what, const std::vector<std::pair<std::string, E>>& options) {
  const std::string name = text(v);
  std::vector<std::string> names;
  for (const auto& [option, value] : options) {
    if (option == name) return value;
    names.push_back(option);
  }
  fail(v, "unknown " + what + " '" + name + "' (allowed: " + join(names) + ")");
}

/// A list's elements; `of_what` completes "expected a list of ..." (e.g. "objects").
std::vector<Value> items(const Value& v, const std::string& of_what);
/// Exactly n elements.
std::vector<Value> items(const Value& v, size_t n, const std::string& of_what);
/// A list of exactly n numbers.
std::vector<double> numbers(const Value& v, size_t n, Bound bound = Bound::kAny);

/// A YAML map read key by key. Rejects repeated keys, and keys outside the allowed set (given at
/// construction, or later with allow() when they depend on a value such as a shape type).
class Map {
 public:
  /// kNames: keys are plain (unquoted) names. kAnyText: any non-empty scalar, e.g. object ids.
  enum class Keys { kNames, kAnyText };
  struct Entry {
    std::string key;
    Value value;  // reported at its key's line
  };

  explicit Map(const Value& v, Keys keys = Keys::kNames);
  Map(const Value& v, std::initializer_list<const char*> allowed);

  void allow(std::initializer_list<const char*> allowed) const;
  std::optional<Value> get(const std::string& key) const;
  Value require(const std::string& key) const;  // "missing required key 'KEY'" at the map
  /// The key's value, or the map itself when the key is absent: where to point a message at.
  Value where(const std::string& key) const;
  const Value& self() const { return self_; }
  const std::vector<Entry>& entries() const { return entries_; }

  // Optional keys with their defaults.
  double number(const std::string& key, double fallback, Bound bound = Bound::kAny) const;
  int integer(const std::string& key, int fallback, Bound bound = Bound::kAny) const;
  bool boolean(const std::string& key, bool fallback) const;

 private:
  Value self_;
  std::vector<Entry> entries_;
};

// ---- Values shared by the file formats -------------------------------------------------------

template <int N>
Eigen::Matrix<double, N, 1> vector(const Value& v, Bound bound = Bound::kAny) {
  const std::vector<double> x = numbers(v, N, bound);
  return Eigen::Map<const Eigen::Matrix<double, N, 1>>(x.data());
}
template <int N>
Eigen::Matrix<double, N, 1> vector(const std::optional<Value>& v, const Eigen::Matrix<double, N, 1>& fallback,
                                   Bound bound = Bound::kAny) {
  return v ? vector<N>(*v, bound) : fallback;
}

inline Rgb8 color(const Value& v) {
  std::uint8_t rgb[3] = {0, 0, 0};
  const std::vector<Value> elements = items(v, 3, "integers 0..255 (r, g, b)");
  for (size_t i = 0; i < 3; ++i) rgb[i] = static_cast<std::uint8_t>(integer(elements[i], 0, 255));
  return {rgb[0], rgb[1], rgb[2]};
}
inline Rgb8 color(const std::optional<Value>& v, Rgb8 fallback) { return v ? color(*v) : fallback; }

}  // namespace tactex::yaml_check
