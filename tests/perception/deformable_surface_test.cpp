// Deformable surfaces (rock paper Sec. 4, Eq. 7-16): the icosphere tessellation; a surface started
// small at the centre grows onto a fully seen sphere, closes below a half-seen one, recovers an
// ellipsoid's main axis; a sphere and a box from sparse features and points; the feature spring fades out by t0 and speeds up the growth; on a rendered
// rock (flat sand, the sensor's capture) it fits the rock's exposed part.

#include <tactex/perception/deformable_surface.hpp>
#include <tactex/sim/range_sensor.hpp>
#include <tactex_test/terrain.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <utility>

namespace tactex {
namespace {

using perception::DeformableSurfaceResult;
using perception::DeformableSurfaceSettings;
using perception::DeformableSurfaceStatus;

/// About `count` points spread evenly on the unit sphere (Fibonacci lattice).
std::vector<Eigen::Vector3d> fibonacciSphere(int count) {
  std::vector<Eigen::Vector3d> p;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / count;
    const double rho = std::sqrt(1.0 - z * z);
    p.emplace_back(rho * std::cos(golden * i), rho * std::sin(golden * i), z);
  }
  return p;
}

/// Points about 2 mm apart on a sphere of `radius` about `c`, those with z - c.z > min_dz only.
std::vector<Eigen::Vector3d> spherePoints(const Eigen::Vector3d& c, double radius, double min_dz = -1.0) {
  std::vector<Eigen::Vector3d> out;
  const int count = static_cast<int>(4.0 * M_PI * radius * radius / (0.002 * 0.002));
  for (const Eigen::Vector3d& u : fibonacciSphere(count))
    if (radius * u.z() > min_dz) out.push_back(c + radius * u);
  return out;
}

double meanSphereError(const TriangleMesh& m, const Eigen::Vector3d& c, double radius, double min_dz = -1.0) {
  double sum = 0.0;
  int count = 0;
  for (const Eigen::Vector3f& v : m.vertices) {
    const Eigen::Vector3d p = v.cast<double>();
    if (p.z() - c.z() <= min_dz) continue;
    sum += std::abs((p - c).norm() - radius);
    ++count;
  }
  return count ? sum / count : 1e9;
}

const Eigen::Vector3d kCenter(0.01, -0.02, 0.03);

TEST(DeformableSurface, IcosphereIsAClosedOutwardUnitSphereWithoutPoles) {
  for (int n = 0; n <= 4; ++n) {
    const TriangleMesh m = perception::icosphere(n);
    const size_t f = size_t{20} << (2 * n);
    EXPECT_EQ(m.vertices.size(), 10 * (f / 20) + 2) << n;
    EXPECT_EQ(m.triangles.size(), f) << n;
    EXPECT_TRUE(m.validate().empty()) << m.validate();
    EXPECT_TRUE(isClosedManifold(m)) << n;
    for (const Eigen::Vector3f& v : m.vertices) EXPECT_NEAR(v.norm(), 1.0f, 1e-6f);
    const double volume = signedVolume(m);
    EXPECT_GT(volume, 0.0) << "outward";
    EXPECT_LT(volume, 4.0 / 3.0 * M_PI);
    std::set<std::pair<int, int>> edges;
    for (const Eigen::Vector3i& t : m.triangles)
      for (int k = 0; k < 3; ++k) edges.emplace(std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3]));
    const long euler = static_cast<long>(m.vertices.size()) - static_cast<long>(edges.size()) + static_cast<long>(m.triangles.size());
    EXPECT_EQ(euler, 2) << n;
    // Every vertex has 5 or 6 neighbours (12 of 5: the icosahedron's corners): no poles.
    std::map<int, int> valence;
    for (const auto& [a, b] : edges) ++valence[a], ++valence[b];
    int fives = 0;
    for (const auto& [v, k] : valence) {
      EXPECT_TRUE(k == 5 || k == 6) << k;
      fives += k == 5;
    }
    EXPECT_EQ(fives, 12);
  }
  EXPECT_EQ(perception::icosphere(3).vertices.size(), 642u);
  EXPECT_THROW(perception::icosphere(-1), std::invalid_argument);
}

TEST(DeformableSurface, FeatureAttenuationFadesWithTimeAndDistance) {
  const DeformableSurfaceSettings s;
  EXPECT_GT(perception::featureAttenuation(0, 0, s), 0.99);
  EXPECT_LT(perception::featureAttenuation(s.t0, 0, s), 0.01);
  EXPECT_LT(perception::featureAttenuation(0, s.r0, s), 0.01);
  EXPECT_NEAR(perception::featureAttenuation(s.t0 / 2.0, 0, s), 0.5, 1e-9);
  double last = 1.0;
  for (int t = 0; t <= s.t0; t += 5) {
    const double a = perception::featureAttenuation(t, 0.01, s);
    EXPECT_LT(a, last);
    last = a;
  }
}

TEST(DeformableSurface, GrowsOntoAFullySeenSphere) {
  const double R = 0.03;
  const DeformableSurfaceResult r = perception::fitDeformableSurface(spherePoints(kCenter, R), {}, kCenter);
  EXPECT_EQ(r.status, DeformableSurfaceStatus::kOk) << r.iterations << " " << r.last_step << " " << r.last_mean_step;
  const double err = meanSphereError(r.mesh, kCenter, R);
  EXPECT_LT(err, 0.002);
  EXPECT_TRUE(isClosedManifold(r.mesh));
  EXPECT_GT(r.volume, 0.0);
  EXPECT_LT((r.center_of_mass - kCenter).norm(), 0.001);
  EXPECT_GE(r.snapshots.size(), 3u);
  EXPECT_NEAR(meanSphereError(r.snapshots.front(), kCenter, R), R - 0.01, 1e-6);  // the initial sphere
  std::printf("[ sphere   ] mean error %.2f mm, %d iterations, %.1f ms, volume %.1f cm^3 (true %.1f)\n", err * 1e3,
              r.iterations, r.seconds * 1e3, r.volume * 1e6, 4.0 / 3.0 * M_PI * R * R * R * 1e6);
}

/// Distance from p to the surface of the axis-aligned box of half extents h about c.
double boxSurfaceDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& c, const Eigen::Vector3d& h) {
  const Eigen::Vector3d q = (p - c).cwiseAbs() - h;
  const double outside = q.cwiseMax(0.0).norm();
  return outside > 0.0 ? outside : -q.maxCoeff();
}

TEST(DeformableSurface, ConvergesOntoASphereAndABoxFromSparseFeatures) {
  // Sparse data, as a range image gives of a small rock: features (three great circles of the
  // sphere; the box's twelve edges) and measured points about 1 cm apart only.
  const double R = 0.025;
  std::vector<perception::FeaturePolyline> circles;
  for (int axis = 0; axis < 3; ++axis) {
    perception::FeaturePolyline f;
    for (int k = 0; k <= 24; ++k) {
      const double t = 2.0 * M_PI * k / 24;
      Eigen::Vector3d u = Eigen::Vector3d::Zero();
      u[(axis + 1) % 3] = std::cos(t);
      u[(axis + 2) % 3] = std::sin(t);
      f.points.push_back(kCenter + R * u);
    }
    circles.push_back(f);
  }
  std::vector<Eigen::Vector3d> sparse;
  for (const Eigen::Vector3d& u : fibonacciSphere(80)) sparse.push_back(kCenter + R * u);
  const DeformableSurfaceResult sphere = perception::fitDeformableSurface(sparse, circles, kCenter);
  EXPECT_NE(sphere.status, DeformableSurfaceStatus::kNoData);
  EXPECT_TRUE(isClosedManifold(sphere.mesh));
  const double sphere_err = meanSphereError(sphere.mesh, kCenter, R);
  EXPECT_LT(sphere_err, 0.001);  // measured 0.35 mm
  EXPECT_LT((sphere.center_of_mass - kCenter).norm(), 0.001);
  EXPECT_NEAR(sphere.volume, 4.0 / 3.0 * M_PI * R * R * R, 0.15 * 4.0 / 3.0 * M_PI * R * R * R);

  const Eigen::Vector3d h(0.02, 0.015, 0.012);  // a 4 x 3 x 2.4 cm box
  std::vector<perception::FeaturePolyline> edges;
  for (int a = 0; a < 3; ++a)
    for (const double s1 : {-1.0, 1.0})
      for (const double s2 : {-1.0, 1.0}) {
        perception::FeaturePolyline f;
        for (const double s0 : {-1.0, 1.0}) {
          Eigen::Vector3d corner;
          corner[a] = s0 * h[a];
          corner[(a + 1) % 3] = s1 * h[(a + 1) % 3];
          corner[(a + 2) % 3] = s2 * h[(a + 2) % 3];
          f.points.push_back(kCenter + corner);
        }
        edges.push_back(f);
      }
  std::vector<Eigen::Vector3d> face_points;  // on a 1 cm grid over each face
  for (int a = 0; a < 3; ++a)
    for (const double side : {-1.0, 1.0})
      for (double u = -h[(a + 1) % 3]; u <= h[(a + 1) % 3] + 1e-9; u += 0.01)
        for (double v = -h[(a + 2) % 3]; v <= h[(a + 2) % 3] + 1e-9; v += 0.01) {
          Eigen::Vector3d p;
          p[a] = side * h[a];
          p[(a + 1) % 3] = u;
          p[(a + 2) % 3] = v;
          face_points.push_back(kCenter + p);
        }
  const DeformableSurfaceResult box = perception::fitDeformableSurface(face_points, edges, kCenter);
  EXPECT_NE(box.status, DeformableSurfaceStatus::kNoData);
  EXPECT_TRUE(isClosedManifold(box.mesh));
  double box_err = 0.0;
  for (const Eigen::Vector3f& v : box.mesh.vertices) box_err += std::abs(boxSurfaceDistance(v.cast<double>(), kCenter, h));
  box_err /= static_cast<double>(box.mesh.vertices.size());
  EXPECT_LT(box_err, 0.001);  // measured 0.10 mm
  EXPECT_LT((box.center_of_mass - kCenter).norm(), 0.001);
  EXPECT_NEAR(std::abs(box.main_axis.x()), 1.0, 0.05);  // the longest side
  const double box_volume = 8.0 * h.prod();
  EXPECT_NEAR(box.volume, box_volume, 0.2 * box_volume);
  std::printf("[ sparse   ] sphere from %zu points + 3 circles: %.2f mm, %d iterations; box from %zu points + 12 edges: "
              "%.2f mm, volume %.1f of %.1f cm^3, %d iterations\n",
              sparse.size(), 1e3 * sphere_err, sphere.iterations, face_points.size(), 1e3 * box_err, 1e6 * box.volume,
              1e6 * box_volume, box.iterations);
}

TEST(DeformableSurface, ClosesBelowAHalfSeenSphere) {
  const double R = 0.03;
  const DeformableSurfaceResult r = perception::fitDeformableSurface(spherePoints(kCenter, R, 0.0), {}, kCenter);
  EXPECT_EQ(r.status, DeformableSurfaceStatus::kOk) << r.iterations << " " << r.last_step << " " << r.last_mean_step;
  const double err = meanSphereError(r.mesh, kCenter, R, 0.005);
  EXPECT_LT(err, 0.002);
  EXPECT_GT(r.volume, 0.0);
  const Eigen::Vector2d dxy = (r.center_of_mass - kCenter).head<2>();
  EXPECT_LT(dxy.norm(), 0.003);
  // Closed below: the lowest vertices lie under the seen half, no higher than its rim.
  double zmin = 1e9;
  for (const Eigen::Vector3f& v : r.mesh.vertices) zmin = std::min(zmin, static_cast<double>(v.z()));
  EXPECT_LT(zmin, kCenter.z() + 0.001);
  std::printf("[ half     ] mean error above the rim %.2f mm, centre of mass off by (%.2f, %.2f, %.2f) mm, lowest %.1f mm below the "
              "centre, %d iterations, %.1f ms\n",
              err * 1e3, (r.center_of_mass - kCenter).x() * 1e3, (r.center_of_mass - kCenter).y() * 1e3,
              (r.center_of_mass - kCenter).z() * 1e3, (kCenter.z() - zmin) * 1e3, r.iterations, r.seconds * 1e3);
}

TEST(DeformableSurface, RecoversAnEllipsoidsMainAxis) {
  const Eigen::Vector3d a(0.04, 0.025, 0.02);
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                             Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  std::vector<Eigen::Vector3d> pts;
  for (const Eigen::Vector3d& u : fibonacciSphere(3000)) pts.push_back(kCenter + Rz * a.cwiseProduct(u));
  const DeformableSurfaceResult r = perception::fitDeformableSurface(pts, {}, kCenter);
  EXPECT_EQ(r.status, DeformableSurfaceStatus::kOk) << r.iterations;
  const double angle = std::acos(std::min(1.0, std::abs(r.main_axis.dot(Rz.col(0))))) * 180.0 / M_PI;
  EXPECT_LT(angle, 10.0);
  EXPECT_NEAR(r.main_axis.norm(), 1.0, 1e-9);
  EXPECT_LT((r.center_of_mass - kCenter).norm(), 0.002);
  const double volume = 4.0 / 3.0 * M_PI * a.prod();
  EXPECT_NEAR(r.volume, volume, 0.15 * volume);
  std::printf("[ ellipsoid] main axis off by %.2f deg, volume %.1f cm^3 (true %.1f), %d iterations, %.1f ms\n", angle,
              r.volume * 1e6, volume * 1e6, r.iterations, r.seconds * 1e3);
}

TEST(DeformableSurface, FeaturesPullTheSurfaceEarlyAndFadeOutByT0) {
  const double R = 0.03;
  // A feature ring: the skeleton of an outline at the sphere's equator, as one region's closed polyline.
  perception::FeaturePolyline ring;
  ring.region = 0;
  for (int k = 0; k <= 36; ++k)
    ring.points.push_back(kCenter + R * Eigen::Vector3d(std::cos(k * M_PI / 18), std::sin(k * M_PI / 18), 0.0));
  const std::vector<Eigen::Vector3d> pts = spherePoints(kCenter, R);
  DeformableSurfaceSettings s;
  const DeformableSurfaceResult with = perception::fitDeformableSurface(pts, {ring}, kCenter, s);
  const DeformableSurfaceResult without = perception::fitDeformableSurface(pts, {}, kCenter, s);
  ASSERT_GE(with.snapshots.size(), 3u);
  ASSERT_EQ(with.snapshot_iterations[1], s.t0 / 2);
  ASSERT_EQ(without.snapshot_iterations[1], s.t0 / 2);
  // Early on the spring drives the growth: at t0 / 2 the surface is closer to the sphere with it.
  const double e_with = meanSphereError(with.snapshots[1], kCenter, R);
  const double e_without = meanSphereError(without.snapshots[1], kCenter, R);
  EXPECT_LT(e_with, e_without - 0.001);
  // After t0 only smoothness and the terrain act: both end on the sphere.
  EXPECT_EQ(with.status, DeformableSurfaceStatus::kOk);
  EXPECT_LT(meanSphereError(with.mesh, kCenter, R), 0.002);
  EXPECT_NEAR(meanSphereError(with.mesh, kCenter, R), meanSphereError(without.mesh, kCenter, R), 0.0005);
  // With the S1 term of Eq. (14) (the gradient of S) the spring is weaker near the cutoff; still on the sphere.
  DeformableSurfaceSettings s1 = s;
  s1.attenuation_gradient = true;
  const DeformableSurfaceResult grad = perception::fitDeformableSurface(pts, {ring}, kCenter, s1);
  EXPECT_EQ(grad.status, DeformableSurfaceStatus::kOk);
  EXPECT_LT(meanSphereError(grad.mesh, kCenter, R), 0.002);
  std::printf("[ features ] with S1: at t0/2 %.2f mm, final %.2f mm\n", meanSphereError(grad.snapshots[1], kCenter, R) * 1e3,
              meanSphereError(grad.mesh, kCenter, R) * 1e3);
  std::printf("[ features ] at t0/2 mean error %.2f mm with the ring, %.2f mm without; final %.2f / %.2f mm\n", e_with * 1e3,
              e_without * 1e3, meanSphereError(with.mesh, kCenter, R) * 1e3, meanSphereError(without.mesh, kCenter, R) * 1e3);
}

TEST(DeformableSurface, FitsARenderedRocksExposedPart) {
  test::RockPlacement placement;
  placement.a = Eigen::Vector3d(0.025, 0.02, 0.015);
  const TerrainScene scene = test::flatTerrain({placement});
  const sim::RangeSensor sensor(scene);
  const sim::RangeCapture c = sensor.capture();
  // The rock's pixels and a 3-pixel ring of sand around them (ground truth picks them: test data only).
  std::vector<Eigen::Vector3d> pts;
  const Image<std::uint8_t> near = test::nearRock(c.image, c.rock_ids, 1, 3);
  for (int v = 0; v < c.image.height(); ++v)
    for (int u = 0; u < c.image.width(); ++u)
      if (near(u, v)) pts.push_back(c.image.point(u, v).cast<double>());
  ASSERT_GT(pts.size(), 200u);
  const Rock& rock = scene.rocks[0];
  const TriangleMesh truth = transformed(rock.mesh, rock.T_world_rock);
  const Eigen::Vector3d C = centroid(truth);  // a point inside the rock
  const DeformableSurfaceResult r = perception::fitDeformableSurface(pts, {}, C);
  EXPECT_EQ(r.status, DeformableSurfaceStatus::kOk) << r.iterations << " " << r.last_step << " " << r.last_mean_step;
  const double sand = 0.002;  // m, above the flat sand at z = 0
  const double err = perception::meanVertexDistanceToMesh(r.mesh, truth, sand);
  EXPECT_LE(err, 0.004);
  // The surface holds the seen part and a smooth lid over the unseen one: its centre of mass is within
  // a few mm of the rock's horizontally (the grasp centre of Sec. 6), its volume is most of the rock's.
  EXPECT_LT((r.center_of_mass - C).head<2>().norm(), 0.007);
  EXPECT_GT(r.volume, 0.5 * signedVolume(truth));
  EXPECT_LT(r.volume, 1.1 * signedVolume(truth));
  EXPECT_LT(r.seconds, 0.5);
  std::printf("[ rock     ] %zu points, mean distance above the sand %.2f mm, centre of mass off by (%.2f, %.2f) mm, volume %.1f "
              "cm^3 (rock %.1f), %d iterations, %.1f ms\n",
              pts.size(), err * 1e3, (r.center_of_mass - C).x() * 1e3, (r.center_of_mass - C).y() * 1e3, r.volume * 1e6,
              signedVolume(truth) * 1e6, r.iterations, r.seconds * 1e3);
}

TEST(DeformableSurface, TheUndampedSchemeOfEq16KeepsOscillating) {
  // rock paper Eq. (16) as printed (damping 0): the surface never settles; ours (damping 0.3) does.
  const double R = 0.03;
  DeformableSurfaceSettings s;
  s.damping = 0.0;
  s.max_iterations = 300;
  const DeformableSurfaceResult undamped = perception::fitDeformableSurface(spherePoints(kCenter, R), {}, kCenter, s);
  EXPECT_EQ(undamped.status, DeformableSurfaceStatus::kNotConverged);
  EXPECT_GT(undamped.last_mean_step, 10 * s.tolerance);
  std::printf("[ undamped ] after %d iterations the mean step is still %.3f mm (max %.3f mm), mean error %.2f mm\n",
              undamped.iterations, undamped.last_mean_step * 1e3, undamped.last_step * 1e3, meanSphereError(undamped.mesh, kCenter, R) * 1e3);
}

TEST(DeformableSurface, RejectsBadInputAndReportsNoData) {
  DeformableSurfaceSettings bad;
  bad.w1 = 3.0;
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_THROW(perception::fitDeformableSurface({}, {}, Eigen::Vector3d::Zero(), bad), std::invalid_argument);
  EXPECT_THROW(perception::fitDeformableSurface({}, {}, Eigen::Vector3d::Constant(NAN)), std::invalid_argument);
  const DeformableSurfaceResult r = perception::fitDeformableSurface({}, {}, kCenter);
  EXPECT_EQ(r.status, DeformableSurfaceStatus::kNoData);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_NEAR(meanSphereError(r.mesh, kCenter, 0.01), 0.0, 1e-6);
  EXPECT_TRUE(DeformableSurfaceSettings{}.validate().empty());
}

}  // namespace
}  // namespace tactex
