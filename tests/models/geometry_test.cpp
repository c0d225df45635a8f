// Poses, camera conventions and procedural meshes against closed-form ground truth.

#include <tactex/models/camera.hpp>
#include <tactex/models/mesh.hpp>
#include <tactex/models/point_cloud.hpp>
#include <tactex/models/pose.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace tactex {
namespace {

TEST(Pose, VectorIsXyzThenQuaternionXyzw) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = Vec3(1, 2, 3);
  const PoseVector v = toPoseVector(T);
  EXPECT_DOUBLE_EQ(v[0], 1);
  EXPECT_DOUBLE_EQ(v[2], 3);
  EXPECT_NEAR(v[3], 0.0, 1e-12);
  EXPECT_NEAR(v[5], std::sin(M_PI / 4), 1e-12);  // qz
  EXPECT_NEAR(v[6], std::cos(M_PI / 4), 1e-12);  // qw last
  EXPECT_TRUE(fromPoseVector(v).isApprox(T, 1e-12));
  // Hamilton, column vectors: rotating x by +90 deg about z gives y.
  EXPECT_TRUE((fromPoseVector(v).linear() * Vec3::UnitX()).isApprox(Vec3::UnitY(), 1e-12));
}

TEST(Pose, RejectsNonUnitQuaternionAndBadMatrices) {
  EXPECT_THROW(fromPoseVector({0, 0, 0, 0, 0, 0, 2}), std::invalid_argument);
  EXPECT_THROW(fromPoseVector({0, 0, NAN, 0, 0, 0, 1}), std::invalid_argument);
  std::array<double, 16> m = toRowMajor(Isometry3::Identity());
  EXPECT_TRUE(fromRowMajor(m).isApprox(Isometry3::Identity()));
  m[0] = 2.0;
  EXPECT_THROW(fromRowMajor(m), std::invalid_argument);
}

TEST(Pose, RowMajorRoundTrip) {
  Isometry3 T = fromPose2({0.1, -0.2, 0.7}, 0.3);
  const auto m = toRowMajor(T);
  EXPECT_DOUBLE_EQ(m[3], 0.1);   // translation is the last column, row-major
  EXPECT_DOUBLE_EQ(m[11], 0.3);
  EXPECT_TRUE(fromRowMajor(m).isApprox(T, 1e-12));
}

TEST(Camera, LookAtIsOpticalFrameWithWorldUpAsImageUp) {
  PinholeCamera camera;
  camera.T_world_camera = lookAt(Vec3(0.0, -0.9, 0.9), Vec3::Zero());
  const Isometry3 T_camera_world = camera.T_world_camera.inverse();
  // The target projects to the principal point.
  const Vec2 c = camera.project(T_camera_world * Vec3::Zero());
  EXPECT_NEAR(c.x(), camera.K.cx, 1e-9);
  EXPECT_NEAR(c.y(), camera.K.cy, 1e-9);
  // World +x is image right; world +z (up) is image up (smaller v).
  EXPECT_GT(camera.project(T_camera_world * Vec3(0.1, 0, 0)).x(), camera.K.cx + 10);
  EXPECT_LT(camera.project(T_camera_world * Vec3(0, 0, 0.1)).y(), camera.K.cy - 10);
  EXPECT_THROW(lookAt(Vec3(0, 0, 1), Vec3::Zero()), std::invalid_argument);
}

TEST(Camera, BackProjectInvertsProject) {
  PinholeCamera camera;
  const Vec3 p = camera.backProject(100.25, 400.5, 1.7);
  EXPECT_DOUBLE_EQ(p.z(), 1.7);  // depth is z-depth, not ray length
  const Vec2 uv = camera.project(p);
  EXPECT_NEAR(uv.x(), 100.25, 1e-9);
  EXPECT_NEAR(uv.y(), 400.5, 1e-9);
}

TEST(PointCloud, WorldCloudMapsThroughTWorldCamera) {
  PinholeCamera camera;
  camera.K.width = 4;
  camera.K.height = 3;
  camera.K.cx = 1.5;
  camera.K.cy = 1.0;
  camera.T_world_camera = fromPose2({1.0, 2.0, 0.0}, 3.0);
  RgbdFrame frame;
  frame.depth = Image<float>(4, 3, 2.0f);
  frame.status = Image<DepthStatus>(4, 3, DepthStatus::kValid);
  frame.status(0, 0) = DepthStatus::kShadow;
  const OrganizedCloud world = toWorldCloud(frame, camera);
  EXPECT_EQ(world.finiteCount(), 11u);
  EXPECT_FALSE(world.at(0, 0).allFinite());
  const Vec3 expected = camera.T_world_camera * camera.backProject(2, 1, 2.0);
  EXPECT_TRUE(world.at(2, 1).cast<double>().isApprox(expected, 1e-6));
}

TEST(Mesh, BoxIsClosedWithExactVolumeAndCentroid) {
  const TriangleMesh box = makeBox({0.2, 0.1, 0.05});
  EXPECT_EQ(box.validate(), "");
  EXPECT_TRUE(isClosedManifold(box));
  EXPECT_NEAR(signedVolume(box), 0.2 * 0.1 * 0.05, 1e-9);
  EXPECT_NEAR(surfaceArea(box), 2 * (0.02 + 0.01 + 0.005), 1e-8);
  EXPECT_LT(centroid(box).norm(), 1e-7);
  EXPECT_TRUE(bounds(box).extent().isApprox(Eigen::Vector3d(0.2, 0.1, 0.05), 1e-6));
}

TEST(Mesh, CylinderVolumeApproachesPiR2H) {
  const TriangleMesh c = makeCylinder(0.033, 0.12, 96);
  EXPECT_TRUE(isClosedManifold(c));
  EXPECT_NEAR(signedVolume(c), M_PI * 0.033 * 0.033 * 0.12, 0.002 * M_PI * 0.033 * 0.033 * 0.12);
}

TEST(Mesh, SuperquadricEllipsoidAndBoxLimits) {
  // e = (1, 1) is an ellipsoid: V = 4/3 pi a b c.
  const TriangleMesh ellipsoid = makeSuperquadric({0.05, 0.03, 0.02}, {1.0, 1.0}, 64, 96);
  EXPECT_TRUE(isClosedManifold(ellipsoid));
  EXPECT_NEAR(signedVolume(ellipsoid), 4.0 / 3.0 * M_PI * 0.05 * 0.03 * 0.02, 0.01 * 4.0 / 3.0 * M_PI * 3e-5);
  // Small exponents approach the box 2a x 2b x 2c.
  const TriangleMesh boxy = makeSuperquadric({0.05, 0.03, 0.02}, {0.1, 0.1}, 64, 96);
  EXPECT_GT(signedVolume(boxy), 0.8 * 8 * 0.05 * 0.03 * 0.02);
  EXPECT_LE(signedVolume(boxy), 8 * 0.05 * 0.03 * 0.02 * (1 + 1e-6));
}

TEST(Mesh, MugIsOpenCupWithHandleAndConvexPieces) {
  const double r = 0.04, h = 0.1, wall = 0.005;
  const MugGeometry mug = makeMug(r, h, wall, true);
  EXPECT_EQ(mug.mesh.validate(), "");
  // Cup volume: outer cylinder minus the inner cavity (polygonal, 32 segments), plus the handle.
  const double polygon = 0.5 * 32 * std::sin(2 * M_PI / 32);  // area of a unit-radius 32-gon / r^2
  const double cup = polygon * (r * r * h - (r - wall) * (r - wall) * (h - wall));
  EXPECT_GT(signedVolume(mug.mesh), cup);
  EXPECT_LT(signedVolume(mug.mesh), cup * 1.6);
  // Handle sticks out on +x; bottom at -h/2.
  const Aabb box = bounds(mug.mesh);
  EXPECT_GT(box.max.x(), r + 0.02);
  EXPECT_NEAR(box.min.z(), -h / 2, 1e-6);
  // 1 bottom + 32 wall segments + 12 handle segments, each closed with positive volume.
  ASSERT_EQ(mug.convex_pieces.size(), 1u + 32u + 12u);
  double pieces = 0.0;
  for (const TriangleMesh& piece : mug.convex_pieces) {
    EXPECT_GT(signedVolume(piece), 0.0);
    pieces += signedVolume(piece);
  }
  // The cup's pieces tile it exactly; the handle pieces approximate the tube.
  EXPECT_NEAR(pieces, signedVolume(mug.mesh), 0.15 * signedVolume(mug.mesh));
  const MugGeometry plain = makeMug(r, h, wall, false);
  EXPECT_TRUE(isClosedManifold(plain.mesh));
  EXPECT_NEAR(signedVolume(plain.mesh), cup, 1e-9);
}

TEST(Mesh, TransformAndAppend) {
  TriangleMesh a = makeBox({1, 1, 1});
  const TriangleMesh b = transformed(a, fromPose2({2, 0, 0}, 0));
  append(a, b);
  EXPECT_EQ(a.triangles.size(), 24u);
  EXPECT_NEAR(bounds(a).max.x(), 2.5, 1e-6);
  EXPECT_NEAR(signedVolume(a), 2.0, 1e-6);
}

}  // namespace
}  // namespace tactex

#include <tactex/models/pose_error.hpp>

namespace tactex {
namespace {

TEST(PoseError, MeasuredAtTheCentroidNotTheMeshOrigin) {
  // The same physical error, with the mesh origin 1 m away from the centroid: a 0.1 rad yaw error
  // about the centroid moves the centroid by nothing.
  const Vec3 c(1.0, 0.0, 0.0);
  Isometry3 truth = Isometry3::Identity();
  Isometry3 rotate_about_centroid = Isometry3::Identity();
  rotate_about_centroid.translate(c).rotate(Eigen::AngleAxisd(0.1, Vec3::UnitZ())).translate(-c);
  const PoseError e = poseError(rotate_about_centroid * truth, truth, c);
  EXPECT_NEAR(e.translation, 0.0, 1e-12);
  EXPECT_NEAR(e.rotation, 0.1, 1e-12);
  const PoseError shifted = poseError(fromPose2({0.03, 0.04, 0.0}, 0.0), truth, c);
  EXPECT_NEAR(shifted.translation, 0.05, 1e-12);
}

TEST(PoseError, SymmetricObjectsIgnoreRotationAboutTheirAxis) {
  const Isometry3 truth = fromPose2({0.1, 0.2, 0.3}, 0.05);
  Isometry3 spun = truth;
  spun.rotate(Eigen::AngleAxisd(1.2, Vec3::UnitZ()));
  EXPECT_NEAR(poseError(spun, truth, Vec3::Zero(), true).rotation, 0.0, 1e-7);
  EXPECT_NEAR(poseError(spun, truth, Vec3::Zero(), false).rotation, 1.2, 1e-12);
  Isometry3 tilted = truth;
  tilted.rotate(Eigen::AngleAxisd(0.2, Vec3::UnitX()));
  tilted.rotate(Eigen::AngleAxisd(0.9, Vec3::UnitZ()));
  EXPECT_NEAR(poseError(tilted, truth, Vec3::Zero(), true).rotation, 0.2, 1e-9);
}

}  // namespace
}  // namespace tactex

namespace tactex {
namespace {

TEST(Mesh, MassPropertiesOfABoxAndAnOffsetCylinder) {
  const double m = 0.35;
  const MassProperties box = massProperties(makeBox({0.21, 0.15, 0.04}), m);
  EXPECT_LT(box.center.norm(), 1e-9);
  EXPECT_NEAR(box.inertia(0, 0), m / 12 * (0.15 * 0.15 + 0.04 * 0.04), 1e-9);
  EXPECT_NEAR(box.inertia(2, 2), m / 12 * (0.21 * 0.21 + 0.15 * 0.15), 1e-9);
  EXPECT_NEAR(box.inertia(0, 1), 0.0, 1e-12);
  // A cylinder whose mesh origin is off its centre: inertia is about the centre of mass.
  const TriangleMesh cyl = transformed(makeCylinder(0.033, 0.12, 128), fromPose2({0.5, 0.0, 0.0}, 0.2));
  const MassProperties c = massProperties(cyl, m);
  EXPECT_TRUE(c.center.isApprox(Eigen::Vector3d(0.5, 0.0, 0.2), 1e-6));
  EXPECT_NEAR(c.inertia(2, 2), m * 0.033 * 0.033 / 2, 1e-3 * m * 0.033 * 0.033);
  EXPECT_NEAR(c.inertia(0, 0), m * (3 * 0.033 * 0.033 + 0.12 * 0.12) / 12, 1e-3 * m * 0.0015);
}

}  // namespace
}  // namespace tactex

#include <tactex/models/error.hpp>

namespace tactex {
namespace {

TEST(PointCloud, IntrinsicsOfAnOrganizedCloudAndItsFrame) {
  PinholeCamera camera;
  camera.K = Intrinsics{64, 48, 50.0, 52.0, 31.0, 24.5};
  RgbdFrame frame;
  frame.depth = Image<float>(64, 48, 0.0f);
  frame.status = Image<DepthStatus>(64, 48, DepthStatus::kValid);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) frame.depth(u, v) = 1.0f + 0.01f * static_cast<float>(u % 7);
  frame.status(3, 3) = DepthStatus::kShadow;
  const OrganizedCloud cloud = toCameraCloud(frame, camera);
  const Intrinsics K = intrinsicsOf(cloud, "synthetic");
  EXPECT_NEAR(K.fx, 50.0, 1e-3);
  EXPECT_NEAR(K.fy, 52.0, 1e-3);
  EXPECT_NEAR(K.cx, 31.0, 1e-3);
  EXPECT_NEAR(K.cy, 24.5, 1e-3);
  const RgbdFrame back = frameOf(cloud);
  EXPECT_EQ(back.validCount(), 64u * 48u - 1u);
  EXPECT_NEAR(back.depth(10, 10), frame.depth(10, 10), 1e-6);
  OrganizedCloud line = cloud;
  line.width = 64 * 48;
  line.height = 1;
  EXPECT_THROW(intrinsicsOf(line, "line"), InputError);
  OrganizedCloud scrambled = cloud;
  std::swap(scrambled.points[100], scrambled.points[2000]);
  for (size_t i = 0; i < 400; ++i) std::swap(scrambled.points[i], scrambled.points[scrambled.points.size() - 1 - i]);
  EXPECT_THROW(intrinsicsOf(scrambled, "scrambled"), InputError);
}

}  // namespace
}  // namespace tactex
