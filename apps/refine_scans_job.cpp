#include "refine_scans_job.hpp"

#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/ply_io.hpp>
#include <tactex/models/scan_conf.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>

namespace tactex {

namespace fs = std::filesystem;

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

Vec3 centroidOf(const std::vector<Eigen::Vector3f>& points) {
  Vec3 c = Vec3::Zero();
  size_t n = 0;
  for (const Eigen::Vector3f& p : points)
    if (p.allFinite()) c += p.cast<double>(), ++n;
  return n ? Vec3(c / static_cast<double>(n)) : c;
}

nlohmann::json errorJson(double rot_deg, double trans_m) { return {{"rot_deg", rot_deg}, {"trans_m", trans_m}}; }

}  // namespace

RefineScansSummary refineScans(const RefineScansOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string problem = options.registration.validate(); !problem.empty())
    throw InputError("refine-scans: " + problem);
  if (!fs::is_directory(options.folder)) throw InputError(options.folder, "not a folder");
  if (options.out.empty()) throw InputError("refine-scans: --out is required");
  // The scan list: bun.conf (with poses for scoring) or the folder's .ply files.
  std::vector<std::string> files;
  std::vector<std::optional<Isometry3>> truth;
  const fs::path conf = fs::path(options.folder) / "bun.conf";
  if (fs::exists(conf)) {
    for (const ConfScan& s : readScanConf(conf.string())) {
      files.push_back(s.file);
      truth.push_back(s.T_conf_scan);
    }
  } else {
    for (const auto& entry : fs::directory_iterator(options.folder))
      if (entry.is_regular_file() && entry.path().extension() == ".ply") files.push_back(entry.path().filename().string());
    std::sort(files.begin(), files.end());
    truth.assign(files.size(), std::nullopt);
    if (files.empty()) throw InputError(options.folder, "holds neither a bun.conf nor .ply scans");
  }
  std::vector<perception::ScanInput> scans;
  for (const std::string& file : files) {
    const std::string path = (fs::path(options.folder) / file).string();
    if (!fs::exists(path)) throw InputError(path, "listed in the scan list but missing");
    perception::ScanInput scan;
    scan.name = file;
    scan.points = readPointsPly(path).points;
    if (scan.points.empty()) throw InputError(path, "holds no points");
    scans.push_back(std::move(scan));
  }

  RefineScansSummary summary;
  summary.result = perception::registerScans(scans, options.registration);
  const perception::ScanRegistrationResult& r = summary.result;
  for (size_t k = 0; k < files.size(); ++k) {
    ScanScore s;
    s.file = files[k];
    s.registered = r.registered[k];
    if (truth[k] && truth[0] && s.registered) {
      s.scored = true;
      const Isometry3 T_first_scan_true = truth[0]->inverse() * *truth[k];
      const Vec3 c = centroidOf(scans[k].points);
      const auto score = [&](const Isometry3& T, double& rot_deg, double& trans_m) {
        rot_deg = rotationAngle(T.linear(), T_first_scan_true.linear()) * kRadToDeg;
        trans_m = (T * c - T_first_scan_true * c).norm();
      };
      score(r.T_first_scan_sequential[k], s.sequential_rot_deg, s.sequential_trans_m);
      score(r.T_first_scan_refined[k], s.refined_rot_deg, s.refined_trans_m);
    }
    summary.scans.push_back(s);
  }

  // The three pose sets' agreement over the overlap graph (scoring only: it reads bun.conf's poses).
  const bool all_scored = std::all_of(summary.scans.begin(), summary.scans.end(), [](const ScanScore& s) { return s.scored; });
  PoseConsistency& consistency = summary.consistency;
  if (all_scored && files.size() >= 2) {
    std::vector<solvers::RefinementView> views;
    std::vector<Isometry3> reference;
    for (size_t k = 0; k < files.size(); ++k) {
      views.push_back({r.points[k], r.normals[k]});
      reference.push_back(truth[0]->inverse() * *truth[k]);
    }
    std::vector<std::pair<int, int>> graph;
    for (const perception::ScanEdge& e : r.edges)
      if (e.accepted) graph.emplace_back(e.i, e.j);
    const auto measure = [&](const std::vector<Isometry3>& poses, std::vector<solvers::PairReport>& pairs, double& rmse,
                             size_t& correspondences) {
      pairs = solvers::pairResiduals(views, poses, options.registration.refinement, &graph);
      rmse = solvers::pooledRmse(pairs);
      correspondences = 0;
      for (const solvers::PairReport& p : pairs) correspondences += p.correspondences;
    };
    measure(r.T_first_scan_sequential, consistency.sequential, consistency.sequential_rmse, consistency.sequential_correspondences);
    measure(r.T_first_scan_refined, consistency.refined, consistency.refined_rmse, consistency.refined_correspondences);
    measure(reference, consistency.reference, consistency.reference_rmse, consistency.reference_correspondences);
    consistency.computed = true;
  }

  nlohmann::json j;
  j["folder"] = options.folder;
  j["status"] = perception::toString(r.status);
  j["scans"] = nlohmann::json::array();
  for (size_t k = 0; k < summary.scans.size(); ++k) {
    const ScanScore& s = summary.scans[k];
    nlohmann::json e = {{"file", s.file}, {"registered", s.registered}, {"points", r.points[k].size()}};
    if (s.registered) {
      e["T_first_scan_refined"] = toRowMajor(r.T_first_scan_refined[k]);
      e["T_first_scan_sequential"] = toRowMajor(r.T_first_scan_sequential[k]);
    }
    if (s.scored) {
      e["sequential"] = errorJson(s.sequential_rot_deg, s.sequential_trans_m);
      e["refined"] = errorJson(s.refined_rot_deg, s.refined_trans_m);
    }
    j["scans"].push_back(e);
  }
  j["edges"] = nlohmann::json::array();
  for (const perception::ScanEdge& e : r.edges)
    j["edges"].push_back({{"i", e.i}, {"j", e.j}, {"coarse_found", e.coarse_found}, {"coarse_inliers", e.coarse_inliers},
                          {"fitness", e.fitness}, {"rmse_m", e.rmse}, {"accepted", e.accepted}, {"in_tree", e.in_tree}});
  j["refinement"] = {{"status", solvers::toString(r.refinement.status)},
                     {"outer_iterations", r.refinement.outer_iterations},
                     {"solver_iterations", r.refinement.solver_iterations},
                     {"initial_cost", r.refinement.initial_cost},
                     {"final_cost", r.refinement.final_cost},
                     {"pairs", r.refinement.pairs.size()}};
  if (consistency.computed) {
    const auto side = [&](const std::vector<solvers::PairReport>& pairs, double rmse, size_t n) {
      nlohmann::json pj = nlohmann::json::array();
      for (const solvers::PairReport& p : pairs)
        pj.push_back({{"i", files[static_cast<size_t>(p.i)]}, {"j", files[static_cast<size_t>(p.j)]},
                      {"correspondences", p.correspondences}, {"rmse_m", p.rmse_final}});
      return nlohmann::json{{"rmse_m", rmse}, {"correspondences", n}, {"pairs", pj}};
    };
    j["consistency"] = {{"what", "point-to-plane RMS over the overlap graph's pairs at each pose set (bun.conf: the reference)"},
                        {"sequential", side(consistency.sequential, consistency.sequential_rmse, consistency.sequential_correspondences)},
                        {"refined", side(consistency.refined, consistency.refined_rmse, consistency.refined_correspondences)},
                        {"reference", side(consistency.reference, consistency.reference_rmse, consistency.reference_correspondences)}};
  }
  summary.seconds_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  j["time_split_s"] = {{"features", r.seconds_features}, {"coarse", r.seconds_coarse}, {"icp", r.seconds_icp},
                       {"refinement", r.seconds_refinement}, {"total", summary.seconds_total}};

  writeFolderAtomically(options.out, "summary.json", "refine-scans output", [&](const std::string& staging) {
    std::vector<Eigen::Vector3f> points, normals;
    for (size_t k = 0; k < files.size(); ++k) {
      if (!r.registered[k]) continue;
      const Eigen::Isometry3f T = r.T_first_scan_refined[k].cast<float>();
      for (size_t i = 0; i < r.points[k].size(); ++i) {
        points.push_back(T * r.points[k][i]);
        normals.push_back(T.linear() * r.normals[k][i]);
      }
    }
    writePointsPly((fs::path(staging) / "merged.ply").string(), points, normals);
    writeFileAtomically((fs::path(staging) / "summary.json").string(), [&](std::ostream& out) { out << j.dump(2) << "\n"; }, false);
  });
  return summary;
}

}  // namespace tactex
