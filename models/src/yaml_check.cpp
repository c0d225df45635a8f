#include "yaml_check.hpp"

#include <tactex/models/error.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <regex>

namespace tactex::yaml_check {
namespace {

std::string oneLine(std::string s) {
  std::replace_if(s.begin(), s.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return s;
}

int lineOf(const YAML::Node& n, int fallback) {
  const YAML::Mark mark = n.Mark();
  return mark.is_null() ? fallback : mark.line + 1;
}

/// Plain (unquoted) scalars may be numbers or booleans; quoted ones are always strings.
bool isPlain(const YAML::Node& n) { return n.IsScalar() && n.Tag() != "!"; }
bool isBoolean(const YAML::Node& n) { return isPlain(n) && (n.Scalar() == "true" || n.Scalar() == "false"); }

std::optional<double> parseNumber(const YAML::Node& n) {
  static const std::regex kDecimal(R"([-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?)");
  static const std::regex kInfinity(R"([-+]?\.(inf|Inf|INF))");
  static const std::regex kNan(R"(\.(nan|NaN|NAN))");
  if (!isPlain(n)) return std::nullopt;
  const std::string& s = n.Scalar();
  if (std::regex_match(s, kDecimal)) return std::strtod(s.c_str(), nullptr);  // too large: +-inf
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (std::regex_match(s, kInfinity)) return s[0] == '-' ? -kInf : kInf;
  if (std::regex_match(s, kNan)) return std::numeric_limits<double>::quiet_NaN();
  return std::nullopt;
}

void checkBound(const Value& v, double x, Bound bound) {
  if (bound == Bound::kPositive && !(x > 0)) fail(v, "must be positive (got " + v.node.Scalar() + ")");
  if (bound == Bound::kNonNegative && !(x >= 0)) fail(v, "must not be negative (got " + v.node.Scalar() + ")");
}

Value item(const Value& v, size_t i) {
  const YAML::Node n = v.node[i];
  return {n, v.path + "[" + std::to_string(i) + "]", lineOf(n, v.line), v.source};
}

}  // namespace

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad() || !in.is_open()) throw InputError(path, "cannot read file");
  return text;
}

Value parse(const std::string& text, Source source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const std::string line = e.mark.is_null() ? "" : ":" + std::to_string(e.mark.line + 1);
    throw InputError(source.name + line + ": malformed YAML: " + oneLine(e.msg));
  }
  return {root, "", lineOf(root, 1), std::make_shared<const Source>(std::move(source))};
}

void fail(const Value& v, const std::string& problem) {
  std::string message = v.source->name + ":" + std::to_string(v.line) + ": ";
  if (!v.path.empty()) message += v.path + ": ";
  throw InputError(message + oneLine(problem));
}

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list of " + std::to_string(n.size());
  if (n.IsMap()) return "a map";
  if (isBoolean(n)) return "a boolean";
  if (parseNumber(n)) return "a number (" + n.Scalar() + ")";
  return "a string";
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

bool isNumber(const YAML::Node& n) { return parseNumber(n).has_value(); }
bool isText(const YAML::Node& n) { return n.IsScalar() && !isBoolean(n) && !isNumber(n); }

// ---- Scalars ------------------------------------------------------------------------------------

double number(const Value& v, Bound bound) {
  const std::optional<double> x = parseNumber(v.node);
  if (!x) fail(v, "expected a number, got " + describe(v.node));
  if (!std::isfinite(*x)) fail(v, "must be finite (got " + v.node.Scalar() + ")");
  checkBound(v, *x, bound);
  return *x;
}

int integer(const Value& v, int lo, int hi) {
  static const std::regex kInteger("[-+]?[0-9]+");
  if (!isPlain(v.node) || !std::regex_match(v.node.Scalar(), kInteger))
    fail(v, "expected an integer, got " + describe(v.node));
  const std::string& s = v.node.Scalar();
  errno = 0;
  const long long x = std::strtoll(s.c_str(), nullptr, 10);
  if (errno == ERANGE || x < lo || x > hi)
    fail(v, "must be in " + std::to_string(lo) + ".." + std::to_string(hi) + " (got " + s + ")");
  return static_cast<int>(x);
}

int integer(const Value& v, Bound bound) {
  const int x = integer(v, std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
  checkBound(v, x, bound);
  return x;
}

bool boolean(const Value& v) {
  if (!isBoolean(v.node)) fail(v, "expected true or false, got " + describe(v.node));
  return v.node.Scalar() == "true";
}

std::string text(const Value& v) {
  if (!isText(v.node)) fail(v, "expected a string, got " + describe(v.node));
  if (v.node.Scalar().empty()) fail(v, "must not be empty");
  return v.node.Scalar();
}

// ---- Lists --------------------------------------------------------------------------------------

std::vector<Value> items(const Value& v, const std::string& of_what) {
  if (!v.node.IsSequence()) fail(v, "expected a list of " + of_what + ", got " + describe(v.node));
  std::vector<Value> out;
  for (size_t i = 0; i < v.node.size(); ++i) out.push_back(item(v, i));
  return out;
}

std::vector<Value> items(const Value& v, size_t n, const std::string& of_what) {
  if (!v.node.IsSequence() || v.node.size() != n)
    fail(v, "expected a list of " + std::to_string(n) + " " + of_what + ", got " + describe(v.node));
  return items(v, of_what);
}

std::vector<double> numbers(const Value& v, size_t n, Bound bound) {
  std::vector<double> out;
  for (const Value& element : items(v, n, "numbers")) out.push_back(number(element, bound));
  return out;
}

// ---- Maps ---------------------------------------------------------------------------------------

Map::Map(const Value& v, Keys keys) : self_(v) {
  if (!v.node.IsMap()) fail(v, "expected a map, got " + describe(v.node));
  for (const auto& entry : v.node) {
    const YAML::Node& key = entry.first;
    const int key_line = lineOf(key, v.line);
    const bool names = keys == Keys::kNames;
    if (!(names ? isPlain(key) : key.IsScalar()) || key.Scalar().empty())
      fail({key, v.path, key_line, v.source},
           (names ? "keys must be plain names, got " : "keys must be non-empty text, got ") + describe(key));
    const std::string name = key.Scalar();
    const Value value{entry.second, v.path.empty() ? name : v.path + "." + name, key_line, v.source};
    if (get(name)) fail(value, "duplicate key");
    entries_.push_back({name, value});
  }
}

Map::Map(const Value& v, std::initializer_list<const char*> allowed) : Map(v) { allow(allowed); }

void Map::allow(std::initializer_list<const char*> allowed) const {
  const std::vector<std::string> names(allowed.begin(), allowed.end());
  for (const Entry& e : entries_)
    if (std::find(names.begin(), names.end(), e.key) == names.end())
      fail(e.value, "unknown key (allowed: " + join(names) + ")");
}

std::optional<Value> Map::get(const std::string& key) const {
  for (const Entry& e : entries_)
    if (e.key == key) return e.value;
  return std::nullopt;
}

Value Map::require(const std::string& key) const {
  if (std::optional<Value> v = get(key)) return *v;
  fail(self_, "missing required key '" + key + "'");
}

Value Map::where(const std::string& key) const { return get(key).value_or(self_); }

double Map::number(const std::string& key, double fallback, Bound bound) const {
  const std::optional<Value> v = get(key);
  return v ? yaml_check::number(*v, bound) : fallback;
}

int Map::integer(const std::string& key, int fallback, Bound bound) const {
  const std::optional<Value> v = get(key);
  return v ? yaml_check::integer(*v, bound) : fallback;
}

bool Map::boolean(const std::string& key, bool fallback) const {
  const std::optional<Value> v = get(key);
  return v ? yaml_check::boolean(*v) : fallback;
}

}  // namespace tactex::yaml_check
