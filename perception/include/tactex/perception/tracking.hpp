#pragma once
// Tracking the pushed object between two states (thesis Sec. 3.2): its motion T from ICP of the
// disappearing change set C- against the new view Q, checked by ICP of the appearing change set C+
// against the old view P: the two must be near-inverse.

#include <tactex/perception/observation.hpp>
#include <tactex/solvers/icp.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tactex::perception {

/// ICP settings for tracking: point-to-plane, Tukey, damped; converged below 0.1 mm / 0.1 mrad per
/// update or once the mean squared residual changes by under 1 % (depth noise is millimetres: below
/// that, updates only chase re-association jitter).
inline solvers::IcpSettings trackingIcpSettings() {
  solvers::IcpSettings s;
  s.max_iterations = 20;  // per stage
  s.relative_cost_tolerance = 1e-2;
  s.damping = 1e-6;       // a cylinder always slides: no step there rather than kDiverged (coarse: coarse_damping)
  s.translation_tolerance = 1e-4;
  s.rotation_tolerance = 1e-4;
  return s;
}

struct TrackingSettings {
  solvers::IcpSettings icp = trackingIcpSettings();     // metric, robust loss, tolerances (distances below)
  std::vector<double> coarse_distances = {0.12, 0.06, 0.03, 0.015};  // m: nearest-neighbour stages from the guess
  std::vector<double> fine_distances = {0.008, 0.004};  // m: full-resolution stages, point to plane
  enum class Association { kProjective, kNearest };
  Association fine_association = Association::kProjective;  // fine stages: the pixel a point projects to
                                                           // (and a window), or the exact 3D nearest neighbour
  int coarse_stride = 2;         // px: coarse targets take every stride-th pixel in u and v ...
  int coarse_max_points = 1000;  // ... and coarse sources at most this many points (evenly thinned)
  int fine_max_points = 3000;    // fine stages: at most this many source points (evenly thinned)
  int fine_window = 2;           // px: projective association searches (2 w + 1)^2 pixels
  double coarse_tolerance = 5e-4;  // m and rad: coarse stages stop at updates below this
  int coarse_max_iterations = 20;  // per coarse stage
  double coarse_damping = 1e-4;    // far from the answer all pairs may lie on one face (IcpSettings::damping)
  double target_margin = 0.1;    // m: coarse targets are the view's points within this (at least the widest
                                 // coarse distance) of the source's box
  int min_points = 100;          // fewer source points: kTooFewPoints
  double min_fitness = 0.3;      // final fraction of source points with a correspondence, else kNotConverged
  double max_inverse_displacement = 0.003;  // m: RMS of the loop's displacement along each point's
                                           // normal (forward then backward must come back) ...
  double max_inverse_rotation_deg = 0.0;   // deg: ... and, when > 0, the loop's angle at most this. The
                                           // normal displacement ignores slides the surface cannot show
                                           // (a cylinder turning about its axis), the angle does not
  bool check_inverse = true;
  enum class CheckAlong { kEither, kMinus };
  CheckAlong check_along = CheckAlong::kEither;  // kMinus: the loop is measured at C-'s points. kEither: also
                                           // at C+'s, when C+ holds at most check_plus_max_share of C-'s
                                           // points. A small C+ -> P is known only in the directions C+
                                           // shows (a tall box pushed away from the camera leaves in C+
                                           // a thin strip of its top, which slides along the top), and
                                           // C+'s own points do not see those slides
  double check_plus_max_share = 0.25;      // kEither: a C+ larger than this share of C- is checked at C-'s points
                                           // only (a C+ that large holds the motion: a loop its own points
                                           // pass and C-'s fail is a wrong forward motion)
  int check_min_points = 600;          // a C+ smaller than this (or min_points) skips the check: too little to hold a motion
  double check_max_distance = 0.03;    // m: the check (from T_forward^-1) skips coarse stages wider than this
  enum class Planar { kNone, kCoarse, kAll };
  Planar planar = Planar::kCoarse;  // stages whose steps keep the object on its support (turns about the
                                   // support normal, slides across it: IcpSettings::planar_normal) when
                                   // trackMotion is given the normal; later stages are free (6 DoF).
                                   // Coarse: a wide face sliding in its own plane (a tall box pushed
                                   // sideways) otherwise lets the far-off start tip it over
  bool average_directions = true;      // when the check passes with a loop angle below average_max_loop_deg,
  double average_max_loop_deg = 3.0;   // T is the midpoint of T_forward and T_backward^-1 (a turn about a
                                       // symmetry axis, larger, is not averaged: the forward one is kept),
                                       // and only when the loop passes at C-'s points (a slid C+ -> P
                                       // passed at C+'s own is not averaged in)
  std::string validate() const;
};

enum class TrackingStatus {
  kOk,
  kTooFewPoints,  // the change set is too small to match
  kInconsistent,  // C- -> Q and C+ -> P are not near-inverse
  kNotConverged,  // ICP diverged or matched too little of the change set (min_fitness); an ICP stage that
                  // ends at its iteration cap still counts as converged: the inverse check judges it
};
const char* toString(TrackingStatus status);

enum class InverseCheck { kPassed, kFailed, kSkipped /* C+ below check_min_points, or check_inverse off */ };
const char* toString(InverseCheck check);

struct TrackingResult {
  TrackingStatus status = TrackingStatus::kTooFewPoints;
  Isometry3 T_motion = Isometry3::Identity();  // camera frame: the object's points in P -> in Q
  solvers::IcpResult forward;    // C- -> Q (last stage)
  solvers::IcpResult backward;   // C+ -> P (last stage), when the check ran
  InverseCheck check = InverseCheck::kSkipped;
  bool averaged = false;               // T_motion is the midpoint of both directions
  double inverse_rotation_deg = 0.0;   // angle of the loop T_backward T_forward
  double inverse_translation = 0.0;    // m, the loop's displacement of the C- centroid
  double inverse_displacement = 0.0;   // m, RMS over C- of the loop's displacement along the normals
  double inverse_displacement_plus = 0.0;  // m, the same over C+ (the loop Q -> P -> Q at C+'s points)
  size_t minus_points = 0, plus_points = 0;
  int iterations = 0;                  // forward, all stages
  double fitness = 0.0, inlier_rmse = 0.0;  // forward, final stage (m)
  double seconds = 0.0;
};

/// `settings` with the coarse stages wider than `max_distance` (m) left out: for a registration that
/// starts near its answer, where wide gates would only let it wander (the inverse check, placed
/// relocalization hypotheses).
TrackingSettings withCoarseStagesUpTo(TrackingSettings settings, double max_distance);

/// `minus` (C-, pixels of P) is matched against Q and `plus` (C+, pixels of Q) against P, from
/// `T_initial` (identity, or the object's previous motion; never the commanded push). `use_P` /
/// `use_Q` (per pixel, or empty) say which view pixels may be matched: e.g. not the support plane.
/// `support_normal` (camera frame; zero when unknown) is the plane the object rests on, for
/// TrackingSettings::planar.
TrackingResult trackMotion(const Observation& P, const Observation& Q, const std::vector<std::uint32_t>& minus,
                           const std::vector<std::uint32_t>& plus, const Isometry3& T_initial,
                           const std::vector<std::uint8_t>& use_P, const std::vector<std::uint8_t>& use_Q,
                           const TrackingSettings& settings = {},
                           const Eigen::Vector3d& support_normal = Eigen::Vector3d::Zero());

/// The registration trackMotion runs on a change set (coarse nearest-neighbour stages from
/// `T_initial`, then the fine stages), on any points: `points` (camera frame of the view, with
/// unit `normals` or NaN) against `view`'s pixels where `use` is 1. Points whose normal, moved by
/// T_initial, faces away from the camera are left out. Used to relocalise a whole model when its
/// change sets gave an inconsistent motion. `converged` says whether the result passes
/// trackMotion's own test (status, min_fitness over the points kept).
solvers::IcpResult alignToView(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                               const Observation& view, const std::vector<std::uint8_t>& use, const Isometry3& T_initial,
                               const TrackingSettings& settings, const Eigen::Vector3d& support_normal, bool& converged);

}  // namespace tactex::perception
