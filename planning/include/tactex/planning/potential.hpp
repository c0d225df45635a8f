#pragma once
// The potential over an object's configurations (thesis Sec. 4.1.1): a grid over (x, y, theta)
// (Eq. 4.1-4.2) with the repulsive potential of Eq. 4.3 per theta slice and the attractive
// potentials of Eq. 4.8-4.10; U = U_- + w_d U_+^dist + w_theta U_+^rot.

#include <tactex/planning/problem.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace tactex::planning {

/// The planner's settings (config section `planner`); lengths in metres, angles as named.
struct PlannerSettings {
  std::string kind = "astar";   // astar | nlopt
  double cell = 0.01;           // m: grid resolution in x and y
  double theta_step_deg = 10.0; // deg: grid resolution in theta (360 must be a multiple)
  double xi1 = 0.5;             // Eq. 4.8: preferred distance d_1* = xi1 l_1 (thesis Sec. 5.2.6: 0.5)
  double xi2 = 0.5;             //          and d_2* = xi2 l_2
  double theta_star_deg = 30.0; // Eq. 4.10: preferred rotation (Sec. 5.2.6: 30-45 deg)
  double sigma_d = 0.02;        // m: spread of the distance preference (Eq. 4.9)
  double sigma_theta_deg = 10.0;  // deg: spread of the rotation preference (Eq. 4.10)
  double w_d = 0.005;           // m^2: weight of the normalised distance Gaussian (peak 1 / (sigma_d
                                // sqrt(2 pi)) = 19.9 /m, so 0.1 m of clearance at the preferred shift)
  double w_theta = 0.05;        // m rad: weight of the rotation Gaussian (peak 2.29 /rad: 0.11 m)
  double d_max = 0.1;           // m: U_- of an inadmissible configuration (Eq. 4.3); clearances
                                // beyond it count as d_max (larger: goals drift far from obstacles,
                                // since every metre of clearance outweighs the attraction)
  double clearance = 0.01;      // m: obstacles (points, other footprints) are grown by this
  double astar_epsilon = 0.01;  // m: A* edge cost = length * (U - U_min + epsilon) (> 0: see astar.hpp)
  long max_expansions = 5000000;  // A*: nodes expanded at most (budget exhausted beyond)
  int nlopt_global_evaluations = 600;  // NLopt: ORIG_DIRECT_L evaluations (the global stage) ...
  int nlopt_local_evaluations = 150;   // ... and COBYLA's from the current pose and from DIRECT's best
  std::string validate() const;   // "" when usable
};

/// Potential, admissibility and clearance on the grid; cell (i, j, k) is the configuration
/// (origin + (i + 1/2, j + 1/2) cell, k theta_step), i along x, j along y.
class PotentialField {
 public:
  /// Throws std::invalid_argument on misuse (settings or problem that fail validate()).
  PotentialField(const PlanningProblem& problem, const PlannerSettings& settings);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int ntheta() const { return ntheta_; }
  double cell() const { return settings_.cell; }
  double thetaStep() const { return theta_step_; }
  const Vec2& origin() const { return origin_; }
  size_t size() const { return static_cast<size_t>(nx_) * static_cast<size_t>(ny_) * static_cast<size_t>(ntheta_); }
  size_t index(int i, int j, int k) const {
    return (static_cast<size_t>(k) * static_cast<size_t>(ny_) + static_cast<size_t>(j)) * static_cast<size_t>(nx_) +
           static_cast<size_t>(i);
  }
  bool contains(int i, int j) const { return i >= 0 && j >= 0 && i < nx_ && j < ny_; }

  double potential(size_t index) const { return potential_[index]; }  // U (unshifted)
  bool admissible(size_t index) const { return admissible_[index] != 0; }
  double clearance(size_t index) const { return clearance_[index]; }  // m: d of Eq. 4.3 (0 if inadmissible)
  Configuration configuration(int i, int j, int k) const;
  Configuration configurationOf(size_t index) const;  // of a node index
  /// The cell of c (theta wrapped), or false when (x, y) is off the grid.
  bool cellOf(const Configuration& c, int& i, int& j, int& k) const;

  /// The parts of U at any configuration: the attractive ones exactly, the repulsive one from the
  /// grid (bilinear in x, y within the nearest theta slice; d_max off the grid).
  double attractive(const Configuration& c) const;
  double repulsive(const Configuration& c) const;
  double potentialAt(const Configuration& c) const { return repulsive(c) + attractive(c); }
  /// The raster's clearance d (Eq. 4.3) near c: the smallest of the four cells around (x, y) in the
  /// nearest slice (0 off the grid or next to an inadmissible cell).
  double clearanceAt(const Configuration& c) const;
  /// How deep c lies in the inadmissible region by the raster: the smallest distance (m) of the four
  /// cells around to an admissible cell (0 when one of them is admissible; large off the grid).
  double depthAt(const Configuration& c) const;

  bool hasAdmissible() const { return admissible_count_ > 0; }
  size_t admissibleCount() const { return admissible_count_; }
  size_t argmin() const { return argmin_; }   // lowest U over admissible cells (first in index order)
  double minimum() const { return minimum_; }  // over admissible cells
  double maximum() const { return maximum_; }  // over admissible cells
  const Configuration& start() const { return start_; }  // the object's current pose: (centre, 0)
  const PlannerSettings& settings() const { return settings_; }
  const Footprint& footprint() const { return object_; }
  double seconds() const { return seconds_; }  // time to build the field

 private:
  /// The on-grid cells (at most 4) around c's position in its nearest slice; off_grid when some are not.
  int around(const Configuration& c, std::array<size_t, 4>& cells, bool& off_grid) const;

  PlannerSettings settings_;
  Footprint object_;
  Configuration start_;
  Vec2 origin_ = Vec2::Zero();
  int nx_ = 0, ny_ = 0, ntheta_ = 0;
  double theta_step_ = 0.0;
  std::vector<float> potential_, clearance_, depth_;
  std::vector<std::uint8_t> admissible_;
  size_t admissible_count_ = 0, argmin_ = 0;
  double minimum_ = 0.0, maximum_ = 0.0, seconds_ = 0.0;
};

/// theta wrapped to (-pi, pi].
double wrapAngle(double theta);

}  // namespace tactex::planning
