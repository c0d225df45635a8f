#include <tactex/sim/grasp_world.hpp>

#include "mjcf_text.hpp"

#include <tactex/models/mesh.hpp>

#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>
#include <utility>
#include <stdexcept>

namespace tactex::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity = 9.81;
constexpr double kLiftGain = 2000.0;   // N/m of the lift actuator
constexpr double kJawOvershoot = 0.1;  // rad the jaw targets lie past the closed joint limit
constexpr double kJawArmature = 0.002;  // kg m^2 added to each hinge (keeps the light jaws stable)

// Collision bits: a pair collides when (contype1 & conaffinity2) || (contype2 & conaffinity1).
// Sand, jaws and supports only collide with rocks; rocks with everything.
constexpr int kSandBit = 1, kJawBit = 2, kSupportBit = 4, kRockBit = 8;
constexpr int kRockAffinity = kSandBit | kJawBit | kRockBit;  // rocks on the sand
constexpr int kBuriedRockAffinity = kSupportBit | kJawBit | kRockBit;  // buried rocks: their supports instead
constexpr int kWellSides = 8;
constexpr double kWellTop = 0.0005;      // m below the sand at the rock's centre
constexpr double kWellMinHeight = 0.003;  // m above the rock's lowest point at least
constexpr double kWellGap = 0.001;       // m between the buried part and a wall
constexpr double kWellNeighbourMargin = 0.003;  // m: a wall this close to another rock's vertex is left out


std::string rockBody(size_t i) { return "rock_" + std::to_string(i); }
const char* kLiftJoint = "lift";
const char* kJawJoints[2] = {"jaw_pos", "jaw_neg"};  // jaw +y, jaw -y

/// The closed jaw +y (the shell part of the half ball y >= 0, gripper frame) as convex pieces: the
/// corners of each band x sector patch at the inner and outer radius. Pole at +y.
std::vector<std::vector<Eigen::Vector3d>> shellPieces(const GraspExecutionSettings& s) {
  const double ro = s.jaw_radius, ri = s.jaw_radius - s.jaw_thickness;
  auto dir = [](double psi, double chi) {
    return Eigen::Vector3d(std::sin(psi) * std::cos(chi), std::cos(psi), std::sin(psi) * std::sin(chi));
  };
  std::vector<std::vector<Eigen::Vector3d>> out;
  for (int b = 0; b < s.shell_bands; ++b) {
    const double psi0 = 0.5 * kPi * b / s.shell_bands, psi1 = 0.5 * kPi * (b + 1) / s.shell_bands;
    for (int k = 0; k < s.shell_sectors; ++k) {
      const double chi0 = 2 * kPi * k / s.shell_sectors, chi1 = 2 * kPi * (k + 1) / s.shell_sectors;
      std::vector<Eigen::Vector3d> dirs;
      if (b == 0) dirs.push_back(Eigen::Vector3d::UnitY());
      else {
        dirs.push_back(dir(psi0, chi0));
        dirs.push_back(dir(psi0, chi1));
      }
      dirs.push_back(dir(psi1, chi0));
      dirs.push_back(dir(psi1, chi1));
      // The patch's middle at the outer radius: the piece bulges out like the shell.
      dirs.push_back(dir(0.5 * (psi0 + psi1), 0.5 * (chi0 + chi1)));
      std::vector<Eigen::Vector3d> piece;
      for (size_t d = 0; d < dirs.size(); ++d) {
        piece.push_back(ro * dirs[d]);
        if (d + 1 < dirs.size()) piece.push_back(ri * dirs[d]);
      }
      out.push_back(piece);
    }
  }
  return out;
}

/// The sand's lowest height and its height range (at least 0.1 mm: MuJoCo needs a positive size).
std::pair<double, double> sandRange(const Heightfield& hf) {
  const auto [lo, hi] = std::minmax_element(hf.z.begin(), hf.z.end());
  return {static_cast<double>(*lo), std::max(1e-4, static_cast<double>(*hi) - static_cast<double>(*lo))};
}

/// Fills the loaded model's sand hfield with the heightfield.
void sandElevation(mjModel* M, const Heightfield& hf) {
  const int id = mj_name2id(M, mjOBJ_HFIELD, "sand");
  if (id < 0 || M->hfield_nrow[id] != hf.ny || M->hfield_ncol[id] != hf.nx)
    throw std::logic_error("grasp model: the sand hfield does not match the heightfield");
  const auto [zmin, range] = sandRange(hf);
  float* data = M->hfield_data + M->hfield_adr[id];
  for (int j = 0; j < hf.ny; ++j)
    for (int i = 0; i < hf.nx; ++i)
      data[j * hf.nx + i] = static_cast<float>((static_cast<double>(hf.at(i, j)) - zmin) / range);
}

double totalGripperMass(const GraspExecutionSettings& s) { return s.gripper_mass + 2 * s.jaw_mass; }

/// A buried rock's hull overlaps the sand: it stands on hidden supports instead (graspMjcf).
bool onSupports(const Rock& rock) { return rock.burial > 0.0; }

Eigen::Vector3d bodyCom(const mjData* d, int body) {
  return {d->xipos[3 * body], d->xipos[3 * body + 1], d->xipos[3 * body + 2]};
}

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

}  // namespace

const char* toString(GraspExecutionResult::Status status) {
  switch (status) {
    case GraspExecutionResult::kLifted: return "lifted";
    case GraspExecutionResult::kDropped: return "dropped";
    case GraspExecutionResult::kMissed: return "missed";
    case GraspExecutionResult::kFailed: return "failed";
  }
  return "?";
}

std::string GraspExecutionSettings::validate() const {
  auto finite = [](double v) { return std::isfinite(v); };
  for (double v : {jaw_radius, open_angle, lift, hold, jaw_torque, lift_force, timestep, jaw_thickness, gripper_mass,
                   jaw_mass, jaw_friction, settle_time, close_time, lift_speed, success_fraction})
    if (!finite(v)) return "every setting must be finite";
  if (!(jaw_radius > 0.0)) return "jaw_radius must be positive";
  if (!(open_angle > 0.0 && open_angle < kPi)) return "open_angle must be in (0, pi) rad";
  if (!(lift > 0.0)) return "lift must be positive";
  if (!(hold >= 0.0 && settle_time >= 0.0)) return "hold and settle_time must be >= 0";
  if (!(close_time > 0.0 && lift_speed > 0.0)) return "close_time and lift_speed must be positive";
  if (!(timestep > 0.0 && timestep <= 0.01)) return "timestep must be in (0, 0.01] s";
  if (!(jaw_thickness > 0.0 && jaw_thickness < jaw_radius)) return "jaw_thickness must be in (0, jaw_radius)";
  if (!(shell_bands >= 1 && shell_sectors >= 4)) return "shell_bands must be >= 1 and shell_sectors >= 4";
  if (!(gripper_mass > 0.0 && jaw_mass > 0.0)) return "masses must be positive";
  if (!(jaw_torque > 0.0)) return "jaw_torque must be positive";
  if (!(lift_force > totalGripperMass(*this) * kGravity))
    return "lift_force must exceed the gripper's weight (gripper_mass + 2 jaw_mass) g";
  if (!(jaw_friction > 0.0)) return "jaw_friction must be positive";
  if (!(success_fraction > 0.0 && success_fraction <= 1.0)) return "success_fraction must be in (0, 1]";
  return "";
}

std::string graspMjcf(const TerrainScene& scene, const Isometry3& T_world_gripper, const GraspExecutionSettings& s) {
  if (const std::string problem = s.validate(); !problem.empty())
    throw std::invalid_argument("GraspExecutionSettings: " + problem);
  const Heightfield& hf = scene.heightfield;
  if (hf.nx < 2 || hf.ny < 2 || hf.z.size() != static_cast<size_t>(hf.nx) * static_cast<size_t>(hf.ny) ||
      !(hf.cell > 0.0))
    throw std::invalid_argument("executeClamshellGrasp: the scene has no usable heightfield");

  std::ostringstream x;
  x << std::setprecision(9);
  x << "<mujoco model=\"tactex_grasp\">\n"
    << "  <option timestep=\"" << s.timestep
    << "\" cone=\"elliptic\" impratio=\"10\" iterations=\"30\" tolerance=\"1e-8\" gravity=\"0 0 " << -kGravity
    << "\"><flag multiccd=\"enable\"/></option>\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <size njmax=\"3000\" nconmax=\"1000\" nstack=\"2000000\"/>\n"
    << "  <default><geom condim=\"3\" solref=\"0.01 1\" solimp=\"0.95 0.99 0.001\"/></default>\n"
    << "  <asset>\n";

  // The sand: MuJoCo 2.2.2 reads hfield elevations from files only, so the model declares the grid
  // and sandElevation() fills mjModel::hfield_data after loading (heights in [0, 1] times size[2]
  // above the geom; row r at y = -size[1] + r 2 size[1] / (nrow - 1), column c likewise in x).
  const auto [zmin, range] = sandRange(hf);
  const double sx = 0.5 * (hf.nx - 1) * hf.cell, sy = 0.5 * (hf.ny - 1) * hf.cell;
  x << "    <hfield name=\"sand\" nrow=\"" << hf.ny << "\" ncol=\"" << hf.nx << "\" size=\"" << sx << ' ' << sy << ' '
    << range << " 0.05\"/>\n";

  for (size_t i = 0; i < scene.rocks.size(); ++i) {
    std::vector<Eigen::Vector3d> vs;
    for (const auto& v : scene.rocks[i].mesh.vertices) vs.push_back(v.cast<double>());
    x << "    <mesh name=\"" << rockBody(i) << "\" vertex=\"" << mjcf::vertexList(vs) << "\"/>\n";
  }
  const auto pieces = shellPieces(s);
  for (int side = 0; side < 2; ++side)
    for (size_t k = 0; k < pieces.size(); ++k) {
      std::vector<Eigen::Vector3d> ps = pieces[k];
      if (side == 1)
        for (auto& p : ps) p.y() = -p.y();
      x << "    <mesh name=\"" << kJawJoints[side] << '_' << k << "\" vertex=\"" << mjcf::vertexList(ps) << "\"/>\n";
    }
  x << "  </asset>\n  <worldbody>\n";

  const double friction = scene.terrain.friction;
  // The sand is a geom of the world body: MuJoCo 2.2.2's broadphase pairs every body with the world
  // and with any other static body holding a plane or hfield, and has room for each pair once only.
  x << "    <geom name=\"sand\" type=\"hfield\" hfield=\"sand\" pos=\"" << mjcf::vec({hf.x0 + sx, hf.y0 + sy, zmin})
    << "\" contype=\"" << kSandBit << "\" conaffinity=\"0\" friction=\"" << friction << " 0.005 0.0001\"/>\n"
    << "    <geom name=\"floor\" type=\"plane\" size=\"5 5 0.1\" pos=\"0 0 " << zmin - 0.5 << "\" contype=\"" << kSandBit
    << "\" conaffinity=\"0\"/>\n";

  // What holds a buried rock (it does not collide with the sand: its hull overlaps it), static boxes
  // of the world body that only buried rocks touch (rock paper: the rocks rest in sand): a floor
  // under its lowest point as wide as its footprint, and a well of kWellSides walls around its
  // buried part, from the floor to kWellTop below the sand at its centre (a rock on a point rolls
  // off a bare floor within half a second). A wall that would cut into another rock is left out.
  std::vector<TriangleMesh> posed;
  for (const Rock& r : scene.rocks) posed.push_back(transformed(r.mesh, r.T_world_rock));
  for (size_t i = 0; i < scene.rocks.size(); ++i) {
    const Rock& r = scene.rocks[i];
    if (!onSupports(r)) continue;
    const Aabb b = bounds(posed[i]);
    const Eigen::Vector3d half(0.5 * b.extent().x(), 0.5 * b.extent().y(), 0.01);
    const Eigen::Vector3d c(0.5 * (b.min.x() + b.max.x()), 0.5 * (b.min.y() + b.max.y()), b.min.z() - half.z());
    x << "    <geom name=\"support_" << i << "\" type=\"box\" size=\"" << mjcf::vec(half) << "\" pos=\"" << mjcf::vec(c)
      << "\" contype=\"" << kSupportBit << "\" conaffinity=\"0\" friction=\"" << friction << " 0.005 0.0001\" rgba=\"0 0 0 0\"/>\n";
    // Walls at least kWellMinHeight high, even where that is above the sand (only this rock feels them).
    const double top = std::max(hf.height(c.x(), c.y()) - kWellTop, b.min.z() + kWellMinHeight);
    // The buried part's outline: the vertices below the walls' top and where the mesh's edges cross
    // that height (the hull there can reach beyond every vertex below it).
    std::vector<Eigen::Vector2d> buried;
    for (const Eigen::Vector3f& v : posed[i].vertices)
      if (v.z() <= top) buried.push_back(v.head<2>().cast<double>());
    for (const Eigen::Vector3i& t : posed[i].triangles)
      for (int e = 0; e < 3; ++e) {
        const Eigen::Vector3d p0 = posed[i].vertices[static_cast<size_t>(t[e])].cast<double>();
        const Eigen::Vector3d p1 = posed[i].vertices[static_cast<size_t>(t[(e + 1) % 3])].cast<double>();
        if ((p0.z() - top) * (p1.z() - top) < 0.0) buried.push_back((p0 + (top - p0.z()) / (p1.z() - p0.z()) * (p1 - p0)).head<2>());
      }
    for (int k = 0; k < kWellSides; ++k) {
      const double angle = 2.0 * kPi * k / kWellSides;
      const Eigen::Vector2d u(std::cos(angle), std::sin(angle));
      double reach = 0.0;  // the buried part's support function along u, from the centre
      for (const Eigen::Vector2d& q : buried) reach = std::max(reach, u.dot(q - c.head<2>()));
      const double thickness = 0.01, width = 2.0 * (reach + thickness) * std::tan(kPi / kWellSides) + 0.002;
      const double hz = 0.5 * (top - b.min.z());
      const Eigen::Vector3d wc(c.x() + (reach + kWellGap + 0.5 * thickness) * u.x(), c.y() + (reach + kWellGap + 0.5 * thickness) * u.y(),
                               b.min.z() + hz);
      const Mat3 R = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // box x along u
      const Eigen::Vector3d wh(0.5 * thickness, 0.5 * width, hz);
      bool cuts = false;  // another rock's vertex inside the wall
      for (size_t j = 0; j < posed.size() && !cuts; ++j)
        if (j != i)
          for (const Eigen::Vector3f& v : posed[j].vertices) {
            const Eigen::Vector3d q = R.transpose() * (v.cast<double>() - wc);
            if ((q.cwiseAbs().array() <= wh.array() + kWellNeighbourMargin).all()) {
              cuts = true;
              break;
            }
          }
      if (cuts) continue;
      x << "    <geom name=\"well_" << i << '_' << k << "\" type=\"box\" size=\"" << mjcf::vec(wh) << "\" pos=\"" << mjcf::vec(wc)
        << "\" quat=\"" << mjcf::quat(R) << "\" contype=\"" << kSupportBit << "\" conaffinity=\"0\" friction=\"" << friction
        << " 0.005 0.0001\" rgba=\"0 0 0 0\"/>\n";
    }
  }
  for (size_t i = 0; i < scene.rocks.size(); ++i) {
    const Rock& r = scene.rocks[i];
    const MassProperties mp = massProperties(r.mesh, r.mass);
    const Mat3& I = mp.inertia;
    x << "    <body name=\"" << rockBody(i) << "\" pos=\"" << mjcf::vec(r.T_world_rock.translation()) << "\" quat=\""
      << mjcf::quat(r.T_world_rock.linear()) << "\">\n"
      << "      <freejoint/>\n"
      << "      <inertial pos=\"" << mjcf::vec(mp.center) << "\" mass=\"" << r.mass << "\" fullinertia=\"" << I(0, 0) << ' '
      << I(1, 1) << ' ' << I(2, 2) << ' ' << I(0, 1) << ' ' << I(0, 2) << ' ' << I(1, 2) << "\"/>\n"
      << "      <geom name=\"" << rockBody(i) << "\" type=\"mesh\" mesh=\"" << rockBody(i) << "\" contype=\"" << kRockBit
      << "\" conaffinity=\"" << (onSupports(r) ? kBuriedRockAffinity : kRockAffinity) << "\" friction=\"" << friction
      << " 0.005 0.0001\"/>\n"
      << "    </body>\n";
  }

  // The gripper: the lifting body at T_world_gripper on a world-z slide; the jaws hinge about its x.
  const Mat3 R = T_world_gripper.linear();
  const Eigen::Vector3d up_local = R.transpose() * Eigen::Vector3d::UnitZ();
  const double m = totalGripperMass(s);
  const double jaw_inertia = 2.0 / 3.0 * s.jaw_mass * s.jaw_radius * s.jaw_radius;
  x << "    <body name=\"gripper\" pos=\"" << mjcf::vec(T_world_gripper.translation()) << "\" quat=\"" << mjcf::quat(R) << "\">\n"
    << "      <joint name=\"" << kLiftJoint << "\" type=\"slide\" axis=\"" << mjcf::vec(up_local) << "\" damping=\""
    << 2 * std::sqrt(kLiftGain * m) << "\"/>\n"
    << "      <inertial pos=\"0 0 0\" mass=\"" << s.gripper_mass << "\" diaginertia=\"0.01 0.01 0.01\"/>\n";
  const double half_open = 0.5 * s.open_angle;
  const double jaw_gain = 10.0 * s.jaw_torque;  // N m / rad: the torque limit 0.1 rad before the target
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;  // jaw +y opens by +half_open about x, jaw -y by -half_open
    const Mat3 open = Eigen::AngleAxisd(sign * half_open, Eigen::Vector3d::UnitX()).toRotationMatrix();
    // Joint angle 0 = open; closed at -sign half_open (the joint limit).
    const double lo = side == 0 ? -half_open : -0.05, hi = side == 0 ? 0.05 : half_open;
    x << "      <body name=\"" << kJawJoints[side] << "\" pos=\"0 0 0\" quat=\"" << mjcf::quat(open) << "\">\n"
      << "        <joint name=\"" << kJawJoints[side] << "\" type=\"hinge\" axis=\"1 0 0\" limited=\"true\" range=\"" << lo
      << ' ' << hi << "\" armature=\"" << kJawArmature << "\" damping=\""
      << 2 * std::sqrt(jaw_gain * (kJawArmature + jaw_inertia)) << "\"/>\n"
      << "        <inertial pos=\"0 " << sign * 0.5 * s.jaw_radius << " 0\" mass=\"" << s.jaw_mass << "\" diaginertia=\""
      << jaw_inertia << ' ' << jaw_inertia << ' ' << jaw_inertia << "\"/>\n";
    for (size_t k = 0; k < pieces.size(); ++k)
      x << "        <geom name=\"" << kJawJoints[side] << '_' << k << "\" type=\"mesh\" mesh=\"" << kJawJoints[side] << '_'
        << k << "\" contype=\"" << kJawBit << "\" conaffinity=\"0\" friction=\"" << s.jaw_friction
        << " 0.005 0.0001\" priority=\"1\"/>\n";
    x << "      </body>\n";
  }
  x << "    </body>\n  </worldbody>\n  <actuator>\n"
    << "    <position name=\"" << kLiftJoint << "\" joint=\"" << kLiftJoint << "\" kp=\"" << kLiftGain
    << "\" forcelimited=\"true\" forcerange=\"" << -s.lift_force << ' ' << s.lift_force << "\"/>\n";
  for (int side = 0; side < 2; ++side)
    x << "    <position name=\"" << kJawJoints[side] << "\" joint=\"" << kJawJoints[side] << "\" kp=\"" << jaw_gain
      << "\" forcelimited=\"true\" forcerange=\"" << -s.jaw_torque << ' ' << s.jaw_torque << "\"/>\n";
  x << "  </actuator>\n</mujoco>\n";
  return x.str();
}

namespace {

/// The grasp simulated; rock_index -1: the target is whichever rock rose most by the end of the lift.
GraspExecutionResult simulateGrasp(const TerrainScene& scene, int rock_index, const Isometry3& T_world_gripper,
                                   const GraspExecutionSettings& s) {
  if (const std::string problem = s.validate(); !problem.empty())
    throw std::invalid_argument("GraspExecutionSettings: " + problem);
  if (rock_index < -1 || rock_index >= static_cast<int>(scene.rocks.size()))
    throw std::invalid_argument("executeClamshellGrasp: rock index " + std::to_string(rock_index) +
                                " is not in the scene's " + std::to_string(scene.rocks.size()) + " rocks");
  if (!T_world_gripper.matrix().allFinite()) throw std::invalid_argument("executeClamshellGrasp: non-finite pose");
  const auto wall0 = std::chrono::steady_clock::now();
  const std::string xml = graspMjcf(scene, T_world_gripper, s);

  std::string error;
  std::unique_ptr<mjModel, MjModelDeleter> model(mjcf::loadMjcfText(xml, "tactex_grasp.xml", error));
  if (!model) throw std::runtime_error("MuJoCo rejected the grasp model: " + error);
  mjModel* M = model.get();
  sandElevation(M, scene.heightfield);
  std::unique_ptr<mjData, MjDataDeleter> data(mj_makeData(M));
  mjData* D = data.get();

  const int lift_act = mj_name2id(M, mjOBJ_ACTUATOR, kLiftJoint);
  const int jaw_act[2] = {mj_name2id(M, mjOBJ_ACTUATOR, kJawJoints[0]), mj_name2id(M, mjOBJ_ACTUATOR, kJawJoints[1])};
  std::vector<int> bodies;
  for (size_t i = 0; i < scene.rocks.size(); ++i) bodies.push_back(mj_name2id(M, mjOBJ_BODY, rockBody(i).c_str()));
  const size_t n_rocks = bodies.size();
  mj_forward(M, D);
  std::vector<Eigen::Vector3d> com0;
  for (int b : bodies) com0.push_back(bodyCom(D, b));

  GraspExecutionResult result;
  const double dt = M->opt.timestep;
  const double weight_offset = totalGripperMass(s) * kGravity / kLiftGain;  // feed-forward of the weight
  const double half_open = 0.5 * s.open_angle;
  double lift_target = 0.0, close_share = 0.0;
  bool diverged = false;
  auto step = [&]() {
    D->ctrl[lift_act] = lift_target + weight_offset;
    D->ctrl[jaw_act[0]] = -close_share * (half_open + kJawOvershoot);
    D->ctrl[jaw_act[1]] = close_share * (half_open + kJawOvershoot);
    mj_step(M, D);
    ++result.steps;
    for (int w : {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC, mjWARN_CONTACTFULL, mjWARN_CNSTRFULL})
      if (D->warning[w].number > 0) diverged = true;
  };
  auto run = [&](double seconds, const auto& each) {
    const long n = std::lround(seconds / dt);
    for (long k = 1; k <= n && !diverged; ++k) {
      each(static_cast<double>(k) / static_cast<double>(n));
      step();
    }
  };
  auto nothing = [](double) {};

  // Settle with the gripper open at its pose; the lift is measured from the settled rock.
  const int jaw_body[2] = {mj_name2id(M, mjOBJ_BODY, kJawJoints[0]), mj_name2id(M, mjOBJ_BODY, kJawJoints[1])};
  auto jawTouchesRock = [&]() {
    for (int k = 0; k < D->ncon; ++k) {
      const int b1 = M->geom_bodyid[D->contact[k].geom1], b2 = M->geom_bodyid[D->contact[k].geom2];
      for (int j : jaw_body)
        if ((b1 == j || b2 == j) && std::find(bodies.begin(), bodies.end(), b1 == j ? b2 : b1) != bodies.end())
          return true;
    }
    return false;
  };
  result.open_jaws_touched = jawTouchesRock();
  run(s.settle_time, [&](double) { result.open_jaws_touched |= jawTouchesRock(); });
  std::vector<double> z_start(n_rocks);
  for (size_t i = 0; i < n_rocks; ++i) z_start[i] = bodyCom(D, bodies[i]).z();
  auto risen = [&](size_t i) { return bodyCom(D, bodies[i]).z() - z_start[i]; };
  // Close.
  run(s.close_time, [&](double share) { close_share = share; });
  run(0.1, nothing);
  // Lift until the closed bowl's bottom is `lift` above the sand it started in.
  const Vec3 c = T_world_gripper.translation();
  const double bowl_depth = std::max(0.0, scene.heightfield.height(c.x(), c.y()) - (c.z() - s.jaw_radius));
  const double rise = s.lift + bowl_depth;
  run(rise / s.lift_speed, [&](double share) { lift_target = share * rise; });
  run(0.2, nothing);
  const double threshold = s.success_fraction * s.lift;
  // Every rock: up at the end of the lift, and still up throughout the hold.
  std::vector<char> up(n_rocks, 0), stayed(n_rocks, 0);
  std::vector<double> max_rise(n_rocks, 0.0), held(n_rocks, 0.0);
  for (size_t i = 0; i < n_rocks; ++i) {
    max_rise[i] = risen(i);
    up[i] = stayed[i] = max_rise[i] >= threshold;
  }
  int target = rock_index;
  if (target < 0 && n_rocks > 0)
    target = static_cast<int>(std::max_element(max_rise.begin(), max_rise.end()) - max_rise.begin());
  // Hold.
  run(s.hold, [&](double) {
    for (size_t i = 0; i < n_rocks; ++i) {
      const double h = risen(i);
      max_rise[i] = std::max(max_rise[i], h);
      if (h < threshold) stayed[i] = 0;
      if (stayed[i]) held[i] += dt;
    }
  });
  for (size_t i = 0; i < n_rocks; ++i) {
    max_rise[i] = std::max(max_rise[i], risen(i));
    if (risen(i) < threshold) stayed[i] = 0;
    if (up[i] && stayed[i] && !diverged) result.lifted_rocks.push_back(static_cast<int>(i));
  }
  result.rock = target;
  const bool lifted = target >= 0 && up[static_cast<size_t>(target)];
  const bool dropped = target >= 0 && !stayed[static_cast<size_t>(target)];
  if (target >= 0) {
    const auto t = static_cast<size_t>(target);
    result.lifted_height = risen(t);
    result.max_lifted_height = max_rise[t];
    result.held_seconds = held[t];
  }

  result.seconds = D->time;
  for (size_t i = 0; i < n_rocks; ++i) {
    const double d = (bodyCom(D, bodies[i]) - com0[i]).norm();
    result.displacement.push_back(d);
    if (static_cast<int>(i) != target) result.max_other_displacement = std::max(result.max_other_displacement, d);
    const int b = bodies[i];
    Isometry3 T = Isometry3::Identity();
    T.translation() = Vec3(D->xpos[3 * b], D->xpos[3 * b + 1], D->xpos[3 * b + 2]);
    T.linear() = Eigen::Quaterniond(D->xquat[4 * b], D->xquat[4 * b + 1], D->xquat[4 * b + 2], D->xquat[4 * b + 3])
                     .normalized()
                     .toRotationMatrix();
    result.final_poses.push_back(T);
  }
  std::ostringstream detail;
  detail << std::setprecision(3);
  if (result.open_jaws_touched) detail << "the open jaws touched a rock where they were placed; ";
  if (diverged) {
    result.status = GraspExecutionResult::kFailed;
    detail << "MuJoCo's simulation diverged or ran out of contact space";
  } else if (target < 0) {
    result.status = GraspExecutionResult::kMissed;
    detail << "no rock in the scene";
  } else if (!lifted) {
    result.status = GraspExecutionResult::kMissed;
    detail << "the rock rose " << 1000 * result.max_lifted_height << " mm of the " << 1000 * threshold
           << " mm needed: not captured";
  } else if (dropped) {
    result.status = GraspExecutionResult::kDropped;
    detail << "the rock fell after " << result.held_seconds << " s of the " << s.hold << " s hold";
  } else {
    result.status = GraspExecutionResult::kLifted;
    detail << "the rock rose " << 1000 * result.lifted_height << " mm and was held " << s.hold << " s";
  }
  if (result.lifted_rocks.size() > 1) detail << " (" << result.lifted_rocks.size() << " rocks lifted together)";
  result.detail = detail.str();
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

}  // namespace

GraspExecutionResult executeClamshellGrasp(const TerrainScene& scene, int rock_index, const Isometry3& T_world_gripper,
                                           const GraspExecutionSettings& settings) {
  if (rock_index < 0 || static_cast<size_t>(rock_index) >= scene.rocks.size())
    throw std::invalid_argument("executeClamshellGrasp: rock index " + std::to_string(rock_index) +
                                " is not in the scene's " + std::to_string(scene.rocks.size()) + " rocks");
  return simulateGrasp(scene, rock_index, T_world_gripper, settings);
}

GraspExecutionResult executeClamshellGrasp(const TerrainScene& scene, const Isometry3& T_world_gripper,
                                           const GraspExecutionSettings& settings) {
  return simulateGrasp(scene, -1, T_world_gripper, settings);
}

}  // namespace tactex::sim
