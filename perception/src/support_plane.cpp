#include <tactex/perception/support_plane.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

namespace tactex::perception {

std::string PlaneFitSettings::validate() const {
  if (!(inlier_threshold > 0.0)) return "inlier_threshold must be positive";
  if (iterations < 1) return "iterations must be >= 1";
  if (!(confidence > 0.0 && confidence < 1.0)) return "confidence must be in (0, 1)";
  if (stride < 1) return "stride must be >= 1";
  if (!(min_inlier_fraction > 0.0 && min_inlier_fraction <= 1.0)) return "min_inlier_fraction must be in (0, 1]";
  if (refinements < 0) return "refinements must be >= 0";
  return "";
}

const char* toString(PlaneFitStatus status) {
  switch (status) {
    case PlaneFitStatus::kOk: return "ok";
    case PlaneFitStatus::kTooFewPoints: return "too_few_points";
    case PlaneFitStatus::kNoConsensus: return "no_consensus";
  }
  return "?";
}

namespace {

/// Least-squares plane through points (the eigenvector of the smallest eigenvalue of their
/// covariance is the normal); false when they are (nearly) collinear.
bool fitLeastSquares(const std::vector<Eigen::Vector3d>& points, Plane& plane) {
  if (points.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : points) C += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
  if (eig.info() != Eigen::Success || eig.eigenvalues()(1) <= 1e-12 * std::max(1.0, eig.eigenvalues()(2))) return false;
  plane.normal = eig.eigenvectors().col(0).normalized();
  plane.d = -plane.normal.dot(mean);
  return true;
}

/// The plane through three points (thesis Eq. (B.6)); false when they are collinear.
bool planeThrough(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, Plane& plane) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double len = n.norm();
  if (len < 1e-9) return false;
  plane.normal = n / len;
  plane.d = -plane.normal.dot(a);
  return true;
}

}  // namespace

PlaneFitResult fitSupportPlane(const OrganizedCloud& cloud, const PlaneFitSettings& settings,
                               const std::vector<std::uint8_t>* use) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("PlaneFitSettings: " + problem);
  if (use && use->size() != cloud.points.size()) throw std::invalid_argument("fitSupportPlane: mask size differs");
  const auto t0 = std::chrono::steady_clock::now();
  PlaneFitResult result;
  result.inliers.assign(cloud.points.size(), 0);

  auto usable = [&](size_t i) { return cloud.points[i].allFinite() && (!use || (*use)[i]); };
  std::vector<Eigen::Vector3d> sample;  // the strided points hypotheses are scored on
  for (int v = 0; v < cloud.height; v += settings.stride)
    for (int u = 0; u < cloud.width; u += settings.stride) {
      const size_t i = static_cast<size_t>(v) * cloud.width + u;
      if (usable(i)) sample.push_back(cloud.points[i].cast<double>());
    }
  for (size_t i = 0; i < cloud.points.size(); ++i) result.valid_count += usable(i);
  if (sample.size() < 3) {
    result.status = PlaneFitStatus::kTooFewPoints;
    return result;
  }

  // RANSAC (thesis App. B.2): planes through three random points, scored by their inlier count
  // (Eq. (B.8)); the random draws follow the seed.
  std::mt19937_64 rng(settings.seed);
  std::uniform_int_distribution<size_t> pick(0, sample.size() - 1);
  Plane best;
  size_t best_count = 0;
  // Adaptive stopping (Fischler and Bolles 1981): with inlier ratio w, a sample of three is all
  // inliers with probability w^3; after N = log(1 - confidence) / log(1 - w^3) samples, one was.
  int needed = settings.iterations;
  for (int it = 0; it < std::min(needed, settings.iterations); ++it, ++result.iterations) {
    Plane hypothesis;
    if (!planeThrough(sample[pick(rng)], sample[pick(rng)], sample[pick(rng)], hypothesis)) continue;
    size_t count = 0;
    for (const auto& p : sample) count += std::abs(hypothesis.signedDistance(p)) <= settings.inlier_threshold;
    if (count > best_count) {
      best_count = count;
      best = hypothesis;
      const double w = static_cast<double>(count) / static_cast<double>(sample.size());
      const double all_inliers = w * w * w;
      if (all_inliers >= 1.0 - 1e-12) needed = it + 1;
      else needed = static_cast<int>(std::ceil(std::log(1.0 - settings.confidence) / std::log(1.0 - all_inliers)));
    }
  }
  if (static_cast<double>(best_count) < settings.min_inlier_fraction * static_cast<double>(sample.size()) || best_count < 3) {
    result.status = PlaneFitStatus::kNoConsensus;
    return result;
  }

  // Least-squares refinement on all inliers of the full-resolution cloud.
  auto collectInliers = [&](const Plane& plane, std::vector<Eigen::Vector3d>* points) {
    size_t count = 0;
    double sq = 0.0;
    for (size_t i = 0; i < cloud.points.size(); ++i) {
      result.inliers[i] = 0;
      if (!usable(i)) continue;
      const Eigen::Vector3d p = cloud.points[i].cast<double>();
      const double e = plane.signedDistance(p);
      if (std::abs(e) > settings.inlier_threshold) continue;
      result.inliers[i] = 1;
      ++count;
      sq += e * e;
      if (points) points->push_back(p);
    }
    result.inlier_count = count;
    result.rms = count ? std::sqrt(sq / static_cast<double>(count)) : 0.0;
  };
  Plane plane = best;
  for (int r = 0; r < settings.refinements; ++r) {
    std::vector<Eigen::Vector3d> inliers;
    collectInliers(plane, &inliers);
    Plane refined;
    if (!fitLeastSquares(inliers, refined)) break;
    plane = refined;
  }
  // Normal towards the cloud frame's origin: n . (0 - p) > 0 for points on the plane, i.e. d > 0.
  if (plane.d < 0.0) {
    plane.normal = -plane.normal;
    plane.d = -plane.d;
  }
  collectInliers(plane, nullptr);
  result.plane = plane;
  result.status = PlaneFitStatus::kOk;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace tactex::perception
