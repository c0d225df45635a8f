// The clam-shell grasp planner of the rock paper, Sec. 6 (see clamshell_grasp.hpp).

#include <tactex/planning/clamshell_grasp.hpp>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

namespace tactex::planning {

namespace {

constexpr double kPi = kClamshellPi;

/// A jaw in the gripper frame (double precision), closed and outward-oriented.
struct JawShape {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

/// Jaw `side` (+1: +y, -1: -y) turned open: the cap {|q| <= r, q . n >= -offset} with n the jaw's
/// closed side direction (offset 0: the half ball; offset c with r = radius + c contains the half ball
/// inflated by c), turned about the hinge (x) by side * open_angle / 2.
JawShape jawShape(const ClamshellGraspSettings& s, int side, double inflate) {
  const double r = s.jaw_radius + inflate;
  const double beta_max = kPi / 2.0 + std::asin(inflate / r);  // polar angle of the flat face's edge
  const int K = s.rings, M = s.rim_segments;
  JawShape jaw;
  // Pole along +y first; mirrored for side -1.
  jaw.vertices.emplace_back(0.0, r, 0.0);
  for (int k = 1; k <= K; ++k) {
    const double beta = beta_max * k / K;
    for (int m = 0; m < M; ++m) {
      const double psi = 2.0 * kPi * m / M;
      jaw.vertices.emplace_back(r * std::sin(beta) * std::cos(psi), r * std::cos(beta), r * std::sin(beta) * std::sin(psi));
    }
  }
  const int centre = static_cast<int>(jaw.vertices.size());
  jaw.vertices.emplace_back(0.0, r * std::cos(beta_max), 0.0);  // the flat face's centre
  const auto ring = [M](int k, int m) { return 1 + (k - 1) * M + ((m % M) + M) % M; };
  for (int m = 0; m < M; ++m) jaw.triangles.emplace_back(0, ring(1, m), ring(1, m + 1));
  for (int k = 1; k < K; ++k)
    for (int m = 0; m < M; ++m) {
      jaw.triangles.emplace_back(ring(k, m), ring(k + 1, m), ring(k + 1, m + 1));
      jaw.triangles.emplace_back(ring(k, m), ring(k + 1, m + 1), ring(k, m + 1));
    }
  for (int m = 0; m < M; ++m) jaw.triangles.emplace_back(centre, ring(K, m + 1), ring(K, m));
  Eigen::Vector3d inside(0.0, 0.5 * (r - inflate), 0.0);
  const double theta = 0.5 * s.open_angle * side;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d mirror(1.0, static_cast<double>(side), 1.0);
  for (Eigen::Vector3d& v : jaw.vertices) v = R * v.cwiseProduct(mirror);
  inside = R * inside.cwiseProduct(mirror);
  for (Eigen::Vector3i& t : jaw.triangles) {  // outward: the normal points away from an inner point
    const Eigen::Vector3d &a = jaw.vertices[static_cast<size_t>(t[0])], &b = jaw.vertices[static_cast<size_t>(t[1])],
                          &c = jaw.vertices[static_cast<size_t>(t[2])];
    if ((b - a).cross(c - a).dot((a + b + c) / 3.0 - inside) < 0.0) std::swap(t[1], t[2]);
  }
  return jaw;
}

std::shared_ptr<fcl::Convexd> toConvex(const JawShape& jaw) {
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>(jaw.vertices.begin(), jaw.vertices.end());
  auto faces = std::make_shared<std::vector<int>>();
  faces->reserve(jaw.triangles.size() * 4);
  for (const Eigen::Vector3i& t : jaw.triangles) faces->insert(faces->end(), {3, t[0], t[1], t[2]});
  return std::make_shared<fcl::Convexd>(vertices, static_cast<int>(jaw.triangles.size()), faces);
}

std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> toBvh(const TriangleMesh& mesh) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> points;
  points.reserve(mesh.vertices.size());
  for (const Eigen::Vector3f& v : mesh.vertices) points.push_back(v.cast<double>());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles)
    triangles.emplace_back(static_cast<size_t>(t[0]), static_cast<size_t>(t[1]), static_cast<size_t>(t[2]));
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(points.size()));
  model->addSubModel(points, triangles);
  model->endModel();
  return model;
}

/// Yaw of a hinge direction, modulo pi, in (-pi/2, pi/2].
double hingeYaw(double yaw) {
  double y = std::remainder(yaw, kPi);  // [-pi/2, pi/2]
  if (y <= -kPi / 2.0 + 1e-12) y += kPi;
  return y;
}

Isometry3 gripperPose(const Eigen::Vector3d& com, double yaw, double z) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(com.x(), com.y(), z);
  return T;
}

/// The gripper centre's height where the jaws (`jaws`, gripper frame) first touch the sand when
/// lowered at (com.x, com.y) with this yaw, and the touching point.
double lowerOnto(const Heightfield& sand, const Eigen::Vector3d& com, double yaw, const std::vector<JawShape>& jaws,
                 Eigen::Vector3d* contact) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  double best = -std::numeric_limits<double>::infinity();
  for (const JawShape& jaw : jaws)
    for (const Eigen::Vector3d& v : jaw.vertices) {
      const Eigen::Vector3d w = R * v;
      const double x = com.x() + w.x(), y = com.y() + w.y();
      const double z = sand.height(x, y) - w.z();
      if (z > best) {
        best = z;
        *contact = Eigen::Vector3d(x, y, sand.height(x, y));
      }
    }
  return best;
}

std::string joinIds(const std::vector<std::string>& ids) {
  std::string out;
  for (const std::string& id : ids) out += (out.empty() ? "" : ", ") + id;
  return out;
}

}  // namespace

std::string ClamshellGraspSettings::validate() const {
  if (!(std::isfinite(jaw_radius) && jaw_radius > 0.0)) return "jaw_radius must be positive";
  if (!(open_angle > 0.0 && open_angle < kPi)) return "open_angle must be in (0, pi)";
  if (!(std::isfinite(clearance) && clearance >= 0.0)) return "clearance must be >= 0";
  if (!(std::isfinite(sink) && sink >= 0.0 && sink < jaw_radius)) return "sink must be in [0, jaw_radius)";
  if (!(max_tilt >= 0.0 && max_tilt <= kPi / 2.0)) return "max_tilt must be in [0, pi/2]";
  for (const double y : yaw_candidates)
    if (!std::isfinite(y)) return "yaw_candidates must be finite";
  if (!(min_size > 0.0 && min_size <= max_size)) return "need 0 < min_size <= max_size";
  if (!(max_size <= 2.0 * jaw_radius)) return "max_size must be <= 2 jaw_radius (the closed jaws' diameter)";
  if (rim_segments < 8 || rim_segments > 1024 || rim_segments % 4 != 0) return "rim_segments must be a multiple of 4 in [8, 1024]";
  if (rings < 2 || rings > 256) return "rings must be in [2, 256]";
  return "";
}

const char* toString(GraspPlanStatus status) {
  switch (status) {
    case GraspPlanStatus::kOk: return "ok";
    case GraspPlanStatus::kTooSmall: return "too_small";
    case GraspPlanStatus::kTooLarge: return "too_large";
    case GraspPlanStatus::kBlocked: return "blocked";
  }
  return "unknown";
}

ClamshellGraspPlan planClamshellGrasp(const GraspTarget& target, const Heightfield& sand,
                                      const std::vector<Obstacle>& neighbours, const ClamshellGraspSettings& settings) {
  if (const std::string p = settings.validate(); !p.empty()) throw std::invalid_argument("ClamshellGraspSettings: " + p);
  if (!target.center_of_mass.allFinite() || !target.main_axis.allFinite() || !std::isfinite(target.size) ||
      target.size < 0.0)
    throw std::invalid_argument("planClamshellGrasp: the target is not finite (or its size is negative)");
  if (!(target.main_axis.norm() > 1e-12)) throw std::invalid_argument("planClamshellGrasp: zero main axis");
  if (sand.nx < 2 || sand.ny < 2 || !(sand.cell > 0.0) ||
      sand.z.size() != static_cast<size_t>(sand.nx) * static_cast<size_t>(sand.ny))
    throw std::invalid_argument("planClamshellGrasp: empty or inconsistent heightfield");
  for (const Obstacle& o : neighbours)
    if (const std::string p = o.mesh.validate(); !p.empty())
      throw std::invalid_argument("planClamshellGrasp: neighbour '" + o.id + "': " + p);

  ClamshellGraspPlan plan;
  const Eigen::Vector3d& com = target.center_of_mass;
  const Eigen::Vector3d a = target.main_axis.normalized();
  const double horizontal = std::hypot(a.x(), a.y());
  plan.axis_too_steep = std::atan2(std::abs(a.z()), horizontal) > settings.max_tilt;
  plan.nominal_yaw = plan.axis_too_steep ? 0.0 : hingeYaw(std::atan2(a.y(), a.x()));
  plan.yaw = plan.nominal_yaw;

  const std::vector<JawShape> jaws = {jawShape(settings, +1, 0.0), jawShape(settings, -1, 0.0)};
  const auto place = [&](double yaw) {
    plan.yaw = yaw;
    plan.lowered_to_z = lowerOnto(sand, com, yaw, jaws, &plan.sand_contact) - settings.sink;
    plan.T_world_gripper = gripperPose(com, yaw, plan.lowered_to_z);
  };
  place(plan.nominal_yaw);

  if (target.size < settings.min_size) {
    plan.status = GraspPlanStatus::kTooSmall;
    plan.reason = "object size " + std::to_string(target.size) + " m is below min_size " + std::to_string(settings.min_size) + " m";
    return plan;
  }
  if (target.size > settings.max_size) {
    plan.status = GraspPlanStatus::kTooLarge;
    plan.reason = "object size " + std::to_string(target.size) + " m is above max_size " + std::to_string(settings.max_size) + " m";
    return plan;
  }

  // The jaws as checked: inflated by the clearance.
  const double c = settings.clearance;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> jaw_objects;
  double jaw_bottom = std::numeric_limits<double>::infinity();  // lowest inflated jaw point below the centre
  for (const int side : {+1, -1}) {
    const JawShape inflated = jawShape(settings, side, c);
    for (const Eigen::Vector3d& v : inflated.vertices) jaw_bottom = std::min(jaw_bottom, v.z());
    jaw_objects.push_back(std::make_unique<fcl::CollisionObjectd>(toConvex(inflated)));
  }
  const double reach = settings.jaw_radius + c;  // horizontal reach of the inflated jaws from the centre

  // Neighbours that can meet the jaws at all (their bounds within reach of the centre's column).
  struct Candidate {
    const Obstacle* obstacle;
    double top;  // m, highest point
    std::unique_ptr<fcl::CollisionObjectd> object;
  };
  std::vector<Candidate> candidates;
  for (const Obstacle& o : neighbours) {
    const Aabb box = bounds(o.mesh);
    const double dx = std::max({box.min.x() - com.x(), com.x() - box.max.x(), 0.0});
    const double dy = std::max({box.min.y() - com.y(), com.y() - box.max.y(), 0.0});
    if (std::hypot(dx, dy) > reach) continue;
    auto object = std::make_unique<fcl::CollisionObjectd>(toBvh(o.mesh));
    object->computeAABB();
    candidates.push_back({&o, box.max.z(), std::move(object)});
  }

  const double step = std::max(c, 0.001);
  std::vector<double> tried;
  std::vector<double> yaws = {plan.nominal_yaw};
  for (const double offset : settings.yaw_candidates) yaws.push_back(hingeYaw(plan.nominal_yaw + offset));
  for (const double yaw : yaws) {
    if (std::any_of(tried.begin(), tried.end(), [&](double t) { return std::abs(hingeYaw(yaw - t)) < 1e-9; })) continue;
    tried.push_back(yaw);
    ++plan.yaws_tried;
    Eigen::Vector3d contact;
    const double z_final = lowerOnto(sand, com, yaw, jaws, &contact);  // the sweep's bottom: first contact
    std::vector<std::string> hits;
    for (const Candidate& cand : candidates) {
      bool hit = false;
      // From the final height up until the inflated jaws clear the neighbour's top.
      for (int k = 0; !hit; ++k) {
        const double z = z_final + k * step;
        if (z + jaw_bottom > cand.top + step) break;
        const fcl::Transform3d T = gripperPose(com, yaw, z);
        for (const auto& jaw : jaw_objects) {
          jaw->setTransform(T);
          jaw->computeAABB();
          fcl::CollisionRequestd request;
          fcl::CollisionResultd result;
          if (fcl::collide(jaw.get(), cand.object.get(), request, result) > 0) {
            hit = true;
            break;
          }
        }
      }
      if (hit) hits.push_back(cand.obstacle->id);
    }
    if (plan.yaws_tried == 1) plan.blocking = hits;
    for (const std::string& id : hits)
      if (std::find(plan.blocking_all.begin(), plan.blocking_all.end(), id) == plan.blocking_all.end())
        plan.blocking_all.push_back(id);
    if (hits.empty()) {
      plan.status = GraspPlanStatus::kOk;
      plan.yaw = yaw;
      plan.lowered_to_z = z_final - settings.sink;
      plan.sand_contact = contact;
      plan.T_world_gripper = gripperPose(com, yaw, plan.lowered_to_z);
      plan.reason.clear();
      return plan;
    }
  }
  plan.status = GraspPlanStatus::kBlocked;
  place(plan.nominal_yaw);
  plan.reason = "every yaw tried (" + std::to_string(plan.yaws_tried) + ") hits a neighbour: " + joinIds(plan.blocking_all);
  return plan;
}

std::vector<TriangleMesh> clamshellJawMeshes(const ClamshellGraspPlan& plan, const ClamshellGraspSettings& settings) {
  if (const std::string p = settings.validate(); !p.empty()) throw std::invalid_argument("ClamshellGraspSettings: " + p);
  std::vector<TriangleMesh> out;
  for (const int side : {+1, -1}) {
    const JawShape jaw = jawShape(settings, side, 0.0);
    TriangleMesh mesh;
    mesh.vertices.reserve(jaw.vertices.size());
    for (const Eigen::Vector3d& v : jaw.vertices) mesh.vertices.push_back((plan.T_world_gripper * v).cast<float>());
    mesh.triangles = jaw.triangles;
    out.push_back(std::move(mesh));
  }
  return out;
}

}  // namespace tactex::planning
