#pragma once
// Superquadric fitting to a rock's visible surface (rock paper Sec. 3.2, Eq. (5)-(6)): semi-axes,
// shape exponents and pose by Levenberg-Marquardt (Ceres) from the ellipsoid of the points' moments.
//
// The superquadric is makeSuperquadric's (models/mesh.hpp, the parametric form of rock paper Eq. (5)): in its own frame
// z is the north-south axis (exponent e1, semi-axis a3), x and y span the east-west cross-section
// (exponent e2, semi-axes a1 and a2). Its inside-outside function, rock paper Eq. (5), is
//   F(X, Y, Z) = (|X/a1|^(2/e2) + |Y/a2|^(2/e2))^(e2/e1) + |Z/a3|^(2/e1),   (X, Y, Z) = T_sq_world p,
// 1 on the surface, < 1 inside, > 1 outside.

#include <tactex/models/pose.hpp>

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace tactex::solvers {

/// A superquadric placed in the world (the points' frame), as makeSuperquadric(a, e) placed by T_world_sq.
struct Superquadric {
  Eigen::Vector3d a = Eigen::Vector3d::Constant(0.01);  // m, semi-axes along the frame's x, y, z
  Eigen::Vector2d e = Eigen::Vector2d::Ones();           // (e1 north-south, e2 east-west)
  Isometry3 T_world_sq = Isometry3::Identity();          // the superquadric's frame (centre, axes)
};

/// F of rock paper Eq. (5) at a world point: 1 on the surface, < 1 inside, 0 at the centre.
double insideOutside(const Superquadric& sq, const Eigen::Vector3d& p_world);

/// Signed distance (m, > 0 outside) from p_world to the surface along the ray from the centre c:
/// F scales as s^(2/e1) along a ray, so the ray meets the surface at s = F^(-e1/2) and the distance
/// is |p - c| (1 - F^(-e1/2)). In magnitude at least the Euclidean distance to the surface (equal
/// where the ray meets the surface at a right angle: a sphere, the tips of the axes).
double radialDistance(const Superquadric& sq, const Eigen::Vector3d& p_world);

/// `sq` with each semi-axis raised, where it falls short, to the largest |coordinate| along that axis
/// of the finite `points_world` in its frame: the superquadric's box then holds the points (its
/// centre, axes and exponents unchanged). A fit to a partial view lies inside what it fitted (the
/// surface passes through the middle of the points' noise and bumps; Solina-Bajcsy's volume factor
/// pulls the unseen side in), so its semi-axes fall short of the extents the points themselves show.
Superquadric enclosePoints(const Superquadric& sq, const std::vector<Eigen::Vector3d>& points_world);

/// The error function minimised over the points p_i.
enum class SuperquadricError {
  kPaper,        // rock paper Eq. (6): E = sum_i (F(p_i) - 1)^2. F - 1 is ~(2 / e1) (radial distance) /
                 // size: rounder exponents shrink every residual, so with noise the fit drifts towards
                 // e -> 2, and nothing bounds the unseen side of a partial view
  kSolinaBajcsy, // E = sum_i (sqrt(a1 a2 a3) (F(p_i)^e1 - 1))^2 (Solina & Bajcsy 1990): F^e1 grows as the
                 // square of the radial scale, so a residual is ~2 (radial distance) / size whatever the
                 // exponents; the volume factor prefers the smallest superquadric that fits, which keeps
                 // the unseen side of a partial view closed
  kRadial,       // E = sum_i (|p_i - c| (1 - F(p_i)^(-e1/2)))^2: the radialDistance of each point (m), the
                 // distance to the surface along the ray from the centre c (Gross & Boult 1988, Whaite &
                 // Ferrie 1991). No volume factor: a partial view's unseen side is held only by what the
                 // points close (on the rocks, the footprints), and the fitted extents are not pulled in
};
const char* toString(SuperquadricError error);
/// The inverse of toString ("paper", "solina-bajcsy", "radial"); nullopt for any other name.
std::optional<SuperquadricError> superquadricErrorFromString(const std::string& name);

struct SuperquadricFitSettings {
  SuperquadricError error = SuperquadricError::kSolinaBajcsy;  // both recover noise-free shapes; with
                                            // 0.5-1 mm noise its surface error is a quarter of kPaper's
                                            // (superquadric_fit_test.cpp: held-out mean 0.36 mm against
                                            // 1.43 mm) and its fits converge in fewer iterations
  double min_exponent = 0.1;                // e1, e2 bounds (1: ellipsoidal, -> 0 boxy, 2: pinched/
  double max_exponent = 2.0;                //   octahedral); within (0, 4]
  double min_size = 0.001;                  // m, semi-axis bounds
  double max_size = 0.5;                    // m
  int max_iterations = 100;                 // Levenberg-Marquardt iterations (per run)
  double function_tolerance = 1e-6;         // converged when a step changes the cost by less than this
                                            // fraction of it
  size_t min_points = 20;                   // fewer finite points: kTooFewPoints
  size_t max_points = 0;                    // more finite points: every k-th is used, k = ceil(n /
                                            // max_points) (deterministic); 0: all
  bool all_axis_starts = true;              // true: three moment starts, the north-south axis along each
                                            // principal axis in turn, keeping the lowest final cost (the
                                            // axis the shape's exponents single out is not known from
                                            // the moments); false: one start, z along the principal axis
                                            // closest to world z. Ignored with an initial guess
  size_t start_points = 300;                // the runs from the starts use every k-th point (at most this
                                            // many), the best result is then refined on all points (a few
                                            // iterations); 0: every run on all points
  bool enclose_points = false;              // true: the fitted semi-axes are then raised to the points'
                                            // extents along them (enclosePoints, at most max_size): what
                                            // the fit returns holds what it fitted; `fitted_a` keeps the
                                            // fit's own. Costs and RMS stay the fit's
  bool analytic_jacobian = true;            // false: Ceres automatic differentiation of the same
                                            // residuals (same answer, several times slower)

  std::string validate() const;  // "" when usable
};

enum class SuperquadricFitStatus {
  kOk,            // converged (relative cost change, step or gradient below tolerance)
  kTooFewPoints,  // fewer than min_points finite points: `superquadric` is the default
  kNotConverged,  // max_iterations reached (or the refinement on all points failed): `superquadric` is
                  // the last iterate (usually usable)
  kFailed,        // the solver failed or gave non-finite parameters: `superquadric` is the start
};
const char* toString(SuperquadricFitStatus status);

/// The fitted superquadric in canonical form: its frame's z is the north-south axis (exponent e1,
/// semi-axis a3) pointing up (z_sq . world z >= 0); x and y span the east-west cross-section
/// (exponent e2) with a1 >= a2 (x the longer semi-axis of the cross-section) and x_sq . world x >= 0,
/// right-handed. These use the shape's exact symmetries (the x/y swap, half turns about an axis) and
/// do not change it. Which direction of the rock is the north-south axis is what the fit found: the
/// exponents single it out (when e1 ~ e2 any of the three axes would do, and the north-south one need
/// not be the most vertical). Compare semi-axes by direction (the frame's columns), not by index.
struct SuperquadricFit {
  SuperquadricFitStatus status = SuperquadricFitStatus::kTooFewPoints;
  Superquadric superquadric;
  Superquadric initial;             // the start of the kept run (moments, or the caller's guess clamped)
  Eigen::Vector3d fitted_a = Eigen::Vector3d::Zero();  // m, the fit's semi-axes before enclose_points
  SuperquadricError error = SuperquadricError::kSolinaBajcsy;  // the error function used
  size_t points = 0;                // points used (finite, after subsampling)
  int starts = 0;                   // starts tried (moment axis permutations, or the guess)
  int iterations = 0;               // Levenberg-Marquardt iterations over all runs (starts, refinement)
  double initial_cost = 0.0;        // 1/2 sum r_i^2 of the error function over the points at `initial` ...
  double final_cost = 0.0;          // ... and at `superquadric` (kSolinaBajcsy: a1 a2 a3 in units of the
                                    //   moment start's, so costs are dimensionless)
  double rms_inside_outside = 0.0;  // RMS of F(p_i) - 1 at the end
  double rms_radial_distance = 0.0; // m, RMS of radialDistance(p_i) at the end
  double seconds = 0.0;
};

/// Fits a superquadric to points on (part of) its surface, from the ellipsoid of the points' moments:
/// centroid, principal axes of the covariance (right-handed) and semi-axes sqrt(3 lambda) (exact for
/// points spread uniformly over a sphere's surface; on a partial view the unseen direction comes out
/// short, which is only a start), e1 = e2 = 1. Non-finite points are skipped. Settings that fail
/// validate() throw std::invalid_argument.
SuperquadricFit fitSuperquadric(const std::vector<Eigen::Vector3d>& points_world,
                                const SuperquadricFitSettings& settings = {});

/// The same from the caller's start (one run; sizes and exponents clamped into the settings'
/// bounds). A non-finite guess throws std::invalid_argument.
SuperquadricFit fitSuperquadric(const std::vector<Eigen::Vector3d>& points_world, const Superquadric& initial,
                                const SuperquadricFitSettings& settings = {});

}  // namespace tactex::solvers
