#include <tactex/perception/tracking.hpp>
#include <tactex/solvers/correspondence.hpp>
#include <tactex/solvers/normals.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace tactex::perception {

std::string TrackingSettings::validate() const {
  if (const std::string p = icp.validate(); !p.empty()) return "icp: " + p;
  if (coarse_distances.empty() && fine_distances.empty()) return "need at least one coarse or fine distance";
  for (const double d : coarse_distances)
    if (!(d > 0.0)) return "coarse_distances must be positive";
  for (const double d : fine_distances)
    if (!(d > 0.0)) return "fine_distances must be positive";
  if (check_min_points < 3) return "check_min_points must be >= 3";
  if (!(check_max_distance > 0.0)) return "check_max_distance must be positive";
  if (!(average_max_loop_deg >= 0.0)) return "average_max_loop_deg must be >= 0";
  if (planar != Planar::kNone && planar != Planar::kCoarse && planar != Planar::kAll) return "unknown planar setting";
  if (coarse_max_iterations < 1) return "coarse_max_iterations must be >= 1";
  if (!(coarse_damping >= 0.0)) return "coarse_damping must be >= 0";
  if (!(coarse_tolerance > 0.0)) return "coarse_tolerance must be positive";
  if (fine_max_points < 10 || fine_window < 0) return "fine_max_points must be >= 10 and fine_window >= 0";
  if (coarse_stride < 1 || coarse_max_points < 10) return "coarse_stride must be >= 1 and coarse_max_points >= 10";
  if (!(target_margin >= 0.0)) return "target_margin must be >= 0";
  if (min_points < 3) return "min_points must be >= 3";
  if (!(min_fitness >= 0.0 && min_fitness <= 1.0)) return "min_fitness must be in [0, 1]";
  if (!(max_inverse_displacement > 0.0 && max_inverse_rotation_deg >= 0.0)) return "inverse-check limits must be positive";
  if (!(check_plus_max_share >= 0.0)) return "check_plus_max_share must be >= 0";
  return "";
}

const char* toString(TrackingStatus status) {
  switch (status) {
    case TrackingStatus::kOk: return "ok";
    case TrackingStatus::kTooFewPoints: return "too_few_points";
    case TrackingStatus::kInconsistent: return "inconsistent";
    case TrackingStatus::kNotConverged: return "not_converged";
  }
  return "?";
}

const char* toString(InverseCheck check) {
  switch (check) {
    case InverseCheck::kPassed: return "passed";
    case InverseCheck::kFailed: return "failed";
    case InverseCheck::kSkipped: return "skipped";
  }
  return "?";
}

namespace {

struct Source {
  std::vector<Eigen::Vector3f> points, normals;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

Source gather(const Observation& view, const std::vector<std::uint32_t>& pixels) {
  Source s;
  s.points.reserve(pixels.size());
  s.normals.reserve(pixels.size());
  for (const std::uint32_t i : pixels) {
    if (i >= view.cloud.points.size()) throw std::invalid_argument("trackMotion: change-set pixel outside the view");
    const Eigen::Vector3f& p = view.cloud.points[i];
    if (!p.allFinite()) continue;
    s.points.push_back(p);
    s.normals.push_back(view.normals[i]);
    s.centroid += p.cast<double>();
  }
  if (!s.points.empty()) s.centroid /= static_cast<double>(s.points.size());
  return s;
}

/// The view's usable points with normals near the source placed by T (its box grown by `margin`),
/// every `stride`-th pixel in u and v: the nearest-neighbour targets.
void nearTarget(const Observation& view, const std::vector<std::uint8_t>& use, const Source& source, const Isometry3& T,
                double margin, int stride, std::vector<Eigen::Vector3f>& points, std::vector<Eigen::Vector3f>& normals) {
  Eigen::AlignedBox3f box;
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (const Eigen::Vector3f& p : source.points) box.extend(R * p + t);
  box.min().array() -= static_cast<float>(margin);
  box.max().array() += static_cast<float>(margin);
  for (int v = 0; v < view.height(); v += stride)
    for (int u = 0; u < view.width(); u += stride) {
      const size_t i = static_cast<size_t>(v) * view.width() + u;
      const Eigen::Vector3f& p = view.cloud.points[i];
      if ((!use.empty() && !use[i]) || !p.allFinite() || !view.normals[i].allFinite() || !box.contains(p)) continue;
      points.push_back(p);
      normals.push_back(view.normals[i]);
    }
}

/// Every k-th source point, k chosen to keep at most `max_points`.
Source thinned(const Source& source, int max_points) {
  const size_t k = (source.points.size() + static_cast<size_t>(max_points) - 1) / static_cast<size_t>(max_points);
  if (k <= 1) return source;
  Source out;
  out.centroid = source.centroid;
  for (size_t i = 0; i < source.points.size(); i += k) {
    out.points.push_back(source.points[i]);
    out.normals.push_back(source.normals[i]);
  }
  return out;
}

/// Coarse stages (nearest neighbours over a thinned view and source, from the guess) then fine
/// stages (every source point, projective or nearest association) of `source` against `view`.
solvers::IcpResult match(const Source& source, const Observation& view, const std::vector<std::uint8_t>& use,
                         const Isometry3& T_initial, const TrackingSettings& s, const Eigen::Vector3d& support_normal,
                         int& iterations) {
  using Planar = TrackingSettings::Planar;
  Isometry3 T = T_initial;
  solvers::IcpResult result;
  iterations = 0;
  if (!s.coarse_distances.empty()) {
    const Source thin = thinned(source, s.coarse_max_points);
    const double radius = *std::max_element(s.coarse_distances.begin(), s.coarse_distances.end());
    std::vector<Eigen::Vector3f> points, normals;
    nearTarget(view, use, source, T, std::max(radius, s.target_margin), s.coarse_stride, points, normals);
    if (points.empty()) return result;  // nothing to match: kTooFewPoints
    const solvers::NearestNeighborTarget target(std::move(points), std::move(normals), static_cast<float>(radius));
    solvers::IcpSettings coarse = s.icp;
    coarse.translation_tolerance = coarse.rotation_tolerance = s.coarse_tolerance;
    coarse.damping = s.coarse_damping;
    coarse.max_iterations = s.coarse_max_iterations;
    coarse.min_correspondences = std::min(coarse.min_correspondences, static_cast<int>(thin.points.size()));
    if (s.planar != Planar::kNone) coarse.planar_normal = support_normal;
    result = solvers::alignIcpMultiScale(thin.points, target, T, s.coarse_distances, coarse, &thin.normals);
    iterations += result.iterations;
    if (result.status == solvers::IcpStatus::kTooFewPoints || result.status == solvers::IcpStatus::kDiverged) return result;
    T = result.T_target_source;
  }
  if (s.fine_distances.empty()) return result;
  const Source fine = thinned(source, s.fine_max_points);
  solvers::IcpSettings fine_icp = s.icp;
  if (s.planar == Planar::kAll) fine_icp.planar_normal = support_normal;
  if (s.fine_association == TrackingSettings::Association::kProjective) {
    const solvers::ProjectiveTarget target(view.intrinsics, view.cloud.points, view.normals, use, s.fine_window);
    result = solvers::alignIcpMultiScale(fine.points, target, T, s.fine_distances, fine_icp, &fine.normals);
  } else {
    const double radius = *std::max_element(s.fine_distances.begin(), s.fine_distances.end());
    std::vector<Eigen::Vector3f> points, normals;
    nearTarget(view, use, fine, T, radius, 1, points, normals);
    if (points.empty()) return result;
    const solvers::NearestNeighborTarget target(std::move(points), std::move(normals), static_cast<float>(radius));
    result = solvers::alignIcpMultiScale(fine.points, target, T, s.fine_distances, fine_icp, &fine.normals);
  }
  iterations += result.iterations;
  return result;
}

bool converged(const solvers::IcpResult& r, const TrackingSettings& s) {
  // Reaching max_iterations is the usual end here: below the noise, updates jitter with re-association.
  // The inverse check, not the update size, decides whether the motion is right.
  return (r.status == solvers::IcpStatus::kOk || r.status == solvers::IcpStatus::kNotConverged) &&
         r.fitness >= s.min_fitness;
}

}  // namespace

solvers::IcpResult alignToView(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                               const Observation& view, const std::vector<std::uint8_t>& use, const Isometry3& T_initial,
                               const TrackingSettings& settings, const Eigen::Vector3d& support_normal, bool& ok) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("TrackingSettings: " + problem);
  if (normals.size() != points.size()) throw std::invalid_argument("alignToView: one normal per point");
  Source source;
  const Eigen::Isometry3f T0 = T_initial.cast<float>();
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    // Only points the camera can see from T_initial: a model seen from every side is mostly hidden
    // from one view, and its hidden faces would pull towards the nearest visible surfaces.
    if (normals[i].allFinite() && (T0.linear() * normals[i]).dot(T0 * points[i]) >= 0.0f) continue;
    source.points.push_back(points[i]);
    source.normals.push_back(normals[i]);
    source.centroid += points[i].cast<double>();
  }
  ok = false;
  if (source.points.size() < static_cast<size_t>(settings.min_points)) return {};
  source.centroid /= static_cast<double>(source.points.size());
  int iterations = 0;
  solvers::IcpResult r = match(source, view, use, T_initial, settings, support_normal, iterations);
  r.iterations = iterations;
  ok = converged(r, settings);
  return r;
}

TrackingSettings withCoarseStagesUpTo(TrackingSettings settings, double max_distance) {
  std::vector<double>& d = settings.coarse_distances;
  d.erase(std::remove_if(d.begin(), d.end(), [&](double x) { return x > max_distance; }), d.end());
  return settings;
}

TrackingResult trackMotion(const Observation& P, const Observation& Q, const std::vector<std::uint32_t>& minus,
                           const std::vector<std::uint32_t>& plus, const Isometry3& T_initial,
                           const std::vector<std::uint8_t>& use_P, const std::vector<std::uint8_t>& use_Q,
                           const TrackingSettings& settings, const Eigen::Vector3d& support_normal) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("TrackingSettings: " + problem);
  if (P.width() != Q.width() || P.height() != Q.height() || P.normals.size() != P.cloud.points.size() ||
      Q.normals.size() != Q.cloud.points.size())
    throw std::invalid_argument("trackMotion: the views differ in size or lack normals");
  if ((!use_P.empty() && use_P.size() != P.cloud.points.size()) || (!use_Q.empty() && use_Q.size() != Q.cloud.points.size()))
    throw std::invalid_argument("trackMotion: a use mask differs in size from its view");
  if (!support_normal.allFinite()) throw std::invalid_argument("trackMotion: support_normal is not finite");
  const auto t0 = std::chrono::steady_clock::now();
  TrackingResult r;
  const Source minus_source = gather(P, minus), plus_source = gather(Q, plus);
  r.minus_points = minus_source.points.size();
  r.plus_points = plus_source.points.size();
  auto finish = [&](TrackingStatus status) {
    r.status = status;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  if (r.minus_points < static_cast<size_t>(settings.min_points)) return finish(TrackingStatus::kTooFewPoints);

  // Thesis Sec. 3.2: C- against the new view Q gives T (C- holds more points than C+) ...
  r.forward = match(minus_source, Q, use_Q, T_initial, settings, support_normal, r.iterations);
  r.T_motion = r.forward.T_target_source;
  r.fitness = r.forward.fitness;
  r.inlier_rmse = r.forward.inlier_rmse;
  // (C- is large enough: an ICP that ends with too few pairs lost them on the way, from a guess too
  // far off. That is a motion not found, which relocalization may still recover, not a small C-.)
  if (!converged(r.forward, settings)) return finish(TrackingStatus::kNotConverged);

  // ... and C+ against the old view P is the check: the two motions should be inverse to each other.
  if (!settings.check_inverse || r.plus_points < static_cast<size_t>(std::max(settings.check_min_points, settings.min_points)))
    return finish(TrackingStatus::kOk);
  int backward_iterations = 0;
  // It starts from T_forward^-1, already close: the wide coarse stages would only let it wander.
  const TrackingSettings check = withCoarseStagesUpTo(settings, settings.check_max_distance);
  r.backward = match(plus_source, P, use_P, r.T_motion.inverse(), check, support_normal, backward_iterations);
  if (!converged(r.backward, settings)) {
    r.check = InverseCheck::kFailed;
    return finish(TrackingStatus::kInconsistent);
  }
  const Isometry3 loop = r.backward.T_target_source * r.T_motion;  // P -> Q -> P: identity if consistent
  r.inverse_rotation_deg = Eigen::AngleAxisd(loop.linear()).angle() * 180.0 / M_PI;
  r.inverse_translation = (loop * minus_source.centroid - minus_source.centroid).norm();
  // The loop's displacement along each point's normal, RMS: at C-'s points (in P) the loop P -> Q -> P,
  // at C+'s points (in Q) the loop Q -> P -> Q.
  const auto normalDisplacement = [](const Source& source, const Isometry3& M) {
    double sum = 0.0;
    size_t n = 0;
    for (size_t k = 0; k < source.points.size(); ++k) {
      const Eigen::Vector3d p = source.points[k].cast<double>(), normal = source.normals[k].cast<double>();
      if (!normal.allFinite()) continue;
      const double d = normal.dot(M * p - p);
      sum += d * d;
      ++n;
    }
    return n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
  };
  r.inverse_displacement = normalDisplacement(minus_source, loop);
  r.inverse_displacement_plus = normalDisplacement(plus_source, r.T_motion * r.backward.T_target_source);
  const bool minus_closes = r.inverse_displacement <= settings.max_inverse_displacement;
  const bool small_plus = static_cast<double>(r.plus_points) <= settings.check_plus_max_share * static_cast<double>(r.minus_points);
  const bool closes = minus_closes || (settings.check_along == TrackingSettings::CheckAlong::kEither && small_plus &&
                                       r.inverse_displacement_plus <= settings.max_inverse_displacement);
  const bool consistent = closes &&
                          (settings.max_inverse_rotation_deg <= 0.0 || r.inverse_rotation_deg <= settings.max_inverse_rotation_deg);
  r.check = consistent ? InverseCheck::kPassed : InverseCheck::kFailed;
  if (consistent && settings.average_directions && r.inverse_rotation_deg <= settings.average_max_loop_deg &&
      minus_closes) {
    // Both directions measured the same motion: take the midpoint of T_forward and T_backward^-1 on
    // SE(3) (T_forward exp(log(T_forward^-1 T_backward^-1) / 2)), which halves independent errors.
    const Isometry3 delta = r.T_motion.inverse() * r.backward.T_target_source.inverse();
    const Eigen::AngleAxisd aa(delta.linear());
    Isometry3 half = Isometry3::Identity();
    half.linear() = Eigen::AngleAxisd(0.5 * aa.angle(), aa.axis()).toRotationMatrix();
    half.translation() = 0.5 * delta.translation();  // first order in the (small) loop angle
    r.T_motion = r.T_motion * half;
    r.averaged = true;
  }
  return finish(consistent ? TrackingStatus::kOk : TrackingStatus::kInconsistent);
}

}  // namespace tactex::perception
