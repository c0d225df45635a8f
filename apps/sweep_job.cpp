#include "sweep_job.hpp"

#include "capture_job.hpp"
#include "explore_job.hpp"
#include "inspect_job.hpp"
#include "noise_test_job.hpp"
#include "push_test_job.hpp"
#include "rocks_job.hpp"

#include <tactex/experiments/sweep.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/sim/simulated_robot.hpp>

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

namespace tactex {

namespace fs = std::filesystem;
using nlohmann::json;

std::string SweepRunOptions::validate() const {
  if (spec.empty()) return "a sweep file is needed";
  if (out.empty()) return "--out is required";
  if (jobs < 1) return "--jobs must be at least 1";
  if (shard_index >= 0 && (shard_count < 1 || shard_index >= shard_count)) return "--shard I/N needs 0 <= I < N";
  if (!(timeout > 0.0)) return "--timeout must be positive";
  if (self.empty()) return "the tactex executable is unknown";
  return "";
}

namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

const std::string& embeddedSweepSbatch();  // experiments/slurm/sweep.sbatch (embedded by CMake)

namespace {

experiments::TrialContext trialContext() {
  experiments::TrialContext c;
  c.embedded_scene_yaml = embeddedDefaultScene();
  if (const char* data = std::getenv("TACTEX_DATA_DIR")) c.data_dir = data;
  return c;
}

json trialJson(const experiments::Trial& t) {
  json values = json::object();
  for (const auto& [k, v] : t.values) values[k] = v;
  return {{"id", t.id}, {"key", t.key}, {"values", values}, {"repetition", t.repetition}, {"seed", t.seed}};
}

std::optional<json> readJsonFile(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return std::nullopt;  // a torn or foreign file counts as not there
  }
}

void writeJson(const fs::path& path, const json& j) {
  writeFileAtomically(path.string(), [&](std::ostream& out) { out << j.dump(1) << "\n"; }, false);
}

/// The last non-empty line a worker printed: its error.
std::string lastLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

volatile sig_atomic_t g_interrupted = 0;
void onInterrupt(int) { g_interrupted = 1; }

struct Worker {
  pid_t pid = -1;
  experiments::Trial trial;
  Clock::time_point started;
};

pid_t spawn(const std::string& self, const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("sweep: fork failed");
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    ::setpgid(0, 0);                     // its own group: a timeout kills whatever it started
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // and it dies with the sweep
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(self.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(self.c_str(), argv.data());
    std::perror("execv");
    ::_exit(127);
  }
  return pid;
}

std::string duration(double s) {
  std::ostringstream out;
  if (s >= 3600) out << static_cast<int>(s / 3600) << " h " << static_cast<int>(s / 60) % 60 << " min";
  else if (s >= 60) out << static_cast<int>(s / 60) << " min " << static_cast<int>(s) % 60 << " s";
  else out << static_cast<int>(s + 0.5) << " s";
  return out.str();
}

/// FNV-1a, 64 bits, as 16 hex digits: a file's text in sweep.json (stable across runs and machines).
std::string textHash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

/// What every trial shares besides its values: the command, its options and the base files' text.
json baseFingerprint(const experiments::SweepSpec& spec) {
  const auto text = [](const std::string& path, const std::string& otherwise) {
    if (path.empty()) return otherwise;
    std::ifstream in(path, std::ios::binary);
    std::ostringstream all;
    all << in.rdbuf();
    return all.str();
  };
  // Paths are left out: the same files moved with their project are the same base.
  return {{"command", spec.command},
          {"pushes", spec.pushes},
          {"model", spec.model},
          {"generator", spec.generator},
          {"scene_text", textHash(text(spec.scene, embeddedDefaultScene()))},
          {"config_text", textHash(text(spec.config, ""))}};
}

}  // namespace

SweepRunSummary runSweep(const SweepRunOptions& options_in) {
  SweepRunOptions options = options_in;
  if (options.shard_index < 0) {  // inside a Slurm array job, its task is the shard
    const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
    const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
    if (id && count) options.shard_index = std::atoi(id), options.shard_count = std::atoi(count);
  }
  if (const std::string p = options.validate(); !p.empty()) throw InputError("sweep run: " + p);
  const auto t0 = Clock::now();
  const experiments::SweepSpec spec = experiments::loadSweep(options.spec);
  const std::vector<experiments::Trial> all = experiments::sweepTrials(spec);
  for (const experiments::Trial& t : all) experiments::trialInputs(spec, t, trialContext());  // every value fits, before any runs

  const fs::path dir(options.out);
  fs::create_directories(dir / "trials");
  json sweep = {{"sweep", fs::absolute(options.spec).lexically_normal().string()}, {"seed", spec.seed}, {"trials", json::array()}};
  sweep["parameters"] = json::array();
  for (const experiments::SweepParameter& p : spec.parameters) sweep["parameters"].push_back(p.key);
  for (const experiments::Trial& t : all) sweep["trials"].push_back(trialJson(t));
  sweep["base"] = baseFingerprint(spec);
  if (const std::optional<json> earlier = readJsonFile(dir / "sweep.json")) {
    if ((*earlier)["trials"] != sweep["trials"])
      throw InputError((dir / "sweep.json").string(), "the folder holds another sweep's trials; use a new --out");
    // The same trials over another base would reuse results that no longer follow from the spec.
    if (earlier->contains("base") && (*earlier)["base"] != sweep["base"])
      throw InputError((dir / "sweep.json").string(),
                       "the folder's trials ran with another base (command, scene or config text, generator); use a new --out");
  }
  writeJson(dir / "sweep.json", sweep);

  const std::vector<experiments::Trial> mine =
      options.shard_index >= 0 ? experiments::shardTrials(all, options.shard_index, options.shard_count) : all;
  SweepRunSummary summary;
  summary.trials = static_cast<int>(mine.size());
  std::vector<experiments::Trial> pending;
  for (const experiments::Trial& t : mine) {
    const std::optional<json> done = readJsonFile(dir / "trials" / t.id / "trial.json");
    if (done && done->value("status", "") == "ok") ++summary.skipped;
    else pending.push_back(t);
  }
  std::cout << "sweep: " << all.size() << " trial(s)";
  if (options.shard_index >= 0) std::cout << ", shard " << options.shard_index << "/" << options.shard_count << ": " << mine.size();
  std::cout << "; " << summary.skipped << " already done, " << pending.size() << " to run, " << options.jobs << " at a time\n";

  const bool tty = ::isatty(1);
  // Ctrl-C or a kill: the workers are stopped, finished trials stay (a re-run goes on from there).
  struct sigaction action {}, old_int {}, old_term {};
  action.sa_handler = onInterrupt;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, &old_int);
  ::sigaction(SIGTERM, &action, &old_term);
  g_interrupted = 0;
  std::vector<Worker> running;
  size_t next = 0;
  const auto t_run = Clock::now();
  const auto progress = [&] {
    const int finished = summary.ok + summary.failed;
    const double elapsed = std::chrono::duration<double>(Clock::now() - t_run).count();
    std::ostringstream line;
    line << "  " << finished << "/" << pending.size() << " done, " << summary.failed << " failed";
    if (finished > 0 && static_cast<size_t>(finished) < pending.size())
      line << ", ETA " << duration(elapsed / finished * static_cast<double>(pending.size() - static_cast<size_t>(finished)));
    std::cout << (tty ? "\r" : "") << line.str() << (tty ? "   " : "\n") << std::flush;
  };
  const auto finish = [&](const Worker& w, int status, bool timed_out) {
    const fs::path tdir = dir / "trials" / w.trial.id;
    const std::optional<json> written = readJsonFile(tdir / "trial.json");
    const bool ok = !timed_out && WIFEXITED(status) && WEXITSTATUS(status) == 0 && written && written->value("status", "") == "ok";
    if (ok) {
      ++summary.ok;
    } else {
      ++summary.failed;
      json j = trialJson(w.trial);
      j["status"] = "failed";
      j["error"] = timed_out ? "timed out after " + duration(options.timeout)
                   : WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status)) + ": " + lastLine(tdir / "log.txt")
                                         : "exit " + std::to_string(WEXITSTATUS(status)) + ": " + lastLine(tdir / "log.txt");
      j["seconds"] = std::chrono::duration<double>(Clock::now() - w.started).count();
      writeJson(tdir / "trial.json", j);
    }
    progress();
  };
  while (next < pending.size() || !running.empty()) {
    while (next < pending.size() && static_cast<int>(running.size()) < options.jobs) {
      const experiments::Trial& t = pending[next++];
      const fs::path tdir = dir / "trials" / t.id;
      fs::create_directories(tdir);
      fs::remove(tdir / "trial.json");  // a failed attempt's record goes; the new one is written at the end
      running.push_back({spawn(options.self, {"sweep", "trial", options.spec, "--out", options.out, "--id", t.id}, tdir / "log.txt"), t,
                         Clock::now()});
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (g_interrupted) {
      for (const Worker& w : running) ::kill(-w.pid, SIGKILL);
      for (const Worker& w : running) ::waitpid(w.pid, nullptr, 0);
      ::sigaction(SIGINT, &old_int, nullptr);
      ::sigaction(SIGTERM, &old_term, nullptr);
      summary.interrupted = true;
      summary.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      if (tty) std::cout << "\n";
      return summary;
    }
    for (size_t k = 0; k < running.size();) {
      int status = 0;
      const pid_t r = ::waitpid(running[k].pid, &status, WNOHANG);
      const bool late = std::chrono::duration<double>(Clock::now() - running[k].started).count() > options.timeout;
      if (r == 0 && late) {
        ::kill(-running[k].pid, SIGKILL);
        ::waitpid(running[k].pid, &status, 0);
      }
      if (r == 0 && !late) {
        ++k;
        continue;
      }
      finish(running[k], status, r == 0);
      running.erase(running.begin() + static_cast<long>(k));
    }
  }
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  if (tty && !pending.empty()) std::cout << "\n";
  summary.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return summary;
}

void runSweepTrial(const std::string& spec_path, const std::string& out, const std::string& id) {
  const auto t0 = Clock::now();
  const experiments::SweepSpec spec = experiments::loadSweep(spec_path);
  const std::vector<experiments::Trial> all = experiments::sweepTrials(spec);
  const auto it = std::find_if(all.begin(), all.end(), [&](const experiments::Trial& t) { return t.id == id; });
  if (it == all.end()) throw InputError(spec_path, "no trial " + id);
  const experiments::TrialInputs in = experiments::trialInputs(spec, *it, trialContext());
  const fs::path tdir = fs::path(out) / "trials" / id;
  if (spec.command == "rocks") {  // the terrain with the trial's values, written beside its run
    const fs::path scene = tdir / "scene.yaml";
    writeFileAtomically(scene.string(), [&](std::ostream& o) { o << in.terrain_yaml << "\n"; }, false);
    RocksOptions options;
    options.scene = scene.string();
    options.out = (tdir / "run").string();
    options.seed = in.settings.seed;
    options.model = spec.model;
    options.pictures = false;
    runRocks(options);
  } else if (spec.command == "push-test") {  // planning and execution alone: the configuration's planner
    PushTestOptions options;
    options.out = (tdir / "run").string();
    options.pushes = spec.pushes;
    options.seed = in.settings.seed;
    options.planner = in.settings.planning.planner;
    runPushTest(in.scene, options);
  } else if (spec.command == "noise-test") {  // the filter on the still scene: the configuration's filter and change sets
    NoiseTestOptions options;
    options.out = (tdir / "run").string();
    options.seed = in.settings.seed;
    options.filter = in.settings.filter;
    options.change_sets = in.settings.tracking.change_sets;
    runNoiseTest(in.scene, options);
  } else if (spec.command == "inspect") {  // scene perception on the first state, as the explorer senses it
    sim::SimulatedRobotSettings robot_settings;
    robot_settings.sensor.seed = in.settings.seed;
    sim::SimulatedRobot robot(in.scene, robot_settings);
    InspectInput input;
    input.source = "simulated sensor";
    input.frames = robot.sense(in.settings.explore.frames);
    input.camera = robot.camera();
    input.T_world_camera = in.scene.camera.T_world_camera;
    for (const SceneObject& o : in.scene.objects) input.true_ids[o.mask_value] = o.id;
    InspectOptions options;
    options.out = (tdir / "run").string();
    options.pictures = false;
    options.perception = in.settings.scenePerceptionSettings();
    options.initial_push = in.settings.perception.initial_push;
    inspectFrames(input, options, &in.scene);
  } else {
    ExploreOptions options;
    options.out = (tdir / "run").string();
    options.pictures = false;
    runExplore(in.scene, in.scene_name, in.settings, options);
  }
  json j = trialJson(*it);
  j["status"] = "ok";
  j["seconds"] = std::chrono::duration<double>(Clock::now() - t0).count();
  writeJson(tdir / "trial.json", j);
}

namespace {

/// A JSON value's leaves as dotted columns; arrays are left out (steps, poses: their own table).
/// Timings are named to end in _s: time_split_s.X -> time_split.X_s, X.seconds -> X_s.
void flatten(const json& j, const std::string& prefix, std::map<std::string, json>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      std::string key = it.key();
      std::string name;
      if (key == "seconds") name = prefix.empty() ? "seconds_s" : prefix.substr(0, prefix.size() - 1) + "_s";
      else if (key == "time_split_s") {
        for (auto t = it.value().begin(); t != it.value().end(); ++t) out[prefix + "time_split." + t.key() + "_s"] = t.value();
        continue;
      }
      if (!name.empty()) {
        if (!it.value().is_structured()) out[name] = it.value();
        else if (it.value().is_object())  // seconds: {planning: x, ...} -> planning_s
          for (auto t = it.value().begin(); t != it.value().end(); ++t)
            if (!t.value().is_structured()) out[prefix + t.key() + "_s"] = t.value();
        continue;
      }
      flatten(it.value(), prefix + key + ".", out);
    }
    return;
  }
  if (j.is_array()) return;
  out[prefix.substr(0, prefix.size() - 1)] = j;
}

std::string cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string quoted = "\"";
    for (const char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    return quoted + "\"";
  }
  return v.dump();  // numbers: shortest round-trip form; booleans true / false
}

/// Rows as CSV: `first` columns in order, then every other column sorted.
size_t writeCsv(const fs::path& path, const std::vector<std::string>& first, const std::vector<std::map<std::string, json>>& rows) {
  std::set<std::string> rest;
  for (const auto& r : rows)
    for (const auto& [k, v] : r)
      if (std::find(first.begin(), first.end(), k) == first.end()) rest.insert(k);
  std::vector<std::string> columns = first;
  columns.insert(columns.end(), rest.begin(), rest.end());
  writeFileAtomically(path.string(), [&](std::ostream& out) {
    for (size_t c = 0; c < columns.size(); ++c) out << (c ? "," : "") << cell(json(columns[c]));
    out << "\n";
    for (const auto& r : rows) {
      for (size_t c = 0; c < columns.size(); ++c) {
        const auto it = r.find(columns[c]);
        out << (c ? "," : "") << (it == r.end() ? "" : cell(it->second));
      }
      out << "\n";
    }
  }, false);
  return rows.size();
}

}  // namespace

std::string SweepSubmitOptions::validate() const {
  if (spec.empty()) return "a sweep file is needed";
  if (out.empty()) return "--out is required";
  if (tasks < 1) return "--tasks must be at least 1";
  if (cpus_per_task < 1) return "--cpus-per-task must be at least 1";
  if (self.empty()) return "the tactex executable is unknown";
  return "";
}

std::string submitSweep(const SweepSubmitOptions& options) {
  if (const std::string p = options.validate(); !p.empty()) throw InputError("sweep submit: " + p);
  const experiments::SweepSpec spec = experiments::loadSweep(options.spec);
  const std::vector<experiments::Trial> all = experiments::sweepTrials(spec);
  for (const experiments::Trial& t : all) experiments::trialInputs(spec, t, trialContext());
  const fs::path out = fs::absolute(options.out).lexically_normal();
  const fs::path slurm = out / "slurm";
  fs::create_directories(slurm);
  const fs::path script = slurm / "sweep.sbatch";
  writeFileAtomically(script.string(), [&](std::ostream& o) { o << embeddedSweepSbatch(); }, false);
  fs::permissions(script, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
  // Arguments without a shell: the paths may hold anything but commas (sbatch's --export list).
  const std::string spec_path = fs::absolute(options.spec).lexically_normal().string();
  for (const std::string& p : {options.self, spec_path, out.string()})
    if (p.find(',') != std::string::npos) throw InputError(p, "sweep submit: a path with a comma cannot be exported to sbatch");
  std::vector<std::string> args = {"--parsable", "--array=0-" + std::to_string(options.tasks - 1),
                                   "--cpus-per-task=" + std::to_string(options.cpus_per_task),
                                   "--output=" + (slurm / "%A_%a.out").string(),
                                   "--export=ALL,TACTEX=" + options.self + ",SWEEP=" + spec_path + ",OUT=" + out.string()};
  if (!options.partition.empty()) args.push_back("--partition=" + options.partition);
  if (!options.time_limit.empty()) args.push_back("--time=" + options.time_limit);
  if (options.wait) args.push_back("--wait");
  args.push_back(script.string());
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) throw std::runtime_error("sweep submit: pipe failed");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("sweep submit: fork failed");
  if (pid == 0) {
    ::dup2(pipe_fds[1], 1);
    ::dup2(pipe_fds[1], 2);
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    std::vector<char*> argv = {const_cast<char*>("sbatch")};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execvp("sbatch", argv.data());
    std::perror("sbatch");
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  std::string printed;
  char buffer[512];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;) printed.append(buffer, static_cast<size_t>(n));
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  while (!printed.empty() && (printed.back() == '\n' || printed.back() == ' ')) printed.pop_back();
  if (!WIFEXITED(status) || WEXITSTATUS(status) == 127)
    throw InputError("sweep submit: sbatch not found (is Slurm installed and SLURM_CONF set?)");
  if (WEXITSTATUS(status) != 0) {
    const std::string last = printed.substr(printed.find_last_of('\n') == std::string::npos ? 0 : printed.find_last_of('\n') + 1);
    throw InputError("sweep submit: sbatch failed: " + last);
  }
  const std::string first_line = printed.substr(0, printed.find('\n'));
  return first_line.substr(0, first_line.find(';'));  // --parsable: "jobid[;cluster]"
}

SweepMergeSummary mergeSweep(const std::string& out) {
  const fs::path dir(out);
  const std::optional<json> sweep = readJsonFile(dir / "sweep.json");
  if (!sweep) throw InputError((dir / "sweep.json").string(), "not found or not JSON: not a sweep folder (tactex sweep run writes it)");
  std::vector<std::string> first = {"trial", "key", "repetition", "seed", "status", "error"};
  for (const auto& p : (*sweep)["parameters"]) first.push_back(p.get<std::string>());
  std::vector<std::string> step_first = first;
  first.push_back("objects.id");
  step_first.insert(step_first.end(), {"objects.id", "step"});
  std::vector<std::map<std::string, json>> rows, step_rows;
  SweepMergeSummary summary;
  for (const json& t : (*sweep)["trials"]) {
    ++summary.trials;
    const std::string id = t["id"];
    std::map<std::string, json> base = {{"trial", id}, {"key", t["key"]}, {"repetition", t["repetition"]}, {"seed", t["seed"]}};
    for (auto it = t["values"].begin(); it != t["values"].end(); ++it) base[it.key()] = it.value();
    const std::optional<json> record = readJsonFile(dir / "trials" / id / "trial.json");
    const std::string status = record ? record->value("status", "failed") : "missing";
    base["status"] = status;
    if (record && record->contains("error")) base["error"] = (*record)["error"];
    if (record && record->contains("seconds")) base["trial_s"] = (*record)["seconds"];
    // explore writes summary.json, push-test push_test.json (its pushes are the steps), noise-test
    // noise_test.json (its histogram's bins are the steps), inspect inspect.json.
    const fs::path run_dir = dir / "trials" / id / "run";
    std::optional<json> run = status == "ok" ? readJsonFile(run_dir / "summary.json") : std::nullopt;
    std::optional<json> pushes = status == "ok" && !run ? readJsonFile(run_dir / "push_test.json") : std::nullopt;
    if (const std::optional<json> noise = status == "ok" && !run && !pushes ? readJsonFile(run_dir / "noise_test.json") : std::nullopt) {
      pushes = *noise;
      (*pushes)["pushes"] = (*pushes)["histogram"];
      pushes->erase("histogram");
    }
    if (pushes) {
      ++summary.ok;
      json scalars = *pushes;
      scalars.erase("pushes");
      std::map<std::string, json> row = base;
      flatten(scalars, "", row);
      rows.push_back(row);
      int k = 0;
      for (const json& p : pushes->value("pushes", json::array())) {
        std::map<std::string, json> srow = base;
        srow["objects.id"] = p.value("object", "");
        srow["step"] = k++;
        flatten(p, "step.", srow);
        step_rows.push_back(srow);
      }
      continue;
    }
    // inspect writes inspect.json: its scalars (table_plane, noisy_pixels, plane) on every row, one
    // row per candidate (objects.*, objects.true_id the true object it overlaps most).
    if (const std::optional<json> seen = status == "ok" && !run ? readJsonFile(run_dir / "inspect.json") : std::nullopt) {
      ++summary.ok;
      json scalars = *seen;
      scalars.erase("candidates");
      std::map<std::string, json> run_row = base;
      flatten(scalars, "", run_row);
      if ((*seen)["candidates"].empty()) rows.push_back(run_row);
      for (const json& c : (*seen)["candidates"]) {
        std::map<std::string, json> row = run_row;
        flatten(c, "objects.", row);
        if (c.contains("match")) row["objects.true_id"] = c["match"]["object"];
        rows.push_back(row);
      }
      continue;
    }
    if (status == "ok" && !run)
      base["status"] = "failed", base["error"] = "no run/summary.json, push_test.json, noise_test.json or inspect.json";
    if (!run) {
      status == "missing" ? ++summary.missing : ++summary.failed;
      rows.push_back(base);
      continue;
    }
    ++summary.ok;
    json scalars = *run;
    for (const char* k : {"objects", "config", "warnings", "unreachable_candidates", "unmatched_true_objects", "status"}) scalars.erase(k);
    std::map<std::string, json> run_row = base;
    run_row["run_status"] = run->value("status", "");  // the exploration's own (ok, no_plane, no_candidates)
    flatten(scalars, "", run_row);
    if ((*run)["objects"].empty()) rows.push_back(run_row);
    for (const json& o : (*run)["objects"]) {
      std::map<std::string, json> row = run_row;
      flatten(o, "objects.", row);
      rows.push_back(row);
      int k = 0;
      for (const json& st : o.value("steps", json::array())) {
        std::map<std::string, json> srow = base;
        srow["objects.id"] = o["id"];
        if (o.contains("true_id")) srow["objects.true_id"] = o["true_id"];
        srow["step"] = k++;
        flatten(st, "step.", srow);
        step_rows.push_back(srow);
      }
    }
  }
  summary.result_rows = writeCsv(dir / "results.csv", first, rows);
  summary.step_rows = writeCsv(dir / "steps.csv", step_first, step_rows);
  return summary;
}

}  // namespace tactex
