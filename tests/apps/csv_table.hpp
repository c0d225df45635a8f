#pragma once
// Reading the CSV tables `tactex sweep merge` and `tactex experiment` write (cells may be quoted,
// never span lines), for the app tests.

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace tactex::test {

inline std::vector<std::string> csvCells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted && c == '"' && k + 1 < line.size() && line[k + 1] == '"') cell += '"', ++k;
    else if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) cells.push_back(cell), cell.clear();
    else cell += c;
  }
  cells.push_back(cell);
  return cells;
}

struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::map<std::string, std::string>> rows;  // column -> cell
};

inline CsvTable readCsvTable(const std::filesystem::path& path) {
  CsvTable t;
  std::ifstream in(path);
  std::string line;
  if (std::getline(in, line)) t.columns = csvCells(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = csvCells(line);
    std::map<std::string, std::string> row;
    for (size_t k = 0; k < t.columns.size() && k < cells.size(); ++k) row[t.columns[k]] = cells[k];
    t.rows.push_back(row);
  }
  return t;
}

/// The rows without timing columns (names ending in _s), keyed by trial, object and step: what
/// must agree between two runs of one sweep.
inline std::map<std::string, std::map<std::string, std::string>> deterministicRows(const CsvTable& t) {
  std::map<std::string, std::map<std::string, std::string>> out;
  for (const auto& row : t.rows) {
    std::map<std::string, std::string> kept;
    for (const auto& [k, v] : row)
      if (k.size() < 2 || k.compare(k.size() - 2, 2, "_s") != 0) kept[k] = v;
    const auto cell = [&](const char* c) { return row.count(c) ? row.at(c) : std::string(); };
    out[cell("trial") + "/" + cell("objects.id") + "/" + cell("step")] = kept;
  }
  return out;
}

}  // namespace tactex::test
