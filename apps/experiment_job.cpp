#include "experiment_job.hpp"

#include "sweep_job.hpp"

#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/statistics.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

namespace tactex {

namespace fs = std::filesystem;

std::string ExperimentOptions::validate() const {
  if (name.empty()) return "an experiment name is needed";
  if (out.empty()) return "--out is required";
  if (jobs < 1) return "--jobs must be at least 1";
  if (self.empty()) return "the tactex executable is unknown";
  return "";
}

std::vector<std::string> experimentNames(const std::string& folder) {
  std::vector<std::string> names;
  if (fs::is_directory(folder))
    for (const auto& e : fs::directory_iterator(folder))
      if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

namespace {

struct TableSpec {
  std::string from = "results";  // results | steps
  bool one_per_trial = false;    // the first row of each trial (run-level metrics) rather than every row
  std::vector<std::string> group_by, metrics;
};

std::vector<std::string> names(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n || !n.IsSequence() || n.size() == 0) throw InputError(file, "table." + key + ": expected a non-empty list of column names");
  std::vector<std::string> out;
  for (const auto& x : n) out.push_back(x.as<std::string>());
  return out;
}

/// A CSV file of ours (tactex sweep merge): cells may be quoted, never span lines.
struct Csv {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    const auto it = std::find(columns.begin(), columns.end(), name);
    return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
  }
};

std::vector<std::string> splitCsvLine(const std::string& line) {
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

Csv readCsv(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "not found");
  Csv csv;
  std::string line;
  if (std::getline(in, line)) csv.columns = splitCsvLine(line);
  while (std::getline(in, line)) csv.rows.push_back(splitCsvLine(line));
  return csv;
}

std::string csvCell(const std::string& s) {
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string q = "\"";
  for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string number(double x) {
  if (!std::isfinite(x)) return "";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", x);
  return buffer;
}

}  // namespace

int runExperiment(const ExperimentOptions& options) {
  if (const std::string p = options.validate(); !p.empty()) throw InputError("experiment: " + p);
  const fs::path preset = fs::exists(options.name) ? fs::path(options.name) : fs::path(options.presets) / (options.name + ".yaml");
  if (!fs::exists(preset)) {
    std::string known;
    for (const std::string& n : experimentNames(options.presets)) known += (known.empty() ? "" : ", ") + n;
    throw InputError(preset.string(), "no such experiment (presets: " + known + ")");
  }
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(preset.string());
  } catch (const YAML::Exception& e) {
    throw InputError(preset.string() + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  for (const auto& item : doc) {
    const std::string key = item.first.as<std::string>();
    if (key != "title" && key != "sweep" && key != "small" && key != "table" && key != "thesis")
      throw InputError(preset.string(), key + ": unknown key (title, sweep, small, table, thesis)");
  }
  if (!doc["sweep"] || !doc["sweep"].IsMap()) throw InputError(preset.string(), "sweep: expected a sweep document");
  if (!doc["table"] || !doc["table"].IsMap()) throw InputError(preset.string(), "table: expected a map (from, one_per, group_by, metrics)");
  TableSpec table;
  const YAML::Node t = doc["table"];
  if (t["from"]) table.from = t["from"].as<std::string>();
  if (table.from != "results" && table.from != "steps") throw InputError(preset.string(), "table.from: expected results or steps");
  if (t["one_per"]) {
    const std::string per = t["one_per"].as<std::string>();
    if (per != "trial" && per != "row") throw InputError(preset.string(), "table.one_per: expected trial or row");
    table.one_per_trial = per == "trial";
  }
  table.group_by = names(t["group_by"], preset.string(), "group_by");
  table.metrics = names(t["metrics"], preset.string(), "metrics");

  // The effective sweep: the preset's, `small`'s keys replacing its own, paths made absolute.
  YAML::Node sweep = YAML::Clone(doc["sweep"]);
  if (options.small && doc["small"])
    for (const auto& item : doc["small"]) sweep[item.first.as<std::string>()] = item.second;
  if (sweep["base"])
    for (const char* key : {"scene", "config"})
      if (sweep["base"][key]) sweep["base"][key] = fs::absolute(preset.parent_path() / sweep["base"][key].as<std::string>()).lexically_normal().string();
  const fs::path dir(options.out);
  fs::create_directories(dir);
  const fs::path sweep_file = dir / (options.small ? "sweep_small.yaml" : "sweep.yaml");
  YAML::Emitter emitted;
  emitted << sweep;
  writeFileAtomically(sweep_file.string(), [&](std::ostream& out) {
    out << "# The sweep of " << preset.string() << (options.small ? " (--small)" : "") << "\n" << emitted.c_str() << "\n";
  }, false);

  const std::string title = doc["title"] ? doc["title"].as<std::string>() : options.name;
  std::cout << "experiment " << options.name << (options.small ? " (small)" : "") << ": " << title << "\n";
  SweepRunOptions run;
  run.spec = sweep_file.string();
  run.out = (dir / (options.small ? "small" : "full")).string();
  run.jobs = options.jobs;
  run.self = options.self;
  run.shard_index = 0, run.shard_count = 1;  // all trials, even inside a Slurm job
  const SweepRunSummary ran = runSweep(run);
  if (ran.interrupted) throw InputError("experiment " + options.name + ": interrupted; run it again to go on");
  mergeSweep(run.out);

  // The table: rows grouped by the group_by columns' values (in order of first appearance).
  const Csv csv = readCsv(fs::path(run.out) / (table.from + ".csv"));
  std::vector<int> group_columns, metric_columns;
  for (const std::string& g : table.group_by) group_columns.push_back(csv.column(g));
  for (const std::string& m : table.metrics) metric_columns.push_back(csv.column(m));
  const int trial_column = csv.column("trial"), status_column = csv.column("status");
  std::vector<std::string> order;
  std::map<std::string, std::vector<std::string>> group_values;
  std::map<std::string, std::vector<std::vector<double>>> samples;
  std::map<std::string, bool> seen_trial;
  for (const auto& row : csv.rows) {
    if (status_column >= 0 && row[static_cast<size_t>(status_column)] != "ok") continue;
    if (table.one_per_trial && trial_column >= 0) {
      if (seen_trial[row[static_cast<size_t>(trial_column)]]) continue;
      seen_trial[row[static_cast<size_t>(trial_column)]] = true;
    }
    std::vector<std::string> values;
    std::string key;
    for (const int c : group_columns) {
      values.push_back(c >= 0 && static_cast<size_t>(c) < row.size() ? row[static_cast<size_t>(c)] : "");
      key += values.back() + "\x1f";
    }
    if (!samples.count(key)) order.push_back(key), group_values[key] = values, samples[key].resize(metric_columns.size());
    for (size_t m = 0; m < metric_columns.size(); ++m) {
      const int c = metric_columns[m];
      if (c < 0 || static_cast<size_t>(c) >= row.size() || row[static_cast<size_t>(c)].empty()) continue;
      char* end = nullptr;
      const double x = std::strtod(row[static_cast<size_t>(c)].c_str(), &end);
      if (end && *end == '\0' && std::isfinite(x)) samples[key][m].push_back(x);
      else if (row[static_cast<size_t>(c)] == "true" || row[static_cast<size_t>(c)] == "false")
        samples[key][m].push_back(row[static_cast<size_t>(c)] == "true" ? 1.0 : 0.0);
    }
  }
  std::ostringstream out;
  for (const std::string& g : table.group_by) out << csvCell(g) << ",";
  for (size_t m = 0; m < table.metrics.size(); ++m)
    for (const char* stat : {"n", "mean", "std", "median"}) out << (m || stat[0] != 'n' ? "," : "") << csvCell(table.metrics[m] + "." + stat);
  out << "\n";
  for (const std::string& key : order) {
    for (const std::string& v : group_values[key]) out << csvCell(v) << ",";
    for (size_t m = 0; m < table.metrics.size(); ++m) {
      const std::vector<double>& x = samples[key][m];
      double mean = 0.0, var = 0.0;
      for (const double v : x) mean += v;
      mean = x.empty() ? NAN : mean / static_cast<double>(x.size());
      for (const double v : x) var += (v - mean) * (v - mean);
      const double sd = x.size() > 1 ? std::sqrt(var / static_cast<double>(x.size() - 1)) : NAN;
      out << (m ? "," : "") << x.size() << "," << number(mean) << "," << number(sd) << "," << number(median(x));
    }
    out << "\n";
  }
  writeFileAtomically((dir / (options.small ? "table_small.csv" : "table.csv")).string(), [&](std::ostream& o) { o << out.str(); }, false);

  // Printed: mean (std) per group and metric, then what the thesis reports.
  std::cout << "  trials: " << ran.ok + ran.skipped << " ok (" << ran.skipped << " from before), " << ran.failed << " failed\n";
  for (const std::string& key : order) {
    std::cout << " ";
    for (size_t g = 0; g < table.group_by.size(); ++g) std::cout << " " << table.group_by[g] << "=" << group_values[key][g];
    std::cout << ":";
    for (size_t m = 0; m < table.metrics.size(); ++m) {
      const std::vector<double>& x = samples[key][m];
      double mean = 0.0;
      for (const double v : x) mean += v;
      std::cout << (m ? "," : "") << " " << table.metrics[m] << " " << (x.empty() ? std::string("-") : number(mean / static_cast<double>(x.size())))
                << " (n " << x.size() << ")";
    }
    std::cout << "\n";
  }
  if (doc["thesis"])
    for (const auto& item : doc["thesis"]) std::cout << "  thesis, " << item.first.as<std::string>() << ": " << item.second.as<std::string>() << "\n";
  std::cout << "  wrote " << (dir / (options.small ? "table_small.csv" : "table.csv")).string() << " (and " << run.out << "/results.csv, steps.csv)\n";
  return ran.failed > 0 ? 3 : 0;
}

}  // namespace tactex
