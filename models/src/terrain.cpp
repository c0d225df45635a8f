// The sand heightfield, rock shapes and their placement (notebooks_docs/rocks.md, "Terrain").

#include <tactex/models/terrain.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

namespace tactex {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRockDensity = 2600.0;  // kg/m^3, granite-like
constexpr double kGap = 0.0005;          // m, between touching rocks' hulls along their centre line

/// Random sinusoids z = A sum sin(k . x + phi), wavelengths in [0.5, 2] x scale, summing to `rms`.
struct Waves {
  std::vector<Eigen::Vector2d> k;
  std::vector<double> phase;
  double amplitude = 0.0;

  Waves(int count, double rms, double scale, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int n = 0; n < count; ++n) {
      const double wavelength = scale * std::pow(2.0, 2.0 * unit(rng) - 1.0);
      const double angle = 2.0 * kPi * unit(rng);
      k.push_back(2.0 * kPi / wavelength * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
      phase.push_back(2.0 * kPi * unit(rng));
    }
    amplitude = count > 0 ? rms / std::sqrt(0.5 * count) : 0.0;  // each sinusoid has RMS A / sqrt(2)
  }
  double operator()(double x, double y) const {
    double s = 0.0;
    for (size_t n = 0; n < k.size(); ++n) s += std::sin(k[n].x() * x + k[n].y() * y + phase[n]);
    return amplitude * s;
  }
};

/// The posed rock's support along a horizontal unit direction, from its frame's origin.
double support(const Rock& rock, const Eigen::Vector2d& direction) {
  double best = -std::numeric_limits<double>::infinity();
  const Eigen::Matrix3d R = rock.T_world_rock.linear();
  for (const Eigen::Vector3f& v : rock.mesh.vertices) best = std::max(best, (R * v.cast<double>()).head<2>().dot(direction));
  return best;
}

Eigen::Vector2d centre(const Rock& rock) { return rock.T_world_rock.translation().head<2>(); }

/// True when the rocks' hulls are apart along the line through their centres (a separating axis:
/// sufficient for being apart), by at least `gap`.
bool apart(const Rock& a, const Rock& b, double gap) {
  const Eigen::Vector2d d = centre(b) - centre(a);
  const double distance = d.norm();
  if (distance < 1e-9) return false;
  const Eigen::Vector2d u = d / distance;
  return support(a, u) + support(b, -u) + gap <= distance;
}

}  // namespace

double Heightfield::height(double x, double y) const {
  if (nx < 2 || ny < 2) throw std::logic_error("Heightfield::height: empty heightfield");
  const double fx = std::clamp((x - x0) / cell, 0.0, static_cast<double>(nx - 1));
  const double fy = std::clamp((y - y0) / cell, 0.0, static_cast<double>(ny - 1));
  const int i = std::min(static_cast<int>(fx), nx - 2), j = std::min(static_cast<int>(fy), ny - 2);
  const double s = fx - i, t = fy - j;
  return (1 - s) * (1 - t) * at(i, j) + s * (1 - t) * at(i + 1, j) + (1 - s) * t * at(i, j + 1) + s * t * at(i + 1, j + 1);
}

TriangleMesh Heightfield::mesh() const {
  TriangleMesh m;
  m.vertices.reserve(z.size());
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      m.vertices.emplace_back(static_cast<float>(x0 + i * cell), static_cast<float>(y0 + j * cell), at(i, j));
  const auto id = [&](int i, int j) { return j * nx + i; };
  m.triangles.reserve(2 * static_cast<size_t>(nx - 1) * static_cast<size_t>(ny - 1));
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {  // counter-clockwise seen from above
      m.triangles.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.triangles.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}

RangeSensorGeometry sensorGeometry(const RangeSensorSpec& spec) {
  RangeSensorGeometry g;
  g.camera.K.width = spec.width;
  g.camera.K.height = spec.height;
  const double half = std::tan(0.5 * spec.fov_deg * kPi / 180.0);
  g.camera.K.fx = 0.5 * spec.width / half;
  g.camera.K.fy = 0.5 * spec.height / half;
  g.camera.K.cx = 0.5 * (spec.width - 1);
  g.camera.K.cy = 0.5 * (spec.height - 1);
  g.camera.T_world_camera = lookAt(spec.camera_position, spec.look_at);
  g.projector = g.camera.T_world_camera * Vec3(spec.projector_offset, 0.0, 0.0);
  return g;
}

Heightfield makeHeightfield(const TerrainSpec& spec, std::uint64_t seed) {
  if (!(spec.cell > 0.0) || !(spec.size.minCoeff() > 2.0 * spec.cell))
    throw std::invalid_argument("makeHeightfield: the patch must span at least two cells");
  std::mt19937_64 rng(seed ^ 0x5a4dULL);
  const Waves dunes(8, spec.undulation, spec.undulation_scale, rng);
  const Waves ripples(48, spec.roughness, spec.roughness_scale, rng);
  Heightfield h;
  h.cell = spec.cell;
  h.nx = static_cast<int>(std::lround(spec.size.x() / spec.cell)) + 1;
  h.ny = static_cast<int>(std::lround(spec.size.y() / spec.cell)) + 1;
  h.x0 = -0.5 * (h.nx - 1) * spec.cell;
  h.y0 = -0.5 * (h.ny - 1) * spec.cell;
  h.z.resize(static_cast<size_t>(h.nx) * static_cast<size_t>(h.ny));
  for (int j = 0; j < h.ny; ++j)
    for (int i = 0; i < h.nx; ++i) {
      const double x = h.x0 + i * h.cell, y = h.y0 + j * h.cell;
      h.z[static_cast<size_t>(j) * static_cast<size_t>(h.nx) + static_cast<size_t>(i)] = static_cast<float>(dunes(x, y) + ripples(x, y));
    }
  return h;
}

TriangleMesh makeRockMesh(const Rock& rock) {
  TriangleMesh m = makeSuperquadric(rock.a, rock.e, 24, 36);
  // Radial noise: r -> r (1 + irregularity n(u)), n a sum of 6 sinusoids over the unit direction u,
  // normalised to unit RMS; smooth at the scale of the rock, so it stays star-shaped.
  std::mt19937_64 rng(rock.shape_seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Vector3d> directions;
  std::vector<double> frequency, phase;
  for (int k = 0; k < 6; ++k) {
    directions.push_back(Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized());
    frequency.push_back(1.0 + 2.0 * unit(rng));
    phase.push_back(2.0 * kPi * unit(rng));
  }
  const double scale = 1.0 / std::sqrt(0.5 * 6.0);
  for (Eigen::Vector3f& v : m.vertices) {
    const Eigen::Vector3d p = v.cast<double>();
    const double r = p.norm();
    if (r <= 0.0) continue;
    const Eigen::Vector3d u = p / r;
    double n = 0.0;
    for (size_t k = 0; k < directions.size(); ++k) n += std::sin(frequency[k] * kPi * u.dot(directions[k]) + phase[k]);
    v = (p * std::max(0.5, 1.0 + rock.irregularity * scale * n)).cast<float>();
  }
  return m;
}

void buryRock(Rock& rock, const Heightfield& sand, double x, double y, double yaw, double burial) {
  if (rock.mesh.empty()) throw std::invalid_argument("buryRock: rock '" + rock.id + "' has no mesh");
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  double z_min = std::numeric_limits<double>::infinity(), z_max = -z_min;
  for (const Eigen::Vector3f& v : rock.mesh.vertices) {
    const double z = (R * v.cast<double>()).z();
    z_min = std::min(z_min, z), z_max = std::max(z_max, z);
  }
  rock.burial = burial;
  rock.T_world_rock = Isometry3::Identity();
  rock.T_world_rock.linear() = R;
  rock.T_world_rock.translation() = Vec3(x, y, sand.height(x, y) - burial * (z_max - z_min) - z_min);
}

double rockSize(const Rock& rock) { return horizontalWidth(rock.mesh, rock.T_world_rock.linear()); }

double rockHeight(const Rock& rock) {
  double z_min = std::numeric_limits<double>::infinity(), z_max = -z_min;
  for (const Eigen::Vector3f& v : rock.mesh.vertices) {
    const double z = (rock.T_world_rock.linear() * v.cast<double>()).z();
    z_min = std::min(z_min, z), z_max = std::max(z_max, z);
  }
  return z_max - z_min;
}

std::vector<Rock> generateRocks(const RockGeneratorSpec& spec, const Heightfield& sand, std::uint64_t seed) {
  if (spec.min_count < 0 || spec.max_count < spec.min_count) throw std::invalid_argument("generateRocks: bad count range");
  if (!(spec.min_size > 0.0) || spec.max_size < spec.min_size) throw std::invalid_argument("generateRocks: bad size range");
  std::mt19937_64 rng(seed ^ 0x726f636bULL);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int count = std::uniform_int_distribution<int>(spec.min_count, spec.max_count)(rng);
  std::vector<Rock> rocks;
  for (int n = 0; n < count; ++n) {
    Rock rock;
    rock.id = "rock" + std::to_string(n);
    const double size = spec.min_size + (spec.max_size - spec.min_size) * unit(rng);
    // Semi-axes: flat-ish rocks, their largest horizontal semi-axis half the size (the noise and the
    // second axis keep the measured size near it).
    rock.a = Eigen::Vector3d(0.5 * size, 0.5 * size * (0.6 + 0.4 * unit(rng)), 0.5 * size * (0.4 + 0.35 * unit(rng)));
    rock.e = Eigen::Vector2d(0.4 + 0.8 * unit(rng), 0.4 + 0.8 * unit(rng));
    rock.irregularity = spec.irregularity;
    rock.shape_seed = rng();
    rock.mesh = makeRockMesh(rock);
    {  // the noise and the second axis change the extent: scale the rock to the size drawn
      buryRock(rock, sand, 0.0, 0.0, 0.0, 0.0);
      const double k = size / rockSize(rock);
      for (Eigen::Vector3f& v : rock.mesh.vertices) v *= static_cast<float>(k);
      rock.a *= k;
    }
    const int grey = 90 + static_cast<int>(70 * unit(rng));
    rock.color = Rgb8{static_cast<std::uint8_t>(grey + 10), static_cast<std::uint8_t>(grey), static_cast<std::uint8_t>(grey - 10)};
    const double burial = spec.max_burial * unit(rng);
    const double yaw = 2.0 * kPi * unit(rng);
    bool placed = false;
    for (int attempt = 0; attempt < 200 && !placed; ++attempt) {
      double x = 0.0, y = 0.0;
      if (!rocks.empty() && unit(rng) < spec.touching) {  // against an earlier rock, along a random direction
        const Rock& other = rocks[std::uniform_int_distribution<size_t>(0, rocks.size() - 1)(rng)];
        const double angle = 2.0 * kPi * unit(rng);
        const Eigen::Vector2d u(std::cos(angle), std::sin(angle));
        buryRock(rock, sand, 0.0, 0.0, yaw, burial);  // pose its shape to measure its support
        const double d = support(other, u) + support(rock, -u) + kGap;
        const Eigen::Vector2d c = centre(other) + d * u;
        x = c.x(), y = c.y();
      } else {
        const double r = spec.placement_radius * std::sqrt(unit(rng)), angle = 2.0 * kPi * unit(rng);
        x = r * std::cos(angle), y = r * std::sin(angle);
      }
      if (std::hypot(x, y) > spec.placement_radius + 0.5 * spec.max_size) continue;
      buryRock(rock, sand, x, y, yaw, burial);
      placed = std::all_of(rocks.begin(), rocks.end(), [&](const Rock& o) { return apart(o, rock, 0.5 * kGap); });
    }
    if (!placed) continue;  // the patch is full: fewer rocks (still deterministic)
    const double volume = std::abs(signedVolume(rock.mesh));
    rock.mass = kRockDensity * volume;
    rock.id = "rock" + std::to_string(rocks.size());
    rock.mask_value = static_cast<std::uint16_t>(rocks.size() + 1);
    rocks.push_back(std::move(rock));
  }
  return rocks;
}

std::string checkTerrainScene(const TerrainScene& scene) {
  const Heightfield& h = scene.heightfield;
  const double x1 = h.x0 + (h.nx - 1) * h.cell, y1 = h.y0 + (h.ny - 1) * h.cell;
  for (size_t i = 0; i < scene.rocks.size(); ++i) {
    const Rock& r = scene.rocks[i];
    std::ostringstream where;
    where << "rocks[" << i << "] ('" << r.id << "')";
    if (!(r.burial >= 0.0 && r.burial < 1.0)) return where.str() + ": burial must be in [0, 1)";
    const Eigen::Vector2d c = centre(r);
    const double reach = 0.5 * rockSize(r);
    if (c.x() - reach < h.x0 || c.x() + reach > x1 || c.y() - reach < h.y0 || c.y() + reach > y1)
      return where.str() + ": outside the terrain patch";
    for (size_t j = 0; j < i; ++j)
      if (!apart(scene.rocks[j], r, 0.0))
        return where.str() + ": overlaps rocks[" + std::to_string(j) + "] ('" + scene.rocks[j].id + "')";
  }
  return "";
}

}  // namespace tactex
