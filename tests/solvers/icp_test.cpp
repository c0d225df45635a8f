// ICP on synthetic shapes moved by known rigid motions: every metric x target x loss recovers the
// motion; robust losses reject outliers; statuses for too few points, degenerate geometry, divergence
// and iteration limits; settings validation; the coarse-to-fine schedule.

#include <tactex/models/mesh.hpp>
#include <tactex/solvers/icp.hpp>
#include <tactex/solvers/normals.hpp>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace tactex::solvers {
namespace {

constexpr double kPi = 3.14159265358979323846;
const float kNan = std::numeric_limits<float>::quiet_NaN();

double deg(double rad) { return rad * 180.0 / kPi; }

struct Cloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
};

/// `n` points sampled uniformly (by area) on the mesh surface, with the exact face normals.
Cloud sampleSurface(const TriangleMesh& mesh, size_t n, std::mt19937& rng) {
  std::vector<double> cumulative;
  double total = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    total += 0.5 * static_cast<double>((b - a).cross(c - a).norm());
    cumulative.push_back(total);
  }
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Cloud cloud;
  for (size_t i = 0; i < n; ++i) {
    const double pick = u(rng) * total;
    size_t k = 0;
    while (k + 1 < cumulative.size() && cumulative[k] < pick) ++k;
    const auto& t = mesh.triangles[k];
    const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    float s = static_cast<float>(u(rng)), r = static_cast<float>(u(rng));
    if (s + r > 1.0f) {
      s = 1.0f - s;
      r = 1.0f - r;
    }
    cloud.points.push_back(a + s * (b - a) + r * (c - a));
    cloud.normals.push_back((b - a).cross(c - a).normalized());
  }
  return cloud;
}

Cloud transformed(const Cloud& c, const Isometry3& T) {
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  Cloud out;
  for (const auto& p : c.points) out.points.push_back(R * p + t);
  for (const auto& n : c.normals) out.normals.push_back(R * n);
  return out;
}

Isometry3 motion(double angle_deg, const Eigen::Vector3d& axis, const Eigen::Vector3d& translation) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(angle_deg * kPi / 180.0, axis.normalized()).toRotationMatrix();
  T.translation() = translation;
  return T;
}

Eigen::Vector3d centroid(const std::vector<Eigen::Vector3f>& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  size_t n = 0;
  for (const auto& p : points)
    if (p.allFinite()) {
      sum += p.cast<double>();
      ++n;
    }
  return sum / static_cast<double>(n);
}

struct PoseError {
  double rotation_deg;
  double translation_m;  // at the source centroid
};

PoseError poseError(const Isometry3& T_est, const Isometry3& T_true, const std::vector<Eigen::Vector3f>& source) {
  const Eigen::Vector3d c = centroid(source);
  return {deg(rotationAngle(T_est.linear(), T_true.linear())), (T_est * c - T_true * c).norm()};
}

// An asymmetric box, 12 x 8 x 5 cm, every face seen: all six motions are observable.
const TriangleMesh& box() {
  static const TriangleMesh mesh = makeBox(Eigen::Vector3d(0.12, 0.08, 0.05));
  return mesh;
}

// The box seen by a 160 x 120 camera 0.5 m away, three faces visible: an organized camera-frame
// target like a depth image (ray-cast, exact), with face normals.
struct Rendered {
  Intrinsics K{160, 120, 300.0, 300.0, 79.5, 59.5};
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  Rendered(const TriangleMesh& mesh, const Isometry3& T_camera_object) {
    const TriangleMesh m = tactex::transformed(mesh, T_camera_object);
    const Eigen::Vector3f nan = Eigen::Vector3f::Constant(kNan);
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        const Eigen::Vector3f d(static_cast<float>((u - K.cx) / K.fx), static_cast<float>((v - K.cy) / K.fy), 1.0f);
        float best = std::numeric_limits<float>::infinity();
        Eigen::Vector3f normal = nan;
        for (const auto& t : m.triangles) {  // Moller-Trumbore
          const Eigen::Vector3f a = m.vertices[t[0]], e1 = m.vertices[t[1]] - a, e2 = m.vertices[t[2]] - a;
          const Eigen::Vector3f pv = d.cross(e2);
          const float det = e1.dot(pv);
          if (std::abs(det) < 1e-12f) continue;
          const Eigen::Vector3f tv = -a;
          const float bu = tv.dot(pv) / det;
          const Eigen::Vector3f qv = tv.cross(e1);
          const float bv = d.dot(qv) / det;
          const float z = e2.dot(qv) / det;
          if (bu < 0.0f || bv < 0.0f || bu + bv > 1.0f || z <= 0.0f || z >= best) continue;
          best = z;
          normal = e1.cross(e2).normalized();
        }
        points.push_back(std::isfinite(best) ? Eigen::Vector3f(best * d) : nan);
        normals.push_back(normal);
      }
  }
  std::vector<Eigen::Vector3f> finitePoints() const {
    std::vector<Eigen::Vector3f> out;
    for (const auto& p : points)
      if (p.allFinite()) out.push_back(p);
    return out;
  }
  std::vector<Eigen::Vector3f> finiteNormals() const {
    std::vector<Eigen::Vector3f> out;
    for (size_t i = 0; i < points.size(); ++i)
      if (points[i].allFinite()) out.push_back(normals[i]);
    return out;
  }
};

const Isometry3& T_camera_box() {
  static const Isometry3 T = [] {
    Isometry3 t = Isometry3::Identity();
    t.linear() = (Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()))
                     .toRotationMatrix();
    t.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
    return t;
  }();
  return T;
}

// ---- the sweep: metric x target x loss, noise-free ----

enum class TargetKind { kNearestNeighbor, kProjective };

using SweepParam = std::tuple<IcpMetric, TargetKind, RobustLoss>;

class IcpSweep : public ::testing::TestWithParam<SweepParam> {};

TEST_P(IcpSweep, RecoversAKnownMotion) {
  const auto [metric, kind, loss] = GetParam();
  IcpSettings settings;
  settings.metric = metric;
  settings.loss = loss;
  settings.max_iterations = 200;  // point-to-point converges linearly
  // The target; the source is (a subset of) it moved by T_true^-1, so T_true maps it back exactly.
  std::vector<Eigen::Vector3f> source;
  std::vector<Eigen::Vector3f> source_normals;  // projective point-to-plane only
  Isometry3 T_true;
  IcpResult result;
  if (kind == TargetKind::kNearestNeighbor) {
    std::mt19937 rng(1);
    const Cloud target = sampleSurface(box(), 6000, rng);
    T_true = motion(12.0, {1.0, 2.0, 3.0}, {0.02, -0.01, 0.015});
    Cloud every_third;
    for (size_t i = 0; i < target.points.size(); i += 3) every_third.points.push_back(target.points[i]);
    source = transformed(every_third, T_true.inverse()).points;
    settings.max_correspondence_distance = 0.05;
    const NearestNeighborTarget search(target.points, target.normals, 0.05f);
    result = alignIcp(source, search, Isometry3::Identity(), settings);
  } else {
    const Rendered target(box(), T_camera_box());
    if (metric == IcpMetric::kPointToPlane) {
      // Two depth images of the box, before (source) and after (target) the motion: their samples
      // differ (each its own pixel grid on the surface), as for a pushed object seen by a static
      // camera (motions here turn about the box's centre). The faces are planes, so point-to-plane
      // has its minimum at the motion but for pairs across the box's edges, which the normal gate
      // drops (without it: 0.012 deg).
      T_true = T_camera_box() * motion(2.0, {0.3, -1.0, 0.2}, {0.004, -0.003, 0.005}) * T_camera_box().inverse();
      const Rendered before(box(), T_true.inverse() * T_camera_box());
      source = before.finitePoints();
      source_normals = before.finiteNormals();
      settings.max_normal_angle_deg = 30.0;
    } else {
      // Point-to-point between two different pixel grids is biased by the sampling (the pairs are
      // up to half a grid step apart, ~1 mm here: 0.6 deg with the motion above), and a source made
      // of the target's own samples moved by a few pixels locks onto the lattice shifted by whole
      // pixels (a true local minimum of this metric on gridded data). So here: the target's own
      // samples moved by less than half a pixel (1.7 mm at 0.5 m), exact at the motion.
      T_true = T_camera_box() * motion(0.2, {0.3, -1.0, 0.2}, {0.0004, -0.0003, 0.0003}) * T_camera_box().inverse();
      source = transformed(Cloud{target.finitePoints(), {}}, T_true.inverse()).points;
    }
    settings.max_correspondence_distance = 0.02;
    const ProjectiveTarget search(target.K, target.points, target.normals, {}, 2);
    result = alignIcp(source, search, Isometry3::Identity(), settings,
                      source_normals.empty() ? nullptr : &source_normals);
  }
  const PoseError e = poseError(result.T_target_source, T_true, source);
  ASSERT_EQ(result.status, IcpStatus::kOk) << toString(result.status) << " after " << result.iterations;
  EXPECT_LT(e.rotation_deg, 0.01);
  EXPECT_LT(e.translation_m, 1e-4);
  // Every source point pairs, but for the projective case's view changes and gated edge points.
  EXPECT_GT(result.fitness, kind == TargetKind::kNearestNeighbor ? 0.999999 : 0.97);
  // Exact pairs at the solution, but for the projective point-to-plane case's pairs across edges.
  EXPECT_LT(result.inlier_rmse, kind == TargetKind::kNearestNeighbor ? 1e-6 : 1e-4);
  EXPECT_GE(result.iterations, 2);
  EXPECT_GT(result.seconds, 0.0);
  // The information is symmetric positive definite (every direction observed on the box).
  EXPECT_TRUE(result.information.isApprox(result.information.transpose(), 1e-12));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(result.information);
  EXPECT_GT(eig.eigenvalues()[0], 0.0);
}

std::string sweepName(const ::testing::TestParamInfo<SweepParam>& info) {
  const auto [metric, kind, loss] = info.param;
  static const char* const kLoss[] = {"None", "Huber", "Tukey", "Cauchy"};
  return std::string(metric == IcpMetric::kPointToPoint ? "PointToPoint" : "PointToPlane") +
         (kind == TargetKind::kNearestNeighbor ? "NN" : "Projective") + kLoss[static_cast<int>(loss)];
}

INSTANTIATE_TEST_SUITE_P(MetricTargetLoss, IcpSweep,
                         ::testing::Combine(::testing::Values(IcpMetric::kPointToPoint, IcpMetric::kPointToPlane),
                                            ::testing::Values(TargetKind::kNearestNeighbor, TargetKind::kProjective),
                                            ::testing::Values(RobustLoss::kNone, RobustLoss::kHuber,
                                                              RobustLoss::kTukey, RobustLoss::kCauchy)),
                         sweepName);

// ---- fixtures for the remaining tests: the sampled box, NN target ----

struct BoxCase {
  Cloud target;
  Cloud source;  // every 3rd target point (and normal) moved by T_true^-1
  Isometry3 T_true;
  BoxCase(double angle_deg, const Eigen::Vector3d& translation, unsigned seed = 2) {
    std::mt19937 rng(seed);
    target = sampleSurface(box(), 6000, rng);
    T_true = motion(angle_deg, {-1.0, 0.5, 2.0}, translation);
    Cloud every_third;
    for (size_t i = 0; i < target.points.size(); i += 3) {
      every_third.points.push_back(target.points[i]);
      every_third.normals.push_back(target.normals[i]);
    }
    source = transformed(every_third, T_true.inverse());
  }
};

TEST(Icp, TukeyRejectsOutliersThatBiasPlainLeastSquares) {
  BoxCase c(8.0, {0.01, 0.015, -0.01});
  // 20% outliers (relative to the source), uniform in the box's bounds grown by 3 cm.
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> ux(-0.09f, 0.09f), uy(-0.07f, 0.07f), uz(-0.055f, 0.055f);
  const size_t inliers = c.source.points.size();
  const Isometry3 T_source_target = c.T_true.inverse();
  std::vector<Eigen::Vector3f> source = c.source.points;
  for (size_t i = 0; i < inliers / 5; ++i)
    source.push_back((T_source_target * Eigen::Vector3d(ux(rng), uy(rng), uz(rng))).cast<float>());
  const NearestNeighborTarget search(c.target.points, c.target.normals, 0.05f);
  for (const IcpMetric metric : {IcpMetric::kPointToPlane, IcpMetric::kPointToPoint}) {
    SCOPED_TRACE(metric == IcpMetric::kPointToPlane ? "point-to-plane" : "point-to-point");
    IcpSettings settings;
    settings.metric = metric;
    settings.max_iterations = 100;
    const std::vector<double> schedule = {0.05, 0.01};
    settings.loss = RobustLoss::kTukey;
    const IcpResult tukey = alignIcpMultiScale(source, search, Isometry3::Identity(), schedule, settings);
    settings.loss = RobustLoss::kNone;
    const IcpResult plain = alignIcpMultiScale(source, search, Isometry3::Identity(), schedule, settings);
    const PoseError et = poseError(tukey.T_target_source, c.T_true, c.source.points);
    const PoseError ep = poseError(plain.T_target_source, c.T_true, c.source.points);
    EXPECT_EQ(tukey.status, IcpStatus::kOk);
    EXPECT_LT(et.rotation_deg, 0.05);
    EXPECT_LT(et.translation_m, 2e-4);
    // Plain least squares is pulled by the outliers within the gate: clearly worse.
    EXPECT_GT(ep.rotation_deg + 1e3 * ep.translation_m, 3.0 * (et.rotation_deg + 1e3 * et.translation_m));
    EXPECT_LT(tukey.fitness, 0.9);  // the outliers mostly find no partner within 1 cm
    std::cout << "  tukey " << et.rotation_deg << " deg " << 1e3 * et.translation_m << " mm; none "
              << ep.rotation_deg << " deg " << 1e3 * ep.translation_m << " mm\n";
  }
}

TEST(Icp, TooFewPoints) {
  BoxCase c(5.0, {0.01, 0.0, 0.0});
  const NearestNeighborTarget search(c.target.points, c.target.normals, 0.05f);
  const Isometry3 T_initial = motion(1.0, {0.0, 0.0, 1.0}, {0.001, 0.0, 0.0});
  // Fewer source points than min_correspondences.
  const std::vector<Eigen::Vector3f> ten(c.source.points.begin(), c.source.points.begin() + 10);
  IcpResult r = alignIcp(ten, search, T_initial);
  EXPECT_EQ(r.status, IcpStatus::kTooFewPoints);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_TRUE(r.T_target_source.isApprox(T_initial));
  // Empty source.
  r = alignIcp({}, search, T_initial);
  EXPECT_EQ(r.status, IcpStatus::kTooFewPoints);
  EXPECT_TRUE(r.T_target_source.isApprox(T_initial));
  EXPECT_EQ(r.correspondences, 0u);
  // All NaN.
  r = alignIcp(std::vector<Eigen::Vector3f>(100, Eigen::Vector3f::Constant(kNan)), search, T_initial);
  EXPECT_EQ(r.status, IcpStatus::kTooFewPoints);
  // Enough points but none within the gate: a source 1 m away.
  const Cloud far = transformed(c.source, motion(0.0, {0.0, 0.0, 1.0}, {1.0, 0.0, 0.0}));
  r = alignIcp(far.points, search, Isometry3::Identity());
  EXPECT_EQ(r.status, IcpStatus::kTooFewPoints);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.fitness, 0.0);
  EXPECT_TRUE(r.T_target_source.isApprox(Isometry3::Identity()));
}

TEST(Icp, NonFinitePointsAreSkipped) {
  BoxCase c(6.0, {0.01, -0.005, 0.0});
  const NearestNeighborTarget search(c.target.points, c.target.normals, 0.05f);
  std::vector<Eigen::Vector3f> with_nan;
  for (size_t i = 0; i < c.source.points.size(); ++i) {
    with_nan.push_back(c.source.points[i]);
    if (i % 10 == 0) with_nan.push_back(Eigen::Vector3f(kNan, 0.0f, 0.0f));
    if (i % 17 == 0) with_nan.push_back(Eigen::Vector3f(0.0f, std::numeric_limits<float>::infinity(), 0.0f));
  }
  const IcpResult clean = alignIcp(c.source.points, search, Isometry3::Identity());
  const IcpResult dirty = alignIcp(with_nan, search, Isometry3::Identity());
  ASSERT_EQ(clean.status, IcpStatus::kOk);
  EXPECT_EQ(dirty.status, IcpStatus::kOk);
  EXPECT_EQ(dirty.iterations, clean.iterations);
  EXPECT_EQ(dirty.correspondences, clean.correspondences);
  EXPECT_DOUBLE_EQ(dirty.fitness, clean.fitness);  // over the finite points
  EXPECT_TRUE(dirty.T_target_source.isApprox(clean.T_target_source, 1e-12));
  EXPECT_TRUE(dirty.T_target_source.matrix().allFinite());
}

TEST(Icp, PlaneIsDegenerateForPointToPlane) {
  // A 20 x 20 cm plane z = 0 with normals +z: rotation about z and sliding in x, y are unobservable.
  std::vector<Eigen::Vector3f> plane, normals;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 50; ++j) {
      plane.emplace_back(0.004f * static_cast<float>(i) - 0.1f, 0.004f * static_cast<float>(j) - 0.1f, 0.0f);
      normals.emplace_back(0.0f, 0.0f, 1.0f);
    }
  const NearestNeighborTarget search(plane, normals, 0.05f);
  std::vector<Eigen::Vector3f> source;
  for (const auto& p : plane) source.push_back(p + Eigen::Vector3f(0.001f, 0.0005f, 0.003f));
  const IcpResult r = alignIcp(source, search, Isometry3::Identity());
  // What the code does: the rank test on the normal equations refuses the step.
  EXPECT_EQ(r.status, IcpStatus::kDiverged);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_TRUE(r.T_target_source.isApprox(Isometry3::Identity()));
  EXPECT_EQ(r.correspondences, source.size());
  // And the information says why: three (near) zero eigenvalues, rotation about z and x, y sliding.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(r.information);
  const auto& ev = eig.eigenvalues();
  EXPECT_LT(ev[2], 1e-9 * ev[5]);
  EXPECT_GT(ev[3], 1e-3 * ev[5]);
  // z translation, tilts: well observed (the eigenvectors of the zero eigenvalues have no z part).
  for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(eig.eigenvectors()(5, k)), 1e-6);
}

TEST(Icp, SphereIsDegenerateForPointToPlane) {
  // Rotations about the centre slide a sphere along itself.
  std::mt19937 rng(4);
  std::normal_distribution<float> g(0.0f, 1.0f);
  const Eigen::Vector3f centre(0.05f, 0.02f, 0.6f);
  std::vector<Eigen::Vector3f> points, normals;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3f n = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
    points.push_back(centre + 0.08f * n);
    normals.push_back(n);
  }
  const NearestNeighborTarget search(points, normals, 0.05f);
  std::vector<Eigen::Vector3f> source;
  for (const auto& p : points) source.push_back(p + Eigen::Vector3f(0.002f, 0.0f, 0.0f));
  const IcpResult r = alignIcp(source, search, Isometry3::Identity());
  EXPECT_EQ(r.status, IcpStatus::kDiverged);
}

TEST(Icp, SettingsValidate) {
  EXPECT_EQ(IcpSettings{}.validate(), "");
  auto bad = [](auto change) {
    IcpSettings s;
    change(s);
    return s.validate();
  };
  EXPECT_NE(bad([](IcpSettings& s) { s.max_correspondence_distance = 0.0; }), "");
  EXPECT_NE(bad([](IcpSettings& s) { s.max_correspondence_distance = -0.01; }), "");
  EXPECT_NE(bad([](IcpSettings& s) { s.max_correspondence_distance = std::nan(""); }), "");
  EXPECT_NE(bad([](IcpSettings& s) { s.loss_scale = -1.0; }), "");
  EXPECT_NE(bad([](IcpSettings& s) { s.loss_scale = std::numeric_limits<double>::infinity(); }), "");
  EXPECT_NE(bad([](IcpSettings& s) { s.max_iterations = 0; }), "");
  EXPECT_NE(bad([](IcpSettings& s) { s.translation_tolerance = -1e-6; }), "");
  EXPECT_NE(bad([](IcpSettings& s) { s.rotation_tolerance = std::nan(""); }), "");
  EXPECT_NE(bad([](IcpSettings& s) { s.min_correspondences = 2; }), "");
  EXPECT_NE(bad([](IcpSettings& s) { s.max_normal_angle_deg = -1.0; }), "");
  EXPECT_NE(bad([](IcpSettings& s) { s.max_normal_angle_deg = 181.0; }), "");
  EXPECT_NE(bad([](IcpSettings& s) { s.metric = static_cast<IcpMetric>(7); }), "");
  EXPECT_NE(bad([](IcpSettings& s) { s.loss = static_cast<RobustLoss>(7); }), "");
  EXPECT_EQ(bad([](IcpSettings& s) { s.max_normal_angle_deg = 180.0; }), "");
  EXPECT_NE(bad([](IcpSettings& s) { s.planar_normal = Eigen::Vector3d(std::nan(""), 0.0, 1.0); }), "");
  EXPECT_NE(bad([](IcpSettings& s) {
              s.planar_normal = Eigen::Vector3d::UnitZ();
              s.metric = IcpMetric::kPointToPoint;
            }),
            "");
  EXPECT_EQ(bad([](IcpSettings& s) { s.planar_normal = Eigen::Vector3d::UnitZ(); }), "");

  BoxCase c(5.0, {0.01, 0.0, 0.0});
  const NearestNeighborTarget with_normals(c.target.points, c.target.normals, 0.05f);
  const NearestNeighborTarget without_normals(c.target.points, {}, 0.05f);
  IcpSettings s;
  s.max_iterations = 0;
  EXPECT_THROW(alignIcp(c.source.points, with_normals, Isometry3::Identity(), s), std::invalid_argument);
  // Point-to-plane needs target normals; source normals must match the source.
  EXPECT_THROW(alignIcp(c.source.points, without_normals, Isometry3::Identity()), std::invalid_argument);
  const std::vector<Eigen::Vector3f> short_normals(3, Eigen::Vector3f::UnitZ());
  EXPECT_THROW(alignIcp(c.source.points, with_normals, Isometry3::Identity(), {}, &short_normals),
               std::invalid_argument);
  // A gate wider than the target was built for.
  s = IcpSettings{};
  s.max_correspondence_distance = 0.1;
  EXPECT_THROW(alignIcp(c.source.points, with_normals, Isometry3::Identity(), s), std::invalid_argument);
  EXPECT_THROW(alignIcpMultiScale(c.source.points, with_normals, Isometry3::Identity(), {}), std::invalid_argument);
  // Point-to-point runs without target normals.
  s = IcpSettings{};
  s.metric = IcpMetric::kPointToPoint;
  s.max_correspondence_distance = 0.05;
  s.max_iterations = 100;
  EXPECT_EQ(alignIcp(c.source.points, without_normals, Isometry3::Identity(), s).status, IcpStatus::kOk);
  EXPECT_STREQ(toString(IcpStatus::kDiverged), "diverged");
}

// Planar motion (IcpSettings::planar_normal): a turn about the support normal and a slide across it
// is recovered, for a normal along an axis and a slanted one; a motion with a tilt gives the best
// planar motion: the result never turns the normal nor moves along it.
TEST(Icp, PlanarStepsRecoverASlideAndTurnAndNeverLeaveThePlane) {
  for (const Eigen::Vector3d& normal : {Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d(0.3, -0.2, 1.0).normalized()}) {
    SCOPED_TRACE(::testing::Message() << "normal " << normal.transpose());
    std::mt19937 rng(5);
    const Cloud target = sampleSurface(box(), 6000, rng);
    const NearestNeighborTarget search(target.points, target.normals, 0.05f);
    // Turn 12 deg about the normal through (0.01, 0.02, 0), then slide 2 cm across the normal.
    const Eigen::Vector3d slide = Eigen::Vector3d(0.02, -0.015, 0.01) - Eigen::Vector3d(0.02, -0.015, 0.01).dot(normal) * normal;
    const Eigen::Vector3d pivot(0.01, 0.02, 0.0);
    Isometry3 T_true = Isometry3::Identity();
    T_true.linear() = Eigen::AngleAxisd(12.0 * kPi / 180.0, normal).toRotationMatrix();
    T_true.translation() = pivot - T_true.linear() * pivot + slide;
    Cloud every_third;
    for (size_t i = 0; i < target.points.size(); i += 3) {
      every_third.points.push_back(target.points[i]);
      every_third.normals.push_back(target.normals[i]);
    }
    const Cloud source = transformed(every_third, T_true.inverse());
    IcpSettings settings;
    settings.planar_normal = 2.5 * normal;  // any length
    settings.max_iterations = 100;
    const IcpResult r = alignIcpMultiScale(source.points, search, Isometry3::Identity(), {0.05, 0.01}, settings);
    EXPECT_EQ(r.status, IcpStatus::kOk);
    const PoseError e = poseError(r.T_target_source, T_true, source.points);
    EXPECT_LT(e.rotation_deg, 0.01);
    EXPECT_LT(e.translation_m, 1e-5);

    // The true motion also tilts 4 deg about an axis across the normal and lifts 3 mm along it.
    const Eigen::Vector3d across = normal.unitOrthogonal();
    Isometry3 T_tilted = T_true;
    T_tilted.linear() = Eigen::AngleAxisd(4.0 * kPi / 180.0, across).toRotationMatrix() * T_true.linear();
    T_tilted.translation() += 0.003 * normal;
    const Cloud lifted = transformed(every_third, T_tilted.inverse());
    const IcpResult planar = alignIcpMultiScale(lifted.points, search, Isometry3::Identity(), {0.05, 0.01}, settings);
    EXPECT_NEAR((planar.T_target_source.linear() * normal - normal).norm(), 0.0, 1e-9);
    EXPECT_NEAR(planar.T_target_source.translation().dot(normal), 0.0, 1e-9);
    // Free, the same start finds the tilt.
    settings.planar_normal.setZero();
    const IcpResult free = alignIcpMultiScale(lifted.points, search, Isometry3::Identity(), {0.05, 0.01}, settings);
    EXPECT_LT(poseError(free.T_target_source, T_tilted, lifted.points).rotation_deg, 0.01);
  }
}

// A plane seen with its own normal as the planar normal: every planar direction slides.
TEST(Icp, PlanarOnAPlaneIsDegenerate) {
  std::vector<Eigen::Vector3f> plane, normals;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      plane.emplace_back(0.004f * static_cast<float>(i) - 0.08f, 0.004f * static_cast<float>(j) - 0.08f, 0.0f);
      normals.emplace_back(0.0f, 0.0f, 1.0f);
    }
  const NearestNeighborTarget search(plane, normals, 0.05f);
  std::vector<Eigen::Vector3f> source;
  for (const auto& p : plane) source.push_back(p + Eigen::Vector3f(0.001f, 0.0005f, 0.0f));
  IcpSettings settings;
  settings.planar_normal = Eigen::Vector3d::UnitZ();
  const IcpResult r = alignIcp(source, search, Isometry3::Identity(), settings);
  EXPECT_EQ(r.status, IcpStatus::kDiverged);
  EXPECT_EQ(r.iterations, 0);
  // Damped, it takes no step along the sliding directions instead.
  settings.damping = 1e-6;
  const IcpResult damped = alignIcp(source, search, Isometry3::Identity(), settings);
  EXPECT_NE(damped.status, IcpStatus::kDiverged);
  EXPECT_LT(damped.T_target_source.translation().norm(), 1e-6);
}

TEST(Icp, MultiScaleChainsStagesAndReachesWhatOneFineStageCannot) {
  BoxCase c(20.0, {0.035, -0.02, 0.015});
  const NearestNeighborTarget search(c.target.points, c.target.normals, 0.1f);
  IcpSettings settings;
  settings.max_iterations = 50;
  const std::vector<double> schedule = {0.1, 0.03, 0.005};
  const IcpResult multi = alignIcpMultiScale(c.source.points, search, Isometry3::Identity(), schedule, settings);
  ASSERT_EQ(multi.status, IcpStatus::kOk);
  const PoseError e = poseError(multi.T_target_source, c.T_true, c.source.points);
  EXPECT_LT(e.rotation_deg, 0.01);
  EXPECT_LT(e.translation_m, 1e-4);
  // The same as running the stages by hand, each from where the last ended.
  Isometry3 T = Isometry3::Identity();
  int iterations = 0;
  IcpResult stage;
  for (const double d : schedule) {
    IcpSettings s = settings;
    s.max_correspondence_distance = d;
    stage = alignIcp(c.source.points, search, T, s);
    T = stage.T_target_source;
    iterations += stage.iterations;
  }
  EXPECT_EQ(multi.iterations, iterations);
  EXPECT_TRUE(multi.T_target_source.isApprox(T, 1e-15));
  EXPECT_EQ(multi.correspondences, stage.correspondences);
  EXPECT_DOUBLE_EQ(multi.inlier_rmse, stage.inlier_rmse);
  // The fine gate alone, from the same start: most points have no partner within 5 mm and it does
  // not reach the motion.
  settings.max_correspondence_distance = 0.005;
  const IcpResult fine = alignIcp(c.source.points, search, Isometry3::Identity(), settings);
  const PoseError ef = poseError(fine.T_target_source, c.T_true, c.source.points);
  EXPECT_TRUE(fine.status != IcpStatus::kOk || ef.rotation_deg > 1.0 || ef.translation_m > 1e-3)
      << toString(fine.status) << " " << ef.rotation_deg << " deg " << ef.translation_m << " m";
  // A stage ending kTooFewPoints stops the schedule.
  const Cloud far = transformed(c.source, motion(0.0, {0.0, 0.0, 1.0}, {1.0, 0.0, 0.0}));
  const IcpResult stopped = alignIcpMultiScale(far.points, search, Isometry3::Identity(), schedule, settings);
  EXPECT_EQ(stopped.status, IcpStatus::kTooFewPoints);
  EXPECT_EQ(stopped.iterations, 0);
}

TEST(Icp, OneIterationOnALargeMotionIsNotConverged) {
  BoxCase c(15.0, {0.03, 0.0, -0.01});
  const NearestNeighborTarget search(c.target.points, c.target.normals, 0.05f);
  IcpSettings settings;
  settings.max_correspondence_distance = 0.05;
  settings.max_iterations = 1;
  const IcpResult r = alignIcp(c.source.points, search, Isometry3::Identity(), settings);
  EXPECT_EQ(r.status, IcpStatus::kNotConverged);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_FALSE(r.T_target_source.isApprox(Isometry3::Identity()));  // it moved
  // With room to iterate it gets there.
  settings.max_iterations = 50;
  const IcpResult full = alignIcp(c.source.points, search, Isometry3::Identity(), settings);
  EXPECT_EQ(full.status, IcpStatus::kOk);
  EXPECT_LT(poseError(full.T_target_source, c.T_true, c.source.points).rotation_deg, 0.01);
}

TEST(Icp, RelativeCostToleranceStopsOnceTheResidualSettlesAndDampingStillConverges) {
  BoxCase c(15.0, {0.03, 0.0, -0.01});
  const NearestNeighborTarget search(c.target.points, c.target.normals, 0.05f);
  IcpSettings settings;
  settings.max_correspondence_distance = 0.05;
  settings.max_iterations = 50;
  settings.translation_tolerance = settings.rotation_tolerance = 1e-9;  // the update test alone runs long
  const IcpResult strict = alignIcp(c.source.points, search, Isometry3::Identity(), settings);
  settings.relative_cost_tolerance = 0.05;
  const IcpResult settled = alignIcp(c.source.points, search, Isometry3::Identity(), settings);
  EXPECT_EQ(settled.status, IcpStatus::kOk);
  EXPECT_LT(settled.iterations, strict.iterations);
  EXPECT_GE(settled.iterations, 2);  // it needs two costs to compare
  EXPECT_LT(poseError(settled.T_target_source, c.T_true, c.source.points).rotation_deg, 0.5);
  // Damped steps are shorter but reach the same motion.
  settings.relative_cost_tolerance = 0.0;
  settings.translation_tolerance = settings.rotation_tolerance = 1e-7;
  settings.damping = 1e-4;
  const IcpResult damped = alignIcp(c.source.points, search, Isometry3::Identity(), settings);
  EXPECT_EQ(damped.status, IcpStatus::kOk);
  EXPECT_LT(poseError(damped.T_target_source, c.T_true, c.source.points).rotation_deg, 0.01);
  settings.relative_cost_tolerance = 1.0;
  EXPECT_NE(settings.validate(), "");
  settings.relative_cost_tolerance = 0.0;
  settings.damping = -1.0;
  EXPECT_NE(settings.validate(), "");
}

TEST(Icp, DeterministicAndInformationOfPointToPoint) {
  BoxCase c(7.0, {0.0, 0.01, 0.01});
  const NearestNeighborTarget search(c.target.points, c.target.normals, 0.05f);
  IcpSettings settings;
  settings.metric = IcpMetric::kPointToPoint;
  settings.loss = RobustLoss::kNone;
  settings.max_correspondence_distance = 0.05;
  settings.max_iterations = 200;
  settings.translation_tolerance = settings.rotation_tolerance = 1e-7;
  const IcpResult a = alignIcp(c.source.points, search, Isometry3::Identity(), settings);
  const IcpResult b = alignIcp(c.source.points, search, Isometry3::Identity(), settings);
  ASSERT_EQ(a.status, IcpStatus::kOk);
  EXPECT_EQ(a.T_target_source.matrix(), b.T_target_source.matrix());
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.information, b.information);
  // Unweighted point-to-point: the translation block of J^T J is N I, and the coupling block
  // [sum p']x, with p' the aligned source (= its target points).
  const auto n = static_cast<double>(a.correspondences);
  const Eigen::Matrix3d translation_block = a.information.bottomRightCorner<3, 3>();
  EXPECT_TRUE(translation_block.isApprox(n * Eigen::Matrix3d::Identity(), 1e-12));
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : c.source.points) sum += a.T_target_source * p.cast<double>();
  const Eigen::Matrix3d coupling = a.information.topRightCorner<3, 3>();
  EXPECT_NEAR(coupling(2, 1), sum.x(), 1e-6 * n);
  EXPECT_NEAR(coupling(0, 2), sum.y(), 1e-6 * n);
  EXPECT_NEAR(coupling(1, 0), sum.z(), 1e-6 * n);
}

TEST(Icp, NormalAngleGate) {
  BoxCase c(6.0, {0.01, 0.0, 0.005});
  const NearestNeighborTarget search(c.target.points, c.target.normals, 0.05f);
  IcpSettings settings;
  settings.max_correspondence_distance = 0.05;
  settings.max_normal_angle_deg = 30.0;
  const IcpResult gated = alignIcp(c.source.points, search, Isometry3::Identity(), settings, &c.source.normals);
  EXPECT_EQ(gated.status, IcpStatus::kOk);
  EXPECT_LT(poseError(gated.T_target_source, c.T_true, c.source.points).rotation_deg, 0.01);
  EXPECT_EQ(gated.correspondences, c.source.points.size());
  // Flipped source normals disagree with every target normal: nothing passes the gate.
  std::vector<Eigen::Vector3f> flipped;
  for (const auto& n : c.source.normals) flipped.push_back(-n);
  const IcpResult none = alignIcp(c.source.points, search, Isometry3::Identity(), settings, &flipped);
  EXPECT_EQ(none.status, IcpStatus::kTooFewPoints);
  // Without the gate the flipped normals are ignored.
  settings.max_normal_angle_deg = 0.0;
  EXPECT_EQ(alignIcp(c.source.points, search, Isometry3::Identity(), settings, &flipped).status, IcpStatus::kOk);
}

TEST(Icp, PointToPlaneWithEstimatedNormals) {
  // The target's normals from estimateNormals rather than the exact face normals.
  BoxCase c(8.0, {0.01, -0.01, 0.0});
  const std::vector<Eigen::Vector3f> normals = estimateNormals(c.target.points, 0.01f, 20);
  const NearestNeighborTarget search(c.target.points, normals, 0.05f);
  IcpSettings settings;
  settings.max_correspondence_distance = 0.05;
  const IcpResult r =
      alignIcpMultiScale(c.source.points, search, Isometry3::Identity(), {0.05, 0.01}, settings);
  EXPECT_EQ(r.status, IcpStatus::kOk);
  const PoseError e = poseError(r.T_target_source, c.T_true, c.source.points);
  // Normals at the box edges are blended, but the same points pair with themselves at the solution.
  EXPECT_LT(e.rotation_deg, 0.01);
  EXPECT_LT(e.translation_m, 1e-4);
}

}  // namespace
}  // namespace tactex::solvers
