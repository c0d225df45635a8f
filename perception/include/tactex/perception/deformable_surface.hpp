#pragma once
// Deformable surfaces (rock paper Sec. 4, Eq. 7-16; notebooks_docs/rocks.md, "Deformable surfaces"):
// a closed surface, a tessellated sphere started small around a point C inside the object, grows under
// the attraction of the features' skeleton polylines (a spring that fades out by t0, Eq. 10-11) and of
// the measured terrain points (a gravity towards each vertex's closest point, cut off at D, Eq. 12-13),
// held smooth by membrane and thin-plate terms (Eq. 9), and is integrated in time by Eq. (16).
//
// Deterministic: the same input gives the same surface. Works in the world frame, in metres.

#include <tactex/models/mesh.hpp>
#include <tactex/perception/feature_skeleton.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace tactex::perception {

/// The unit sphere by the icosahedron decomposition (rock paper Sec. 4, [6, 7]): the icosahedron's
/// triangles split into 4 `subdivisions` times, midpoints pushed onto the sphere. No poles; closed,
/// outward, 10 * 4^n + 2 vertices (n = 3: 642) and 20 * 4^n triangles. Throws for n < 0 or n > 7.
TriangleMesh icosphere(int subdivisions);

struct DeformableSurfaceSettings {
  int subdivisions = 3;          // icosphere level (642 vertices)
  double initial_radius = 0.01;  // m, R: the radius of the smallest object expected (initial sphere C + R u)
  // Smoothness, rock paper Eq. (9): w1 the membrane (first derivatives), w2 the thin plate (second
  // derivatives); per iteration, on the umbrella Laplacian (dimensionless: stable for w1 < 2, w2 < 1).
  double w1 = 0.1;
  double w2 = 0.02;
  // Features, rock paper Eq. (10)-(11): spring stiffness K (per iteration), cutoff r0 (m), fade-out
  // time t0 (iterations), and the width of the sigmoid sigma (logistic, in its argument's units).
  double K = 0.02;
  double r0 = 0.04;
  int t0 = 60;
  double sigmoid_width = 0.1;
  bool attenuation_gradient = false;  // include the S1 term of Eq. (14) (gradient of S; see rocks.md)
  // Terrain, rock paper Eq. (12)-(13): the gravity G / d^2 towards the closest measured point; within
  // the cutoff D a spring G / D^3 d instead; no data beyond `reach` (such vertices move by smoothness only).
  double terrain_gain = 1.35e-8;  // m^3 per iteration^2: G (= 0.5 D^3: a spring of stiffness 0.5 within D)
  double D = 0.003;               // m
  double reach = 0.05;         // m
  // Ours (rocks.md, "Deformable surfaces"): the weight of the terrain pulls' tangential part (1: the
  // paper's full pull; the discrete points otherwise pin the vertices sideways), the reverse pairing
  // (each point also pulls its closest vertex) and the reach of a point behind a vertex.
  double tangential_terrain = 0.3;
  double point_pull = 1.0;
  double back_reach = 0.006;  // m
  // Time integration, rock paper Eq. (16) with a damping factor: r(t+1) = r(t) + (1 - damping)(r(t) - r(t-1)) + F.
  double damping = 0.3;        // 0: the paper's undamped scheme
  double max_step = 0.0005;    // m, the largest displacement of a vertex in one iteration
  int max_iterations = 600;
  double tolerance = 1e-5;     // m, converged when after t0 the vertices move less than this on average in an iteration
  bool keep_snapshots = true;  // initial shape, t0 / 2, t0 and final (a Fig. 11 picture)

  std::string validate() const;
};

enum class DeformableSurfaceStatus {
  kOk,            // converged after t0
  kNotConverged,  // max_iterations reached while still moving
  kNoData,        // neither terrain points nor features: the initial sphere is returned
};

struct DeformableSurfaceResult {
  DeformableSurfaceStatus status = DeformableSurfaceStatus::kNoData;
  TriangleMesh mesh;                                         // world frame, closed, outward
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();  // m, of the enclosed volume (uniform density)
  Eigen::Vector3d main_axis = Eigen::Vector3d::UnitX();      // unit, the enclosed volume's longest principal axis, largest |component| > 0
  double volume = 0.0;                                       // m^3
  int iterations = 0;
  double last_step = 0.0;       // m, the largest vertex displacement of the last iteration
  double last_mean_step = 0.0;  // m, the mean vertex displacement of the last iteration
  double seconds = 0.0;
  std::vector<TriangleMesh> snapshots;  // world frame
  std::vector<int> snapshot_iterations;
};

/// S(r, t, F) of rock paper Eq. (11) for a vertex at distance `distance` (m) from the feature at
/// iteration t: sigma(1 - t / t0 - distance^2 / r0^2), sigma(x) = 1 / (1 + exp(-(x - 1/2) / width)),
/// about 1 at t = 0 on the feature, about 0 (< 0.7 % with width 0.1) at t = t0 or distance = r0.
double featureAttenuation(double t, double distance, const DeformableSurfaceSettings& settings);

/// Fits a deformable surface started at `start` (C, inside the object) to the measured points near the
/// object (world) and the features' skeleton polylines (each region one feature F of Eq. 10).
/// Throws std::invalid_argument on invalid settings or a non-finite start or point.
DeformableSurfaceResult fitDeformableSurface(const std::vector<Eigen::Vector3d>& terrain_points,
                                             const std::vector<FeaturePolyline>& features,
                                             const Eigen::Vector3d& start,
                                             const DeformableSurfaceSettings& settings = {});

/// Score: the mean distance (m) from the vertices of `surface` with z > min_z to the surface of
/// `truth` (both world frame; brute force over the triangles). NaN when no vertex is above min_z.
double meanVertexDistanceToMesh(const TriangleMesh& surface, const TriangleMesh& truth, double min_z);

}  // namespace tactex::perception
