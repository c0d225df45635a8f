#include <tactex/experiments/rock_cycle.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace tactex::experiments {

namespace {

constexpr double kPi = 3.14159265358979323846;

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double horizontalGap(const TriangleMesh& mesh, const Eigen::Vector3d& c) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3f& v : mesh.vertices) best = std::min(best, (v.cast<double>() - c).head<2>().norm());
  return best;
}

/// Whether p lies inside a closed, outward mesh: its winding number (the triangles' solid angles seen
/// from p, Van Oosterom & Strackee 1983, summed over 4 pi) is about 1 inside and 0 outside.
bool insideClosedMesh(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double solid = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[static_cast<size_t>(t[0])].cast<double>() - p;
    const Eigen::Vector3d b = mesh.vertices[static_cast<size_t>(t[1])].cast<double>() - p;
    const Eigen::Vector3d c = mesh.vertices[static_cast<size_t>(t[2])].cast<double>() - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    solid += 2.0 * std::atan2(num, den);
  }
  return solid > 2.0 * kPi;  // winding number > 1/2
}

}  // namespace

const char* toString(RockModel model) { return model == RockModel::kSurface ? "surface" : "superquadric"; }

RockModel rockModelFromString(const std::string& name) {
  if (name == "superquadric") return RockModel::kSuperquadric;
  if (name == "surface") return RockModel::kSurface;
  throw std::invalid_argument("unknown rock model '" + name + "' (superquadric, surface)");
}

const char* toString(RockCycleStop stop) {
  switch (stop) {
    case RockCycleStop::kNothingLeft: return "nothing_left";
    case RockCycleStop::kMaxGrasps: return "max_grasps";
    case RockCycleStop::kGripperFailed: return "gripper_failed";
  }
  return "?";
}

std::string RockCycleSettings::validate() const {
  if (max_grasps < 1) return "max_grasps must be at least 1";
  if (attempts_per_place < 1) return "attempts_per_place must be at least 1";
  if (!(same_place > 0.0 && std::isfinite(same_place))) return "same_place must be positive";
  if (model_rings < 4) return "model_rings must be at least 4";
  if (!(obstacle_depth >= 0.0 && std::isfinite(obstacle_depth))) return "obstacle_depth must be >= 0";
  if (const std::string p = grasp.validate(); !p.empty()) return "grasp: " + p;
  if (const std::string p = perception.surface.validate(); !p.empty()) return "surface: " + p;
  return "";
}

// Rock paper Sec. 6: "the center of the gripper is first aligned with the center of mass of the
// surface, then the gripper is rotated so that the jaws are parallel to the main axis".
planning::GraspTarget graspTarget(const solvers::Superquadric& q, const TriangleMesh& world_mesh) {
  planning::GraspTarget t;
  t.center_of_mass = q.T_world_sq.translation();
  int longest = 0;
  q.a.maxCoeff(&longest);
  t.main_axis = q.T_world_sq.linear().col(longest);
  t.size = horizontalWidth(world_mesh);
  return t;
}

planning::GraspTarget graspTarget(const perception::DeformableSurfaceResult& surface) {
  planning::GraspTarget t;
  t.center_of_mass = surface.center_of_mass;
  t.main_axis = surface.main_axis;
  t.size = horizontalWidth(surface.mesh);
  return t;
}

std::vector<GraspCandidate> planGrasps(const RockPerceptionResult& perception, const Heightfield& sand,
                                       const RockCycleSettings& settings) {
  std::vector<GraspCandidate> out(perception.detections.size());
  for (size_t k = 0; k < out.size(); ++k) {
    const RockDetection& d = perception.detections[k];
    GraspCandidate& c = out[k];
    c.detection = static_cast<int>(k);
    if (settings.model == RockModel::kSuperquadric) {
      const solvers::SuperquadricFit& f = d.fit;
      c.has_model = f.status == solvers::SuperquadricFitStatus::kOk || f.status == solvers::SuperquadricFitStatus::kNotConverged;
      if (c.has_model) {
        solvers::Superquadric q = f.superquadric;
        if (settings.plan_on_fitted_surface) q.a = f.fitted_a;  // set by every fit that converged
        c.model = transformed(makeSuperquadric(q.a, q.e, settings.model_rings, 2 * settings.model_rings), q.T_world_sq);
        c.target = graspTarget(q, c.model);
      }
    } else {
      c.has_model = d.surface.status != perception::DeformableSurfaceStatus::kNoData && d.surface.volume > 0.0;
      if (c.has_model) {
        c.model = d.surface.mesh;
        c.target = graspTarget(d.surface);
      }
    }
    if (!c.has_model) c.skipped = "no usable model";
  }
  // The neighbours as obstacles: their models above the measured sand less `obstacle_depth` (a model
  // closed below the exposed part, a superquadric centred near the sand, mirrors that part into the
  // sand; the jaws pass through sand, so that mirror would block them where no rock is).
  std::vector<TriangleMesh> obstacles(out.size());
  for (size_t k = 0; k < out.size(); ++k) {
    if (!out[k].has_model) continue;
    obstacles[k] = out[k].model;
    for (Eigen::Vector3f& v : obstacles[k].vertices)
      v.z() = std::max(v.z(), static_cast<float>(sand.height(v.x(), v.y()) - settings.obstacle_depth));
  }
  for (size_t k = 0; k < out.size(); ++k) {
    GraspCandidate& c = out[k];
    if (!c.has_model) continue;
    std::vector<planning::Obstacle> neighbours;
    c.isolation = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < out.size(); ++j) {
      if (j == k || !out[j].has_model) continue;
      // Two detections of one rock (each a part of it, overlapping less than duplicates do): a
      // centre inside the other's model. Not an obstacle to each other.
      if (insideClosedMesh(out[j].model, c.target.center_of_mass) || insideClosedMesh(c.model, out[j].target.center_of_mass))
        continue;
      neighbours.push_back({obstacles[j], "detection " + std::to_string(j)});
      c.isolation = std::min(c.isolation, horizontalGap(out[j].model, c.target.center_of_mass));
    }
    c.plan = planning::planClamshellGrasp(c.target, sand, neighbours, settings.grasp);
    if (c.plan.status != planning::GraspPlanStatus::kOk) c.skipped = c.plan.reason;
  }
  return out;
}

Heightfield sandFromRange(const RangeImage& image, const std::vector<RockDetection>& detections,
                          const SandSettings& settings) {
  if (!(settings.cell > 0.0) || !(settings.quantile >= 0.0 && settings.quantile <= 1.0) || settings.margin < 0 ||
      !(settings.start_quantile > 0.0 && settings.start_quantile <= 1.0))
    throw std::invalid_argument("sandFromRange: cell must be positive, quantile in [0, 1], margin >= 0, start_quantile in (0, 1]");
  const double cell = settings.cell;
  const int W = image.width(), H = image.height();
  Image<std::uint8_t> rock(W, H, 0);
  for (const RockDetection& d : detections)
    if (d.region.width == W && d.region.height == H)
      for (size_t i = 0; i < rock.data.size(); ++i) rock.data[i] |= d.region.data[i];
  for (int pass = 0; pass < settings.margin; ++pass) {  // grown by `margin` pixels (8-neighbourhood)
    Image<std::uint8_t> grown = rock;
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        if (rock(u, v)) continue;
        for (int dv = -1; dv <= 1 && !grown(u, v); ++dv)
          for (int du = -1; du <= 1; ++du) {
            const int a = u + du, b = v + dv;
            if (a >= 0 && b >= 0 && a < W && b < H && rock(a, b)) {
              grown(u, v) = 1;
              break;
            }
          }
      }
    rock = std::move(grown);
  }
  std::vector<Eigen::Vector3f> ground;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (!image.valid(u, v)) continue;
      const Eigen::Vector3f p = image.point(u, v);
      if (!p.allFinite()) continue;
      lo = lo.cwiseMin(p.head<2>().cast<double>()), hi = hi.cwiseMax(p.head<2>().cast<double>());
      if (!rock(u, v)) ground.push_back(p);
    }
  if (ground.empty()) throw std::invalid_argument("sandFromRange: the range image has no valid terrain point");
  Heightfield hf;
  hf.cell = cell;
  hf.x0 = lo.x(), hf.y0 = lo.y();
  hf.nx = std::max(2, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)) + 1);
  hf.ny = std::max(2, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)) + 1);
  std::vector<std::vector<float>> bins(static_cast<size_t>(hf.nx) * static_cast<size_t>(hf.ny));
  for (const Eigen::Vector3f& p : ground) {
    const int i = std::clamp(static_cast<int>(std::lround((p.x() - hf.x0) / cell)), 0, hf.nx - 1);
    const int j = std::clamp(static_cast<int>(std::lround((p.y() - hf.y0) / cell)), 0, hf.ny - 1);
    bins[static_cast<size_t>(j) * static_cast<size_t>(hf.nx) + static_cast<size_t>(i)].push_back(p.z());
  }
  hf.z.assign(bins.size(), 0.0f);
  std::vector<char> filled(bins.size(), 0);
  for (size_t k = 0; k < bins.size(); ++k) {
    auto& b = bins[k];
    if (b.empty()) continue;
    const auto q = static_cast<size_t>(std::lround(settings.quantile * static_cast<double>(b.size() - 1)));
    std::nth_element(b.begin(), b.begin() + static_cast<long>(q), b.end());
    hf.z[k] = b[q];
    filled[k] = 1;
  }
  // The lower envelope: each cell becomes a quadratic surface fitted to the measured cells within
  // `radius` (the dunes curve by millimetres over a few centimetres), refitted without the cells
  // standing more than `rejection` above it (rocks are only ever above
  // the sand), so that unsegmented rock pixels do not lift the sand.
  if (settings.radius > 0.0) {
    const int reach = static_cast<int>(std::ceil(settings.radius / cell));
    std::vector<float> z = hf.z;
    for (int j = 0; j < hf.ny; ++j)
      for (int i = 0; i < hf.nx; ++i) {
        std::vector<Eigen::Vector3d> local;
        for (int b = std::max(0, j - reach); b <= std::min(hf.ny - 1, j + reach); ++b)
          for (int a = std::max(0, i - reach); a <= std::min(hf.nx - 1, i + reach); ++a) {
            const size_t q = static_cast<size_t>(b) * static_cast<size_t>(hf.nx) + static_cast<size_t>(a);
            const double dx = (a - i) * cell, dy = (b - j) * cell;
            if (filled[q] && dx * dx + dy * dy <= settings.radius * settings.radius) local.emplace_back(dx, dy, hf.z[q]);
          }
        // Started from the window's lowest cells (a rock may fill most of it), then grown to every cell
        // within `rejection` above the fit.
        std::vector<double> heights;
        for (const Eigen::Vector3d& q : local) heights.push_back(q.z());
        const size_t low = heights.empty() ? 0 : static_cast<size_t>(settings.start_quantile * static_cast<double>(heights.size() - 1));
        if (!heights.empty()) std::nth_element(heights.begin(), heights.begin() + static_cast<long>(low), heights.end());
        std::vector<char> used(local.size(), 0);
        for (size_t m = 0; m < local.size(); ++m) used[m] = !heights.empty() && local[m].z() <= heights[low];
        using Vector6d = Eigen::Matrix<double, 6, 1>;
        const auto basis = [](const Eigen::Vector3d& q) {
          Vector6d row;
          row << 1.0, q.x(), q.y(), q.x() * q.x(), q.x() * q.y(), q.y() * q.y();
          return row;
        };
        double at_cell = hf.z[static_cast<size_t>(j) * static_cast<size_t>(hf.nx) + static_cast<size_t>(i)];
        for (int iteration = 0; iteration < 6; ++iteration) {
          Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
          Vector6d rhs = Vector6d::Zero();
          size_t n = 0;
          for (size_t m = 0; m < local.size(); ++m)
            if (used[m]) {
              const Vector6d row = basis(local[m]);
              A += row * row.transpose();
              rhs += row * local[m].z();
              ++n;
            }
          if (n < 12) break;
          const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(A);
          if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) break;
          const Vector6d surface = ldlt.solve(rhs);
          at_cell = surface[0];
          for (size_t m = 0; m < local.size(); ++m)
            used[m] = local[m].z() - basis(local[m]).dot(surface) <= settings.rejection;
        }
        z[static_cast<size_t>(j) * static_cast<size_t>(hf.nx) + static_cast<size_t>(i)] = static_cast<float>(at_cell);
      }
    for (size_t k = 0; k < z.size(); ++k)
      if (filled[k]) hf.z[k] = z[k];
  }
  // Grow the measured cells into the empty ones (under rocks, shadows, outside the view): each pass
  // fills a cell with the mean of its filled 4-neighbours.
  for (bool any = true; any;) {
    any = false;
    std::vector<char> next = filled;
    std::vector<float> z = hf.z;
    for (int j = 0; j < hf.ny; ++j)
      for (int i = 0; i < hf.nx; ++i) {
        const size_t k = static_cast<size_t>(j) * static_cast<size_t>(hf.nx) + static_cast<size_t>(i);
        if (filled[k]) continue;
        double sum = 0.0;
        int n = 0;
        for (const auto& [di, dj] : {std::pair{-1, 0}, std::pair{1, 0}, std::pair{0, -1}, std::pair{0, 1}}) {
          const int a = i + di, b = j + dj;
          if (a < 0 || b < 0 || a >= hf.nx || b >= hf.ny) continue;
          const size_t q = static_cast<size_t>(b) * static_cast<size_t>(hf.nx) + static_cast<size_t>(a);
          if (filled[q]) sum += hf.z[q], ++n;
        }
        if (n == 0) continue;
        z[k] = static_cast<float>(sum / n);
        next[k] = 1;
        any = true;
      }
    filled.swap(next);
    hf.z.swap(z);
  }
  return hf;
}

RockCycleResult runRockCycle(RangeSource& source, RockGripper& gripper, const RockCycleSettings& settings_in,
                             const RockCycleRecorder& recorder) {
  RockCycleSettings settings = settings_in;
  const ClamshellGripperSpec spec = gripper.gripper();
  settings.grasp.jaw_radius = spec.jaw_radius;
  settings.grasp.open_angle = spec.open_angle;
  settings.perception.surfaces = settings.model == RockModel::kSurface;
  if (const std::string p = settings.validate(); !p.empty()) throw std::invalid_argument("RockCycleSettings: " + p);
  const RangeSensorGeometry geometry = source.geometry();

  RockCycleResult result;
  std::vector<std::pair<Eigen::Vector3d, int>> places;  // centres grasped at, and how often
  auto placeOf = [&](const Eigen::Vector3d& c) -> int {
    for (size_t i = 0; i < places.size(); ++i)
      if ((places[i].first - c).head<2>().norm() <= settings.same_place) return static_cast<int>(i);
    return -1;
  };
  for (int s = 0;; ++s) {
    RockCycleStep step;
    step.image = source.capture();
    if (recorder.sensed) recorder.sensed(s);
    step.perception = perceiveRocks(step.image, geometry, settings.perception);
    result.seconds_perception += step.perception.seconds_features + step.perception.seconds_selection +
                                 step.perception.seconds_contours + step.perception.seconds_fits +
                                 step.perception.seconds_surfaces;
    const auto t_plan = std::chrono::steady_clock::now();
    const Heightfield sand = sandFromRange(step.image, step.perception.detections, settings.sand);
    step.candidates = planGrasps(step.perception, sand, settings);
    // The next grasp: a planned candidate at a place not yet tried enough; fewer attempts first,
    // then the most isolated (picking it disturbs the others least).
    int best = -1, best_attempts = 0;
    for (size_t k = 0; k < step.candidates.size(); ++k) {
      GraspCandidate& c = step.candidates[k];
      if (!c.has_model || c.plan.status != planning::GraspPlanStatus::kOk) continue;
      const int place = placeOf(c.target.center_of_mass);
      const int attempts = place >= 0 ? places[static_cast<size_t>(place)].second : 0;
      if (attempts >= settings.attempts_per_place) {
        c.skipped = "grasped here " + std::to_string(attempts) + " times";
        continue;
      }
      const GraspCandidate* b = best >= 0 ? &step.candidates[static_cast<size_t>(best)] : nullptr;
      if (!b || attempts < best_attempts || (attempts == best_attempts && c.isolation > b->isolation)) {
        best = static_cast<int>(k);
        best_attempts = attempts;
      }
    }
    step.seconds_planning = secondsSince(t_plan);
    result.seconds_planning += step.seconds_planning;
    if (best < 0 || result.grasps >= settings.max_grasps) {
      result.stop = best < 0 ? RockCycleStop::kNothingLeft : RockCycleStop::kMaxGrasps;
      result.steps.push_back(std::move(step));
      break;
    }
    step.chosen = best;
    const GraspCandidate& c = step.candidates[static_cast<size_t>(best)];
    step.report = gripper.grasp(c.plan.T_world_gripper);
    ++result.grasps;
    result.holding += step.report.status == GraspReport::kHolding;
    result.seconds_gripper += step.report.seconds;
    result.wall_seconds_gripper += step.report.wall_seconds;
    const int place = placeOf(c.target.center_of_mass);
    if (place >= 0) ++places[static_cast<size_t>(place)].second;
    else places.emplace_back(c.target.center_of_mass, 1);
    if (recorder.grasped) recorder.grasped(s, step.report);
    const bool failed = step.report.status == GraspReport::kFailed;
    result.steps.push_back(std::move(step));
    if (failed) {
      result.stop = RockCycleStop::kGripperFailed;
      break;
    }
  }
  return result;
}

planning::ClamshellGraspPlan truthGraspPlan(const TerrainScene& scene, int rock,
                                            const planning::ClamshellGraspSettings& settings) {
  if (rock < 0 || static_cast<size_t>(rock) >= scene.rocks.size())
    throw std::invalid_argument("truthGraspPlan: rock index " + std::to_string(rock) + " is not in the scene");
  const Rock& r = scene.rocks[static_cast<size_t>(rock)];
  const MassProperties mp = massProperties(r.mesh, r.mass);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(mp.inertia);  // ascending: the smallest moment is
  planning::GraspTarget target;                                          // about the longest axis
  target.center_of_mass = r.T_world_rock * mp.center;
  target.main_axis = r.T_world_rock.linear() * eig.eigenvectors().col(0);
  target.size = rockSize(r);
  std::vector<planning::Obstacle> neighbours;
  for (size_t j = 0; j < scene.rocks.size(); ++j)
    if (static_cast<int>(j) != rock)
      neighbours.push_back({transformed(scene.rocks[j].mesh, scene.rocks[j].T_world_rock), scene.rocks[j].id});
  return planning::planClamshellGrasp(target, scene.heightfield, neighbours, settings);
}

}  // namespace tactex::experiments
