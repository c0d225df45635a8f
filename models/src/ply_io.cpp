#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/ply_io.hpp>

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace tactex {

void writePointsPly(const std::string& path, const std::vector<Eigen::Vector3f>& points,
                    const std::vector<Eigen::Vector3f>& normals, const std::vector<Rgb8>& colors) {
  if ((!normals.empty() && normals.size() != points.size()) || (!colors.empty() && colors.size() != points.size()))
    throw std::invalid_argument("writePointsPly: normals or colours differ in count from the points");
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment tactex object model, metres\nelement vertex " << points.size()
        << "\nproperty float x\nproperty float y\nproperty float z\n";
    if (!normals.empty()) out << "property float nx\nproperty float ny\nproperty float nz\n";
    if (!colors.empty()) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out << "end_header\n";
    static_assert(sizeof(float) == 4, "PLY floats are 4 bytes");
    for (size_t k = 0; k < points.size(); ++k) {  // x86 and ARM are little-endian: floats as they are
      out.write(reinterpret_cast<const char*>(points[k].data()), 12);
      if (!normals.empty()) {
        const Eigen::Vector3f n = normals[k].allFinite() ? normals[k] : Eigen::Vector3f::Zero();
        out.write(reinterpret_cast<const char*>(n.data()), 12);
      }
      if (!colors.empty()) out.write(reinterpret_cast<const char*>(&colors[k]), 3);
    }
  });
}

namespace {

struct Property {
  std::string name;
  std::string type;
  int size = 0;
};

int typeSize(const std::string& type) {
  static const std::map<std::string, int> sizes = {
      {"char", 1},   {"uchar", 1},  {"int8", 1},   {"uint8", 1},  {"short", 2},   {"ushort", 2},
      {"int16", 2},  {"uint16", 2}, {"int", 4},    {"uint", 4},   {"int32", 4},   {"uint32", 4},
      {"float", 4},  {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

double decode(const char* bytes, const std::string& type) {
  const auto as = [&](auto value) {
    std::memcpy(&value, bytes, sizeof(value));  // little-endian hosts (x86, ARM)
    return static_cast<double>(value);
  };
  if (type == "char" || type == "int8") return as(std::int8_t{});
  if (type == "uchar" || type == "uint8") return as(std::uint8_t{});
  if (type == "short" || type == "int16") return as(std::int16_t{});
  if (type == "ushort" || type == "uint16") return as(std::uint16_t{});
  if (type == "int" || type == "int32") return as(std::int32_t{});
  if (type == "uint" || type == "uint32") return as(std::uint32_t{});
  if (type == "float" || type == "float32") return as(float{});
  return as(double{});
}

}  // namespace

PlyPoints readPointsPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the PLY file");
  const auto fail = [&](const std::string& what) { throw InputError(path + ": " + what); };
  std::string line;
  const auto next = [&]() {
    if (!std::getline(in, line)) fail("truncated PLY header");
    if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF files
  };
  next();
  if (line != "ply") fail("not a PLY file (no 'ply' magic)");
  bool ascii = false, seen_format = false;
  long vertices = -1;
  bool in_vertex = false, vertex_first = true;
  std::vector<Property> properties;
  for (next(); line != "end_header"; next()) {
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "format") {
      words >> word;
      seen_format = true;
      if (word == "ascii") ascii = true;
      else if (word != "binary_little_endian") fail("unsupported PLY format '" + word + "' (ascii and binary_little_endian are read)");
    } else if (word == "element") {
      std::string name;
      long count = -1;
      words >> name >> count;
      in_vertex = name == "vertex";
      if (in_vertex) {
        if (vertices >= 0) fail("two vertex elements");
        if (count < 0) fail("bad vertex count");
        vertices = count;
      } else if (vertices < 0) {
        vertex_first = false;
      }
    } else if (word == "property" && in_vertex) {
      Property p;
      words >> p.type;
      if (p.type == "list") fail("a list property in the vertex element");
      words >> p.name;
      p.size = typeSize(p.type);
      if (p.size == 0) fail("unknown property type '" + p.type + "'");
      properties.push_back(p);
    }
  }
  if (!seen_format) fail("no format line");
  if (vertices < 0) fail("no vertex element");
  if (!vertex_first) fail("the vertex element is not the first element");
  std::map<std::string, size_t> column;
  for (size_t k = 0; k < properties.size(); ++k) column[properties[k].name] = k;
  for (const char* axis : {"x", "y", "z"})
    if (!column.count(axis)) fail(std::string("no '") + axis + "' property");
  const bool has_normals = column.count("nx") && column.count("ny") && column.count("nz");
  const bool has_colors = column.count("red") && column.count("green") && column.count("blue");
  PlyPoints out;
  out.points.reserve(static_cast<size_t>(vertices));
  std::vector<double> values(properties.size());
  std::vector<char> record;
  size_t record_size = 0;
  for (const Property& p : properties) record_size += static_cast<size_t>(p.size);
  record.resize(record_size);
  for (long v = 0; v < vertices; ++v) {
    if (ascii) {
      next();
      std::istringstream words(line);
      for (double& value : values)
        if (!(words >> value)) fail("vertex " + std::to_string(v) + " has too few values");
    } else {
      if (!in.read(record.data(), static_cast<std::streamsize>(record_size))) fail("truncated at vertex " + std::to_string(v));
      size_t offset = 0;
      for (size_t k = 0; k < properties.size(); ++k) {
        values[k] = decode(record.data() + offset, properties[k].type);
        offset += static_cast<size_t>(properties[k].size);
      }
    }
    const auto get = [&](const char* name) { return static_cast<float>(values[column[name]]); };
    out.points.emplace_back(get("x"), get("y"), get("z"));
    if (has_normals) out.normals.emplace_back(get("nx"), get("ny"), get("nz"));
    if (has_colors)
      out.colors.push_back({static_cast<std::uint8_t>(values[column["red"]]), static_cast<std::uint8_t>(values[column["green"]]),
                            static_cast<std::uint8_t>(values[column["blue"]])});
  }
  return out;
}

}  // namespace tactex
