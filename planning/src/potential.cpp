// The potential field of thesis Sec. 4.1.1 on a grid over (x, y, theta).
//
// Repulsive (Eq. 4.3), per theta slice: the cells the footprint must not overlap (outside the table,
// obstacle points, other models' footprints, all grown by the clearance) are rasterised once; the
// centres where the footprint turned by theta overlaps them are that raster dilated by the turned
// footprint (a Minkowski sum: OpenCV's dilate with the footprint as the structuring element); centres
// out of the robot's reach are inadmissible too. d is the Euclidean distance transform of the
// admissible cells (distance to the nearest inadmissible one); U_- = d_max for inadmissible cells,
// else d_max - min(d, d_max).
//
// Attractive (Eq. 4.8-4.10): d((x, y), o_i) is the orthogonal distance of the position from the line
// through the current centre along o_i, preferred at d_i* = xi_i l_i (a normalised Gaussian of spread
// sigma_d). The two axis terms combine by a minimum of the (negative) potentials, each taken with a
// Gaussian of the same spread on the shift along its line: the thesis picks d_1* or d_2* "depending
// on the angle between push direction and the axes", i.e. one axis per push, and a push along an
// axis keeps a face square to the fingers (Sec. 4.3.2, Fig. 4.4). Summed, the terms are lowest where
// the two stripes cross: diagonal pushes onto slanted faces, which only one finger touches and which
// turned the default scene's book by 27 deg in push-test. Without the factor along the line any
// slide along a stripe would attract equally and the clearance term alone would decide how far.
// The minima are the four pure axis shifts (0, +-d_1*) and (+-d_2*, 0) in the (o_1, o_2) frame. The
// rotation term is Eq. 4.10 with theta wrapped to (-pi, pi].

#include <tactex/planning/potential.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tactex::planning {

namespace {

constexpr double kDeg = M_PI / 180.0;

double gaussian(double x, double mean, double sigma) {
  const double u = (x - mean) / sigma;
  return std::exp(-0.5 * u * u) / (sigma * std::sqrt(2.0 * M_PI));
}

bool finite(const Vec2& v) { return v.allFinite(); }

/// w_d U_+^dist at (x, y): Eq. 4.9 per axis, the better of the two (see the top of the file). The
/// distance from the line along o_1 is the shift along o_2, preferred at d_1* = xi1 l_1 (Eq. 4.8),
/// with the shift along o_1 preferred at 0; and the other way round.
double attractiveDistance(const Footprint& f, const PlannerSettings& s, double x, double y) {
  const Vec2 shift = Vec2(x, y) - f.centre;
  const double a1 = shift.dot(f.o1), a2 = shift.dot(f.o2);
  const auto along = [&](double slide) { return std::exp(-0.5 * (slide / s.sigma_d) * (slide / s.sigma_d)); };
  const double g1 = gaussian(std::abs(a2), s.xi1 * f.l1, s.sigma_d) * along(a1);
  const double g2 = gaussian(std::abs(a1), s.xi2 * f.l2, s.sigma_d) * along(a2);
  return s.w_d * -std::max(g1, g2);
}

/// w_theta U_+^rot (Eq. 4.10).
double attractiveRotation(const PlannerSettings& s, double theta) {
  return s.w_theta * -gaussian(wrapAngle(theta), s.theta_star_deg * kDeg, s.sigma_theta_deg * kDeg);
}

}  // namespace

double wrapAngle(double theta) {
  double t = std::remainder(theta, 2.0 * M_PI);  // [-pi, pi]
  if (t <= -M_PI) t += 2.0 * M_PI;
  return t;
}

std::string PlannerSettings::validate() const {
  if (kind != "astar" && kind != "nlopt") return "kind must be astar or nlopt, not '" + kind + "'";
  if (!(cell > 0.0 && std::isfinite(cell))) return "cell must be positive";
  if (!(theta_step_deg > 0.0 && theta_step_deg <= 180.0)) return "theta_step_deg must be in (0, 180]";
  const double slices = 360.0 / theta_step_deg;
  if (std::abs(slices - std::round(slices)) > 1e-6) return "theta_step_deg must divide 360";
  if (!(xi1 >= 0.0 && xi2 >= 0.0 && std::isfinite(xi1) && std::isfinite(xi2))) return "xi1 and xi2 must be >= 0";
  if (!std::isfinite(theta_star_deg)) return "theta_star_deg must be finite";
  if (!(sigma_d > 0.0 && std::isfinite(sigma_d))) return "sigma_d must be positive";
  if (!(sigma_theta_deg > 0.0 && std::isfinite(sigma_theta_deg))) return "sigma_theta_deg must be positive";
  if (!(w_d >= 0.0 && w_theta >= 0.0 && std::isfinite(w_d) && std::isfinite(w_theta))) return "w_d and w_theta must be >= 0";
  if (!(d_max > 0.0 && std::isfinite(d_max))) return "d_max must be positive";
  if (!(clearance >= 0.0 && std::isfinite(clearance))) return "clearance must be >= 0";
  if (!(astar_epsilon > 0.0 && std::isfinite(astar_epsilon))) return "astar_epsilon must be positive";
  if (max_expansions < 1) return "max_expansions must be >= 1";
  if (nlopt_global_evaluations < 0 || nlopt_local_evaluations < 1)
    return "nlopt_global_evaluations must be >= 0 and nlopt_local_evaluations >= 1";
  return "";
}

std::string PlanningProblem::validate() const {
  if (object.status != FootprintStatus::kOk) return std::string("the object's footprint is ") + toString(object.status);
  if (table.size() < 3) return "the table outline needs at least 3 vertices";
  if (!std::all_of(table.begin(), table.end(), finite)) return "the table outline is not finite";
  if (!(signedArea(table) > 0.0)) return "the table outline must be counter-clockwise with an area";
  if (!std::all_of(obstacle_points.begin(), obstacle_points.end(), finite)) return "an obstacle point is not finite";
  for (const auto& polygon : obstacle_polygons)
    if (!std::all_of(polygon.begin(), polygon.end(), finite)) return "an obstacle polygon is not finite";
  if (!finite(reach.base) || !(reach.min >= 0.0) || !(reach.max > reach.min) || !std::isfinite(reach.max))
    return "reach needs a finite base and 0 <= min < max";
  return "";
}

namespace {

/// OpenCV polygon in grid pixel coordinates (pixel (i, j) centred on integers), 8 bits of subpixel.
std::vector<cv::Point> toPixels(const std::vector<Vec2>& polygon, const Vec2& origin, double cell) {
  std::vector<cv::Point> out;
  out.reserve(polygon.size());
  for (const Vec2& p : polygon) {
    const Vec2 u = (p - origin) / cell - Vec2(0.5, 0.5);
    out.emplace_back(static_cast<int>(std::lround(u.x() * 256.0)), static_cast<int>(std::lround(u.y() * 256.0)));
  }
  return out;
}

void fill(cv::Mat& image, const std::vector<cv::Point>& polygon) {
  const cv::Point* points = polygon.data();
  const int count = static_cast<int>(polygon.size());
  cv::fillPoly(image, &points, &count, 1, cv::Scalar(1), cv::LINE_8, 8);
}

}  // namespace

PotentialField::PotentialField(const PlanningProblem& problem, const PlannerSettings& settings)
    : settings_(settings), object_(problem.object) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string p = settings.validate(); !p.empty()) throw std::invalid_argument("PlannerSettings: " + p);
  if (const std::string p = problem.validate(); !p.empty()) throw std::invalid_argument("PlanningProblem: " + p);
  const double cell = settings.cell;
  Vec2 lo = problem.table.front(), hi = lo;
  for (const Vec2& p : problem.table) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  origin_ = lo;
  nx_ = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell - 1e-9)));
  ny_ = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell - 1e-9)));
  ntheta_ = static_cast<int>(std::lround(360.0 / settings.theta_step_deg));
  theta_step_ = 2.0 * M_PI / ntheta_;
  start_ = {object_.centre.x(), object_.centre.y(), 0.0};

  // What the footprint must not overlap: outside the table, obstacles; grown by the clearance.
  cv::Mat table = cv::Mat::zeros(ny_, nx_, CV_8U);
  fill(table, toPixels(problem.table, origin_, cell));
  cv::Mat blocked = 1 - table;
  for (const Vec2& p : problem.obstacle_points) {
    const int i = static_cast<int>(std::floor((p.x() - origin_.x()) / cell));
    const int j = static_cast<int>(std::floor((p.y() - origin_.y()) / cell));
    if (contains(i, j)) blocked.at<std::uint8_t>(j, i) = 1;
  }
  for (const auto& polygon : problem.obstacle_polygons)
    if (polygon.size() >= 3) fill(blocked, toPixels(polygon, origin_, cell));
  const int grow = static_cast<int>(std::ceil(settings.clearance / cell - 1e-9));
  if (grow > 0) {
    const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * grow + 1, 2 * grow + 1));
    cv::dilate(blocked, blocked, disc, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(1));
  }

  // Reach (centre-based) and the attractive distance term, the same in every slice.
  std::vector<std::uint8_t> reachable(static_cast<size_t>(nx_) * static_cast<size_t>(ny_));
  std::vector<double> attract_xy(reachable.size());
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const Configuration c = configuration(i, j, 0);
      const double r = (Vec2(c.x, c.y) - problem.reach.base).norm();
      const size_t ij = static_cast<size_t>(j) * static_cast<size_t>(nx_) + static_cast<size_t>(i);
      reachable[ij] = r >= problem.reach.min && r <= problem.reach.max;
      attract_xy[ij] = attractiveDistance(object_, settings, c.x, c.y);
    }

  potential_.assign(size(), static_cast<float>(settings.d_max));
  clearance_.assign(size(), 0.0f);
  depth_.assign(size(), 0.0f);
  admissible_.assign(size(), 0);
  const int R = static_cast<int>(std::ceil(object_.radius / cell)) + 2;
  cv::Mat inadmissible, free_cells, distance, depth;
  for (int k = 0; k < ntheta_; ++k) {
    const double theta = k * theta_step_;
    // The footprint turned by theta, as a structuring element anchored at its centre.
    cv::Mat kernel = cv::Mat::zeros(2 * R + 1, 2 * R + 1, CV_8U);
    std::vector<cv::Point> shape;
    for (const Vec2& p : transformPolygon(object_.hull, object_.centre, theta, -object_.centre)) {
      const Vec2 u = p / cell + Vec2(R, R);
      shape.emplace_back(static_cast<int>(std::lround(u.x() * 256.0)), static_cast<int>(std::lround(u.y() * 256.0)));
    }
    fill(kernel, shape);
    kernel.at<std::uint8_t>(R, R) = 1;  // the centre itself, for footprints smaller than a cell
    cv::dilate(blocked, inadmissible, kernel, cv::Point(R, R), 1, cv::BORDER_CONSTANT, cv::Scalar(1));
    free_cells = cv::Mat::zeros(ny_, nx_, CV_8U);
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i < nx_; ++i)
        free_cells.at<std::uint8_t>(j, i) =
            !inadmissible.at<std::uint8_t>(j, i) && reachable[static_cast<size_t>(j) * static_cast<size_t>(nx_) + static_cast<size_t>(i)];
    cv::distanceTransform(free_cells, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    const cv::Mat blocked_cells = 1 - free_cells;
    cv::distanceTransform(blocked_cells, depth, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    const double rotation = attractiveRotation(settings, theta);
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i < nx_; ++i) {
        const size_t n = index(i, j, k);
        const size_t ij = static_cast<size_t>(j) * static_cast<size_t>(nx_) + static_cast<size_t>(i);
        const double repulsive = [&] {
          if (!free_cells.at<std::uint8_t>(j, i)) {
            depth_[n] = static_cast<float>(cell * static_cast<double>(depth.at<float>(j, i)));
            return settings.d_max;  // Eq. 4.3, not possible
          }
          const double d = cell * static_cast<double>(distance.at<float>(j, i));
          clearance_[n] = static_cast<float>(d);
          admissible_[n] = 1;
          return settings.d_max - std::min(d, settings.d_max);  // Eq. 4.3
        }();
        potential_[n] = static_cast<float>(repulsive + attract_xy[ij] + rotation);
      }
  }
  minimum_ = std::numeric_limits<double>::infinity();
  maximum_ = -std::numeric_limits<double>::infinity();
  for (size_t n = 0; n < size(); ++n) {
    if (!admissible_[n]) continue;
    ++admissible_count_;
    if (potential_[n] < minimum_) {
      minimum_ = potential_[n];
      argmin_ = n;
    }
    maximum_ = std::max(maximum_, static_cast<double>(potential_[n]));
  }
  if (admissible_count_ == 0) minimum_ = maximum_ = settings.d_max;
  seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Configuration PotentialField::configuration(int i, int j, int k) const {
  return {origin_.x() + (i + 0.5) * settings_.cell, origin_.y() + (j + 0.5) * settings_.cell, wrapAngle(k * theta_step_)};
}

bool PotentialField::cellOf(const Configuration& c, int& i, int& j, int& k) const {
  i = static_cast<int>(std::floor((c.x - origin_.x()) / settings_.cell));
  j = static_cast<int>(std::floor((c.y - origin_.y()) / settings_.cell));
  k = static_cast<int>(std::lround(wrapAngle(c.theta) / theta_step_));
  k = ((k % ntheta_) + ntheta_) % ntheta_;
  return contains(i, j);
}

double PotentialField::attractive(const Configuration& c) const {
  return attractiveDistance(object_, settings_, c.x, c.y) + attractiveRotation(settings_, c.theta);
}

double PotentialField::repulsive(const Configuration& c) const {
  int i = 0, j = 0, k = 0;
  cellOf(c, i, j, k);
  // U_- bilinear between the four cell centres around (x, y) in the nearest slice k (d_max off the grid).
  const double u = (c.x - origin_.x()) / settings_.cell - 0.5, v = (c.y - origin_.y()) / settings_.cell - 0.5;
  const int i0 = static_cast<int>(std::floor(u)), j0 = static_cast<int>(std::floor(v));
  const double fu = u - i0, fv = v - j0;
  double sum = 0.0;
  for (int dj = 0; dj <= 1; ++dj)
    for (int di = 0; di <= 1; ++di) {
      const double w = (di ? fu : 1.0 - fu) * (dj ? fv : 1.0 - fv);
      if (w == 0.0) continue;
      double value = settings_.d_max;
      if (contains(i0 + di, j0 + dj)) {
        const size_t n = index(i0 + di, j0 + dj, k);
        if (admissible_[n]) value = settings_.d_max - std::min<double>(clearance_[n], settings_.d_max);
      }
      sum += w * value;
    }
  return sum;
}

int PotentialField::around(const Configuration& c, std::array<size_t, 4>& cells, bool& off_grid) const {
  int i = 0, j = 0, k = 0;
  cellOf(c, i, j, k);
  const double u = (c.x - origin_.x()) / settings_.cell - 0.5, v = (c.y - origin_.y()) / settings_.cell - 0.5;
  const int i0 = static_cast<int>(std::floor(u)), j0 = static_cast<int>(std::floor(v));
  int n = 0;
  off_grid = false;
  for (int dj = 0; dj <= 1; ++dj)
    for (int di = 0; di <= 1; ++di) {
      if (contains(i0 + di, j0 + dj)) cells[static_cast<size_t>(n++)] = index(i0 + di, j0 + dj, k);
      else off_grid = true;
    }
  return n;
}

double PotentialField::depthAt(const Configuration& c) const {
  std::array<size_t, 4> cells{};
  bool off_grid = false;
  const int n = around(c, cells, off_grid);
  if (n == 0) return 1.0;  // off the grid: well outside the table
  double smallest = std::numeric_limits<double>::infinity();
  for (int m = 0; m < n; ++m) smallest = std::min<double>(smallest, depth_[cells[static_cast<size_t>(m)]]);
  return smallest;
}

double PotentialField::clearanceAt(const Configuration& c) const {
  std::array<size_t, 4> cells{};
  bool off_grid = false;
  const int n = around(c, cells, off_grid);
  if (off_grid) return 0.0;
  double smallest = std::numeric_limits<double>::infinity();
  for (int m = 0; m < n; ++m) smallest = std::min<double>(smallest, clearance_[cells[static_cast<size_t>(m)]]);
  return smallest;
}

Configuration PotentialField::configurationOf(size_t node) const {
  const size_t nx = static_cast<size_t>(nx_), ny = static_cast<size_t>(ny_);
  return configuration(static_cast<int>(node % nx), static_cast<int>((node / nx) % ny), static_cast<int>(node / (nx * ny)));
}

}  // namespace tactex::planning
