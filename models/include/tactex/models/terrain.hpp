#pragma once
// Terrain scenes of the rock-sampling line (rock paper Sec. 2; notebooks_docs/rocks.md): a sand patch
// as a heightfield, rocks partly buried in it, and the paper's range sensor (camera C and projector
// P). File format "tactex-scene/2" (notebooks_docs/scene-format.md, schemas/tactex-scene-2.schema.json).

#include <tactex/models/camera.hpp>
#include <tactex/models/image.hpp>
#include <tactex/models/mesh.hpp>
#include <tactex/models/pose.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tactex {

/// The sand: a patch centred at the world origin, mean surface z = 0.
struct TerrainSpec {
  Eigen::Vector2d size{0.5, 0.5};   // m
  double cell = 0.002;              // m, heightfield spacing
  double roughness = 0.001;         // m, RMS of the small-scale relief
  double roughness_scale = 0.008;   // m, its typical wavelength
  double undulation = 0.005;        // m, RMS of the large-scale relief (dunes)
  double undulation_scale = 0.2;    // m, its typical wavelength
  double friction = 0.8;            // Coulomb coefficient (part II's physics)
  Rgb8 color{194, 170, 120};
};

/// Heights on a regular grid: sample (i, j) is at x = x0 + i cell, y = y0 + j cell.
struct Heightfield {
  int nx = 0, ny = 0;
  double cell = 0.0;      // m
  double x0 = 0.0, y0 = 0.0;  // m, the first sample
  std::vector<float> z;   // m, row-major over j (ny rows of nx)

  float at(int i, int j) const { return z[static_cast<size_t>(j) * static_cast<size_t>(nx) + static_cast<size_t>(i)]; }
  /// Bilinear height at (x, y), clamped to the patch.
  double height(double x, double y) const;
  /// Two triangles per cell, normals up.
  TriangleMesh mesh() const;
};

/// The paper's sensor (Sec. 2): a camera and a projector at calibrated positions; 16-bit X, Y, Z.
struct RangeSensorSpec {
  int width = 256, height = 256;         // pixels
  double fov_deg = 30.0;                 // horizontal and vertical field of view
  Vec3 camera_position{0.0, -0.46188, 0.8};  // m: 0.8 m above the sand, looking down at 60 degrees
  Vec3 look_at{0.0, 0.0, 0.0};           // m
  double projector_offset = 0.3;         // m, the projector beside the camera along its x axis
  double noise = 0.0003;                 // m, Gaussian range noise along the ray (0: none)
  Vec3 volume_origin{-0.65, -0.65, -0.25};  // m, lower corner of the coded working volume
  double code_step = 2e-5;               // m per 16-bit code
};

/// The geometric sensor model (rock paper Sec. 5: "a sensor model provides the coordinates of P and C
/// in a common coordinate system"): what the selection step knows of the sensor.
struct RangeSensorGeometry {
  PinholeCamera camera;  // C and its intrinsics
  Vec3 projector{0.0, 0.0, 0.0};  // P, world frame

  /// Unit illumination direction at a world point: from P towards it.
  Vec3 illumination(const Vec3& p_world) const { return (p_world - projector).normalized(); }
};

RangeSensorGeometry sensorGeometry(const RangeSensorSpec& spec);

struct Rock {
  std::string id;
  Eigen::Vector3d a{0.02, 0.015, 0.01};  // m, the underlying superquadric's semi-axes
  Eigen::Vector2d e{1.0, 1.0};           // its exponents
  double irregularity = 0.08;            // relative amplitude of the radial noise on its surface
  std::uint64_t shape_seed = 0;          // the noise's seed
  TriangleMesh mesh;                     // rock frame
  Isometry3 T_world_rock = Isometry3::Identity();
  double burial = 0.0;    // share of its height below the sand, at its lowest point's column
  double mass = 0.1;      // kg
  Rgb8 color{120, 110, 100};
  std::uint16_t mask_value = 0;  // instance mask value, 1..N in file order
};

struct TerrainScene {
  std::string source;  // file it was read from ("" for code)
  std::uint64_t seed = 0;
  TerrainSpec terrain;
  Heightfield heightfield;
  RangeSensorSpec sensor;
  std::vector<Rock> rocks;
};

/// What `generate` in a terrain file (or a caller) asks for: `count` rocks placed at random.
struct RockGeneratorSpec {
  int min_count = 3, max_count = 8;
  double min_size = 0.02, max_size = 0.08;  // m, largest horizontal extent
  double max_burial = 0.3;                  // share of the height
  double touching = 0.25;                   // probability that a rock is placed against an earlier one
  double placement_radius = 0.12;           // m, rocks' centres within this of the patch centre
  double irregularity = 0.08;
};

/// The sand's heights (seeded): sums of random sinusoids at the two scales, RMS as specified.
Heightfield makeHeightfield(const TerrainSpec& spec, std::uint64_t seed);

/// A rock's mesh from its superquadric and radial noise (deterministic in shape_seed).
TriangleMesh makeRockMesh(const Rock& rock);

/// Sets T_world_rock so the rock stands at (x, y, yaw) with its lowest point `burial` of its height
/// below the sand there (the support it rests on).
void buryRock(Rock& rock, const Heightfield& sand, double x, double y, double yaw, double burial);

/// Rocks at random (seeded), apart or touching, none overlapping.
std::vector<Rock> generateRocks(const RockGeneratorSpec& spec, const Heightfield& sand, std::uint64_t seed);

/// Empty when fine, else the first problem (rocks overlapping, outside the patch, too deep).
std::string checkTerrainScene(const TerrainScene& scene);

/// Horizontal extent (m) of the rock's mesh as posed, and its vertical extent.
double rockSize(const Rock& rock);
double rockHeight(const Rock& rock);

}  // namespace tactex
