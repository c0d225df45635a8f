#include <tactex/perception/turn_search.hpp>

#include <tactex/solvers/correspondence.hpp>
#include <tactex/solvers/icp.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tactex::perception {

std::string TurnSearchSettings::validate() const {
  if (!(step_deg > 0.0 && step_deg <= 90.0)) return "step_deg must be in (0, 90]";
  if (window < 1) return "window must be at least 1";
  if (max_points < 50) return "max_points must be at least 50";
  if (!(std::isfinite(gate) && gate > 0.0)) return "gate must be positive";
  if (!(std::isfinite(reach) && reach >= 4.0 * gate)) return "reach must be at least 4 gates";
  if (candidates < 1) return "candidates must be at least 1";
  if (!(std::isfinite(clash) && clash > gate)) return "clash must exceed the gate";
  if (!(min_drop > 0.0 && min_drop < 1.0)) return "min_drop must be in (0, 1)";
  if (!(max_ratio > 0.0 && max_ratio < 1.0)) return "max_ratio must be in (0, 1)";
  if (!(std::isfinite(min_agreement_ratio) && min_agreement_ratio >= 1.0)) return "min_agreement_ratio must be at least 1";
  return "";
}

namespace {

constexpr size_t kMinPoints = 50;

struct Sample {
  std::vector<Eigen::Vector3f> points, normals;
};

/// At most `max` of the finite points, evenly by index; normals kept beside them.
Sample evenly(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals, int max) {
  std::vector<size_t> finite;
  for (size_t i = 0; i < points.size(); ++i)
    if (points[i].allFinite()) finite.push_back(i);
  const size_t stride = std::max<size_t>(1, (finite.size() + static_cast<size_t>(max) - 1) / static_cast<size_t>(max));
  Sample s;
  for (size_t k = 0; k < finite.size(); k += stride) {
    s.points.push_back(points[finite[k]]);
    s.normals.push_back(normals[finite[k]]);
  }
  return s;
}

/// What the points of `from`, moved by T, say about `to`'s surface: a point agrees when `to` has a
/// point within `gate`; it clashes with it when its nearest point of `to` (within `reach`) lies
/// within `gate` sideways of it but `clash` or more along that point's normal (the point floats in
/// front of, or sinks behind, a surface `to` saw: a mug's handle turned onto its body); beside
/// `to`'s surface, or a little off it (noise), it says nothing. How much of the surface two partial
/// views share (a mug's whole body at any turn, more where their patches happen to coincide) is no
/// evidence; a clash is.
struct Tally {
  size_t agree = 0, clash = 0;
};
void tally(const std::vector<Eigen::Vector3f>& from, const Eigen::Isometry3f& T, const solvers::NearestNeighborTarget& to, float gate,
           float clash, float reach, Tally& out) {
  solvers::TargetPoint hit;
  for (const Eigen::Vector3f& point : from) {
    const Eigen::Vector3f p = T * point;
    if (!to.find(p, reach, hit)) continue;
    const Eigen::Vector3f d = p - hit.point;
    if (d.squaredNorm() <= gate * gate) {
      ++out.agree;
    } else if (hit.normal.allFinite()) {
      const float along = hit.normal.dot(d);
      if (std::abs(along) >= clash && (d - hit.normal * along).norm() <= gate) ++out.clash;
    }
  }
}

/// The signed turn of T about u (the angle by which it turns a direction perpendicular to u).
double turnAbout(const Isometry3& T, const Eigen::Vector3d& u) {
  const Eigen::Vector3d x = u.unitOrthogonal(), y = u.cross(x), turned = T.linear() * x;
  return std::atan2(turned.dot(y), turned.dot(x));
}

}  // namespace

TurnSearchResult searchTurn(const std::vector<Eigen::Vector3f>& a_points, const std::vector<Eigen::Vector3f>& a_normals,
                            const std::vector<Eigen::Vector3f>& b_points, const std::vector<Eigen::Vector3f>& b_normals,
                            const Eigen::Vector3d& axis, const TurnSearchSettings& settings) {
  if (const std::string p = settings.validate(); !p.empty()) throw std::invalid_argument("TurnSearchSettings: " + p);
  if (a_normals.size() != a_points.size() || b_normals.size() != b_points.size())
    throw std::invalid_argument("searchTurn: one normal per point");
  if (!axis.allFinite() || axis.norm() < 1e-9) throw std::invalid_argument("searchTurn: the axis must be a non-zero direction");
  TurnSearchResult result;
  const Sample A = evenly(a_points, a_normals, settings.max_points), B = evenly(b_points, b_normals, settings.max_points);
  if (A.points.size() < kMinPoints || B.points.size() < kMinPoints) return result;

  const Eigen::Vector3d u = axis.normalized();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : B.points) c += p.cast<double>();
  c /= static_cast<double>(B.points.size());
  const float gate = static_cast<float>(settings.gate), coarse_gate = 2.0f * gate;
  // Point-to-plane ICP needs the target's normals: A's points with a finite one.
  std::vector<Eigen::Vector3f> target_points, target_normals;
  for (size_t i = 0; i < A.points.size(); ++i)
    if (A.normals[i].allFinite()) target_points.push_back(A.points[i]), target_normals.push_back(A.normals[i]);
  if (target_points.size() < kMinPoints) return result;
  const float reach = static_cast<float>(settings.reach);
  const solvers::NearestNeighborTarget in_A(A.points, A.normals, reach), in_B(B.points, B.normals, reach);
  const solvers::NearestNeighborTarget icp_target(target_points, target_normals, reach);
  const Sample B_coarse = evenly(B.points, B.normals, std::max(static_cast<int>(kMinPoints), settings.max_points / 5));
  // Clashes: clashing points over agreeing and clashing ones, both ways pooled (1 when too few
  // count); agreement: agreeing points over all of both sets' points.
  const float clash = static_cast<float>(settings.clash);
  const double all_points = static_cast<double>(A.points.size() + B.points.size());
  struct Score {
    double clashes = 1.0, agreement = 0.0;
  };
  const auto score = [&](const Isometry3& H, float g) {
    const Eigen::Isometry3f Hf = H.cast<float>();
    Tally t;
    tally(B.points, Hf, in_A, g, clash, reach, t);
    tally(A.points, Hf.inverse(), in_B, g, clash, reach, t);
    const size_t counted = t.agree + t.clash;
    Score out;
    if (counted >= kMinPoints) out.clashes = static_cast<double>(t.clash) / static_cast<double>(counted);
    out.agreement = static_cast<double>(t.agree) / all_points;
    return out;
  };
  // A turn about the axis through B's centroid. That is not the object's axis (a partial view's
  // centroid lies towards its camera), so each turn is first registered from there.
  const auto turned = [&](double angle) {
    Isometry3 H = Isometry3::Identity();
    H.linear() = Eigen::AngleAxisd(angle, u).toRotationMatrix();
    H.translation() = c - H.linear() * c;
    return H;
  };
  solvers::IcpSettings icp;
  icp.metric = solvers::IcpMetric::kPointToPlane;
  icp.loss = solvers::RobustLoss::kTukey;
  icp.max_iterations = 10;
  icp.planar_normal = u;  // turn about the normal, slide across it
  icp.damping = 1e-3;     // a body of revolution leaves its own turn free
  icp.min_correspondences = static_cast<int>(kMinPoints) / 2;
  icp.max_normal_angle_deg = 45.0;  // not across a thin wall
  const auto registered = [&](const Sample& source, const Isometry3& H, const std::vector<double>& distances) {
    const solvers::IcpResult r = solvers::alignIcpMultiScale(source.points, icp_target, H, distances, icp, &source.normals);
    const bool usable = r.status == solvers::IcpStatus::kOk || r.status == solvers::IcpStatus::kNotConverged;
    return usable && r.T_target_source.matrix().allFinite() ? r.T_target_source : H;
  };

  // Coarse: every turn, registered on a fifth of B's points from reach down to twice the gate,
  // its clashes counted with twice the gate.
  const int n = static_cast<int>(std::floor(360.0 / settings.step_deg + 1e-9));
  const double step = settings.step_deg * M_PI / 180.0;
  std::vector<Isometry3> coarse_pose(static_cast<size_t>(n));
  std::vector<double> coarse(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    coarse_pose[static_cast<size_t>(k)] = registered(B_coarse, turned(k * step), {settings.reach, 0.5 * settings.reach, 2.0 * settings.gate});
    coarse[static_cast<size_t>(k)] = score(coarse_pose[static_cast<size_t>(k)], coarse_gate).clashes;
  }
  result.hypotheses = n;
  // The link as it is (turn 0), and the best coarse turns that are not its neighbours or each other's.
  std::vector<int> picked{0};
  std::vector<int> order;
  for (int k = 1; k < n; ++k) order.push_back(k);
  std::stable_sort(order.begin(), order.end(), [&](int i, int j) { return coarse[static_cast<size_t>(i)] < coarse[static_cast<size_t>(j)]; });
  for (const int k : order) {
    if (static_cast<int>(picked.size()) > settings.candidates) break;
    const bool apart = std::all_of(picked.begin(), picked.end(), [&](int j) {
      const int d = std::abs(k - j) % n;
      return std::min(d, n - d) > 1;
    });
    if (apart) picked.push_back(k);
  }
  // Fine: the picked ones on all of B's points, their clashes counted with the gate. A turn that
  // clashes less only by overlapping less (a flat box's top turned beside the other's) is no correction.
  std::vector<Isometry3> fine_pose(picked.size());
  std::vector<Score> fine(picked.size());
  for (size_t i = 0; i < picked.size(); ++i) {
    fine_pose[i] = registered(B, coarse_pose[static_cast<size_t>(picked[i])], {0.5 * settings.reach, 2.0 * settings.gate, settings.gate});
    fine[i] = score(fine_pose[i], gate);
  }
  result.clashes_before = result.clashes_after = fine[0].clashes;
  result.agreement_before = result.agreement_after = fine[0].agreement;
  size_t best = 0;
  for (size_t i = 1; i < picked.size(); ++i) {
    const bool corrects = fine[i].clashes <= settings.max_ratio * fine[0].clashes && fine[i].clashes <= fine[0].clashes - settings.min_drop &&
                          fine[i].agreement >= settings.min_agreement_ratio * fine[0].agreement &&
                          std::abs(turnAbout(fine_pose[i], u)) >= 0.5 * step;
    if (corrects && (best == 0 || fine[i].clashes < fine[best].clashes)) best = i;
  }
  if (best > 0) {
    result.corrected = true;
    result.T_correction = fine_pose[best];
    result.turn_deg = turnAbout(fine_pose[best], u) * 180.0 / M_PI;
    result.clashes_after = fine[best].clashes;
    result.agreement_after = fine[best].agreement;
  }
  return result;
}

}  // namespace tactex::perception
