// Scene files: the default scene, the good and bad fixtures (tests/fixtures/scenes), defaults,
// mesh paths, checkScene on scenes built in code, and the footprint geometry behind it.

#include <tactex/models/error.hpp>
#include <tactex/models/footprint.hpp>
#include <tactex/models/mesh_io.hpp>
#include <tactex/models/scene_io.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <tuple>
#include <vector>

namespace fs = std::filesystem;

namespace tactex {
namespace {

using test::inputError;
using test::writeText;
using test::yamlFiles;

constexpr double kPi = 3.14159265358979323846;

/// The InputError message of loading `path`, or "" when it loads.
std::string loadError(const std::string& path) {
  try {
    loadScene(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string parseError(const std::string& yaml, const std::string& name = "inline.yaml") {
  try {
    parseScene(yaml, name, "");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

double minWorldZ(const SceneObject& object) {
  double z = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3f& v : object.mesh.vertices) z = std::min(z, (object.T_world_object * v.cast<double>()).z());
  return z;
}

Polygon2 worldFootprint(const SceneObject& object) { return footprint(object.mesh, object.T_world_object); }

Polygon2 square(double cx, double cy, double half) {
  return {{cx - half, cy - half}, {cx + half, cy - half}, {cx + half, cy + half}, {cx - half, cy + half}};
}

double signedArea(const Polygon2& p) {
  double area = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec2& a = p[i];
    const Vec2& b = p[(i + 1) % p.size()];
    area += a.x() * b.y() - a.y() * b.x();
  }
  return area / 2;
}

// ---- The default scene --------------------------------------------------------------------------

TEST(SceneDefault, LoadsFiveObjectsWithMaskValuesInFileOrder) {
  const Scene scene = test::defaultScene();
  ASSERT_EQ(scene.objects.size(), 5u);
  for (size_t i = 0; i < scene.objects.size(); ++i) EXPECT_EQ(scene.objects[i].mask_value, i + 1);
  EXPECT_EQ(checkScene(scene), "");
  EXPECT_NE(scene.source.find("tabletop.yaml"), std::string::npos);
}

TEST(SceneDefault, EveryObjectRestsOnTheTable) {
  for (const SceneObject& object : test::defaultScene().objects) {
    EXPECT_NEAR(minWorldZ(object), 0.0, 1e-6) << object.id;
    EXPECT_NEAR(object.T_world_object.translation().z(), restingHeight(object.mesh, object.rest.yaw), 1e-12);
  }
}

TEST(SceneDefault, FlagsAndShapes) {
  const Scene scene = test::defaultScene();
  int static_count = 0;
  for (const SceneObject& object : scene.objects) static_count += object.is_static ? 1 : 0;
  EXPECT_EQ(static_count, 1);

  const SceneObject* mug = scene.find("mug");
  ASSERT_NE(mug, nullptr);
  EXPECT_EQ(mug->shape.type, ShapeSpec::Type::kMug);
  EXPECT_TRUE(mug->shape.handle);
  EXPECT_GT(mug->convex_pieces.size(), 1u);

  const SceneObject* can = scene.find("can");
  ASSERT_NE(can, nullptr);
  EXPECT_EQ(can->shape.type, ShapeSpec::Type::kCylinder);
  EXPECT_TRUE(can->symmetric);
  EXPECT_EQ(scene.find("no such object"), nullptr);
}

TEST(SceneDefault, ObjectsAreInViewInReachApartAndDistinctlyColoured) {
  const Scene scene = test::defaultScene();
  const Isometry3 T_camera_world = scene.camera.T_world_camera.inverse();
  std::set<std::tuple<int, int, int>> colors;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& object = scene.objects[i];
    for (const Eigen::Vector3f& v : object.mesh.vertices) {
      const Vec3 p = T_camera_world * (object.T_world_object * v.cast<double>());
      ASSERT_GT(p.z(), scene.sensor.min_range) << object.id;
      const Vec2 uv = scene.camera.project(p);
      ASSERT_TRUE(uv.x() >= 0 && uv.y() >= 0 && uv.x() < scene.camera.K.width && uv.y() < scene.camera.K.height)
          << object.id << " leaves the image at " << uv.transpose();
    }
    const double reach = (Vec2(object.rest.x, object.rest.y) - scene.robot.base).norm();
    EXPECT_GE(reach, scene.robot.reach_min) << object.id;
    EXPECT_LE(reach, scene.robot.reach_max) << object.id;
    for (size_t j = 0; j < i; ++j)
      EXPECT_GE(polygonDistance(worldFootprint(object), worldFootprint(scene.objects[j])), 0.06)
          << object.id << " and " << scene.objects[j].id;
    colors.insert({object.color.r, object.color.g, object.color.b});
  }
  EXPECT_EQ(colors.size(), scene.objects.size());
}

TEST(SceneDefault, CameraIsTheDocumentedOne) {
  const Scene scene = test::defaultScene();
  EXPECT_TRUE(scene.camera.T_world_camera.isApprox(lookAt(Vec3(0.0, -0.9, 0.9), Vec3::Zero()), 1e-12));
  EXPECT_EQ(scene.camera.K.width, 640);
  EXPECT_EQ(scene.camera.K.height, 480);
  EXPECT_DOUBLE_EQ(scene.camera.K.fx, 570.3);
}

// ---- Fixture folders ----------------------------------------------------------------------------

TEST(SceneFixtures, EveryGoodFixtureLoads) {
  const auto files = yamlFiles("tests/fixtures/scenes/good");
  ASSERT_GE(files.size(), 3u);
  for (const fs::path file : files) {
    const std::string error = loadError(file.string());
    EXPECT_EQ(error, "") << file;
    if (!error.empty()) continue;
    const Scene scene = loadScene(file.string());
    EXPECT_FALSE(scene.objects.empty()) << file;
    for (const SceneObject& object : scene.objects) EXPECT_NEAR(minWorldZ(object), 0.0, 1e-6) << file;
  }
}

TEST(SceneFixtures, EveryBadFixtureFailsWithItsMessage) {
  const auto files = yamlFiles("tests/fixtures/scenes/bad");
  ASSERT_GE(files.size(), 30u);
  for (const fs::path file : files) {
    std::ifstream in(file);
    std::string first_line;
    std::getline(in, first_line);
    const std::string tag = "# expect: ";
    ASSERT_EQ(first_line.rfind(tag, 0), 0u) << file << " lacks a first line '" << tag << "...'";
    const std::string expected = first_line.substr(tag.size());

    const std::string message = loadError(file.string());
    ASSERT_NE(message, "") << file << " loaded";
    EXPECT_NE(message.find(expected), std::string::npos) << file.filename() << ":\n  expected: " << expected
                                                         << "\n  got:      " << message;
    EXPECT_NE(message.find(file.filename().string()), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
  }
}

TEST(SceneFixtures, WhatTheSchemaRejectsTheReaderRejectsToo) {
  const auto files = yamlFiles("tests/fixtures/scenes/schema_bad");
  ASSERT_GE(files.size(), 10u);
  for (const fs::path file : files) EXPECT_NE(loadError(file.string()), "") << file << " loaded";
}

TEST(SceneFixtures, MissingSceneFile) {
  EXPECT_EQ(loadError("/nonexistent/folder/scene.yaml"), "/nonexistent/folder/scene.yaml: file not found");
}

TEST(SceneFixtures, ParsedTextIsNamedInMessages) {
  const std::string message = parseError("objects:\n  - id: box\n    shape: {type: cube}\n", "my scene");
  EXPECT_EQ(message.rfind("my scene:3: objects[0].shape.type: unknown shape type 'cube'", 0), 0u) << message;
}

TEST(SceneFixtures, MalformedYamlNamesTheLine) {
  const std::string message = parseError("table: {size: [1.2, 0.8]}\ncamera: {width: 640\n");
  EXPECT_EQ(message.rfind("inline.yaml:", 0), 0u) << message;
  EXPECT_NE(message.find("malformed YAML"), std::string::npos) << message;
}

// ---- Defaults -----------------------------------------------------------------------------------

TEST(SceneDefaults, OmittedSectionsAndKeysTakeTheStructDefaults) {
  const Scene scene = loadScene(test::sourcePath("tests/fixtures/scenes/good/minimal.yaml"));
  const TableSpec table;
  EXPECT_EQ(scene.table.size, table.size);
  EXPECT_EQ(scene.table.thickness, table.thickness);
  EXPECT_EQ(scene.table.friction, table.friction);
  EXPECT_EQ(scene.table.color, table.color);

  const Intrinsics K;
  EXPECT_EQ(scene.camera.K.width, K.width);
  EXPECT_EQ(scene.camera.K.fx, K.fx);
  EXPECT_EQ(scene.camera.K.cy, K.cy);
  EXPECT_TRUE(scene.camera.T_world_camera.isApprox(lookAt(Vec3(0.0, -0.9, 0.9), Vec3::Zero()), 1e-12));

  const SensorSpec sensor;
  EXPECT_EQ(scene.sensor.model, sensor.model);
  EXPECT_EQ(scene.sensor.noise, sensor.noise);
  EXPECT_EQ(scene.sensor.baseline, sensor.baseline);
  EXPECT_EQ(scene.sensor.max_range, sensor.max_range);

  const RobotSpec robot;
  EXPECT_EQ(scene.robot.base, robot.base);
  EXPECT_EQ(scene.robot.reach_max, robot.reach_max);
  EXPECT_EQ(scene.robot.gripper.finger_gap, robot.gripper.finger_gap);

  ASSERT_EQ(scene.objects.size(), 1u);
  const SceneObject& box = scene.objects[0];
  const SceneObject defaults;
  EXPECT_EQ(box.mass, defaults.mass);
  EXPECT_EQ(box.friction, defaults.friction);
  EXPECT_EQ(box.color, defaults.color);
  EXPECT_FALSE(box.symmetric);
  EXPECT_FALSE(box.is_static);
  EXPECT_TRUE(box.convex_pieces.empty());
  EXPECT_TRUE(box.collision_file.empty());
  EXPECT_EQ(box.rest.yaw, 0.0);
  EXPECT_NEAR(box.T_world_object.translation().z(), 0.05, 1e-6);
}

TEST(SceneDefaults, PartialSectionsKeepTheOtherDefaults) {
  const Scene scene = parseScene("camera: {width: 320}\nrobot: {gripper: {finger_gap: 0.07}}\n", "inline", "");
  EXPECT_EQ(scene.camera.K.width, 320);
  EXPECT_EQ(scene.camera.K.height, Intrinsics{}.height);
  EXPECT_TRUE(scene.camera.T_world_camera.isApprox(lookAt(Vec3(0.0, -0.9, 0.9), Vec3::Zero()), 1e-12));
  EXPECT_EQ(scene.robot.gripper.finger_gap, 0.07);
  EXPECT_EQ(scene.robot.gripper.finger_radius, GripperSpec{}.finger_radius);
  EXPECT_TRUE(scene.objects.empty());
  EXPECT_TRUE(parseScene("{}", "inline", "").objects.empty());
  EXPECT_TRUE(parseScene("objects: []", "inline", "").objects.empty());
}

TEST(SceneDefaults, YawIsReadInDegrees) {
  const Scene scene = parseScene(
      "objects:\n  - id: box\n    shape: {type: box, size: [0.2, 0.1, 0.05]}\n    pose: {x: 0.1, y: -0.1, yaw_deg: 90}\n",
      "inline", "");
  const SceneObject& box = scene.objects.at(0);
  EXPECT_NEAR(box.rest.yaw, kPi / 2, 1e-12);
  EXPECT_TRUE(box.T_world_object.isApprox(fromPose2(Pose2{0.1, -0.1, kPi / 2}, 0.025), 1e-9));
}

// ---- Mesh paths ---------------------------------------------------------------------------------

TEST(SceneMeshPaths, RelativePathsResolveAgainstTheSceneFolder) {
  const Scene scene = loadScene(test::sourcePath("tests/fixtures/scenes/good/mesh_object.yaml"));
  const SceneObject& cube = scene.objects.at(0);
  EXPECT_TRUE(fs::path(cube.shape.file).is_absolute()) << cube.shape.file;
  EXPECT_TRUE(fs::equivalent(cube.shape.file, test::sourcePath("tests/fixtures/scenes/good/cube_mm.obj")));
  EXPECT_TRUE(
      fs::equivalent(cube.collision_file, test::sourcePath("tests/fixtures/scenes/good/cube_mm_pieces.obj")));
  EXPECT_EQ(cube.convex_pieces.size(), 2u);
  EXPECT_NEAR(bounds(cube.mesh).extent().x(), 0.06, 1e-6);  // 60 mm at scale 0.001
  EXPECT_NEAR(bounds(cube.convex_pieces[0]).extent().z(), 0.06, 1e-6);
}

TEST(SceneMeshPaths, SubfoldersAndAbsolutePaths) {
  const std::string dir = test::scratchFolder("scene");
  fs::create_directories(fs::path(dir) / "meshes");
  writeObj(makeBox(Vec3(0.05, 0.04, 0.03)), (fs::path(dir) / "meshes" / "box.obj").string());
  const std::string absolute = test::sourcePath("tests/fixtures/scenes/good/cube_mm.obj");
  const std::string yaml = "objects:\n"
                           "  - id: relative\n"
                           "    shape: {type: mesh, file: meshes/box.obj}\n"
                           "    pose: {x: -0.2, y: 0.0}\n"
                           "  - id: absolute\n"
                           "    shape: {type: mesh, file: '" + absolute + "', scale: 0.001}\n"
                           "    pose: {x: 0.2, y: 0.0}\n";
  const std::string scene_file = (fs::path(dir) / "scene.yaml").string();
  std::ofstream(scene_file) << yaml;

  const Scene scene = loadScene(scene_file);
  EXPECT_TRUE(fs::equivalent(scene.objects.at(0).shape.file, fs::path(dir) / "meshes" / "box.obj"));
  EXPECT_TRUE(fs::equivalent(scene.objects.at(1).shape.file, absolute));
  EXPECT_NEAR(bounds(scene.objects.at(0).mesh).extent().z(), 0.03, 1e-6);

  // parseScene resolves against base_dir, whatever the working folder.
  const Scene parsed = parseScene(yaml, "inline", dir);
  EXPECT_TRUE(fs::equivalent(parsed.objects.at(0).shape.file, fs::path(dir) / "meshes" / "box.obj"));
}

// ---- checkScene on scenes built in code ---------------------------------------------------------

SceneObject boxObject(const std::string& id, const Vec3& size, double x, double y, double yaw = 0.0) {
  SceneObject box;
  box.id = id;
  box.shape.size = size;
  box.mesh = makeBox(size);
  box.rest = Pose2{x, y, yaw};
  box.T_world_object = fromPose2(box.rest, restingHeight(box.mesh, yaw));
  return box;
}

TEST(SceneCheck, SingleBoxIsFine) { EXPECT_EQ(checkScene(test::singleBoxScene(Vec3(0.1, 0.1, 0.1))), ""); }

TEST(SceneCheck, DetectsOffTable) {
  // The default table is 1.2 m x 0.8 m: x in [-0.6, 0.6], y in [-0.4, 0.4].
  EXPECT_EQ(checkScene(test::singleBoxScene(Vec3(0.1, 0.1, 0.1), 0.55, 0.0)), "");  // flush with the edge
  const std::string problem = checkScene(test::singleBoxScene(Vec3(0.1, 0.1, 0.1), 0.58, 0.0));
  EXPECT_EQ(problem.rfind("objects[0] 'box': off the table", 0), 0u) << problem;
  EXPECT_NE(checkScene(test::singleBoxScene(Vec3(0.1, 0.1, 0.1), 0.0, -0.37)), "");
  EXPECT_NE(checkScene(test::singleBoxScene(Vec3(2.0, 0.1, 0.1))), "");
}

TEST(SceneCheck, DetectsOverlapButAllowsTouching) {
  Scene scene = test::singleBoxScene(Vec3(0.1, 0.1, 0.1));
  scene.objects.push_back(boxObject("touching", Vec3(0.1, 0.1, 0.1), 0.1, 0.0));
  EXPECT_EQ(checkScene(scene), "");

  scene.objects.push_back(boxObject("overlapping", Vec3(0.1, 0.1, 0.1), 0.0, 0.09));
  const std::string problem = checkScene(scene);
  EXPECT_EQ(problem.rfind("objects[2] 'overlapping': overlaps objects[0] 'box'", 0), 0u) << problem;

  // A diamond near a square's corner: bounding boxes overlap, the footprints do not.
  Scene diamond = test::singleBoxScene(Vec3(0.1, 0.1, 0.1));
  diamond.objects.push_back(boxObject("diamond", Vec3(0.1, 0.1, 0.1), 0.11, 0.11, kPi / 4));
  EXPECT_EQ(checkScene(diamond), "");
}

TEST(SceneCheck, DetectsDuplicateIdsAndDegenerateMeshes) {
  Scene scene = test::singleBoxScene(Vec3(0.1, 0.1, 0.1));
  scene.objects.push_back(boxObject("box", Vec3(0.1, 0.1, 0.1), 0.3, 0.0));
  EXPECT_EQ(checkScene(scene), "objects[1] 'box': duplicate id");

  Scene flat = test::singleBoxScene(Vec3(0.1, 0.1, 0.1));
  flat.objects[0].mesh = makeBox(Vec3(0.1, 0.1, 0.1));
  for (Eigen::Vector3f& v : flat.objects[0].mesh.vertices) v.z() = 0.0f;
  EXPECT_EQ(checkScene(flat), "objects[0] 'box': degenerate shape: zero extent along z");

  Scene empty = test::singleBoxScene(Vec3(0.1, 0.1, 0.1));
  empty.objects[0].mesh = TriangleMesh{};
  EXPECT_NE(checkScene(empty).find("objects[0] 'box': mesh: "), std::string::npos);
}

TEST(SceneCheck, RestingHeightAndHelpers) {
  const TriangleMesh box = makeBox(Vec3(0.2, 0.1, 0.06));
  EXPECT_NEAR(restingHeight(box, 0.0), 0.03, 1e-7);
  EXPECT_NEAR(restingHeight(box, 1.3), 0.03, 1e-7);
  EXPECT_STREQ(toString(ShapeSpec::Type::kSuperquadric), "superquadric");
  EXPECT_STREQ(toString(ShapeSpec::Type::kMesh), "mesh");
  const Scene scene = test::singleBoxScene(Vec3(0.1, 0.1, 0.1));
  EXPECT_TRUE(objectCentroid(scene.objects[0]).isZero(1e-6));
}

// ---- Footprints ---------------------------------------------------------------------------------

TEST(SceneFootprint, HullOfASquaresPoints) {
  std::vector<Vec2> points = square(0.0, 0.0, 0.5);
  points.push_back({0.0, 0.0});    // inside
  points.push_back({0.5, 0.0});    // on an edge: collinear, dropped
  points.push_back({0.5, 0.5});    // repeated corner
  points.push_back({-0.2, 0.3});   // inside
  const Polygon2 hull = convexHull(points);
  ASSERT_EQ(hull.size(), 4u);
  EXPECT_NEAR(signedArea(hull), 1.0, 1e-12);  // counter-clockwise
  for (const Vec2& corner : square(0.0, 0.0, 0.5))
    EXPECT_NE(std::find(hull.begin(), hull.end(), corner), hull.end()) << corner.transpose();
}

TEST(SceneFootprint, DegenerateHulls) {
  EXPECT_EQ(convexHull({{1, 1}, {1, 1}}).size(), 1u);
  EXPECT_EQ(convexHull({{0, 0}, {1, 1}, {2, 2}, {0.5, 0.5}}).size(), 2u);
  EXPECT_TRUE(convexHull({}).empty());
}

TEST(SceneFootprint, FootprintOfARotatedBox) {
  const Polygon2 fp = footprint(makeBox(Vec3(0.2, 0.2, 0.1)), fromPose2(Pose2{1.0, 2.0, kPi / 4}, 0.05));
  ASSERT_EQ(fp.size(), 4u);
  Eigen::AlignedBox2d box;
  for (const Vec2& p : fp) box.extend(p);
  EXPECT_NEAR(box.max().x(), 1.0 + 0.1 * std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(box.min().y(), 2.0 - 0.1 * std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(signedArea(fp), 0.04, 1e-6);
}

TEST(SceneFootprint, IntersectingSeparatedAndTouchingPolygons) {
  const Polygon2 a = square(0.0, 0.0, 0.5);
  EXPECT_TRUE(convexPolygonsIntersect(a, square(0.5, 0.5, 0.5)));    // overlapping corners
  EXPECT_TRUE(convexPolygonsIntersect(a, square(0.0, 0.0, 0.1)));    // contained
  EXPECT_FALSE(convexPolygonsIntersect(a, square(2.0, 0.0, 0.5)));   // separated
  EXPECT_FALSE(convexPolygonsIntersect(a, square(1.0, 0.0, 0.5)));   // sharing an edge
  EXPECT_FALSE(convexPolygonsIntersect(a, square(1.0, 1.0, 0.5)));   // sharing a corner
  EXPECT_TRUE(convexPolygonsIntersect(a, square(0.999, 0.0, 0.5), 0.0));
  EXPECT_FALSE(convexPolygonsIntersect(a, square(0.99995, 0.0, 0.5)));  // within the 1e-4 tolerance

  // Separated only along a diagonal: bounding boxes overlap, a separating-axis test must not.
  const Polygon2 diamond = {{1.25, 0.95}, {1.55, 1.25}, {1.25, 1.55}, {0.95, 1.25}};
  EXPECT_FALSE(convexPolygonsIntersect(square(0.5, 0.5, 0.5), diamond));  // square [0,1]^2
  EXPECT_GT(polygonDistance(square(0.5, 0.5, 0.5), diamond), 0.0);

  // Collinear segments apart along their own direction (zero-area shapes can only touch).
  EXPECT_FALSE(convexPolygonsIntersect({{0, 0}, {1, 0}}, {{2, 0}, {3, 0}}, -1e-9));
  EXPECT_TRUE(convexPolygonsIntersect({{0, 0}, {1, 0}}, {{0.5, 0}, {3, 0}}, -1e-9));
  EXPECT_NEAR(polygonDistance({{0, 0}, {1, 0}}, {{2, 0}, {3, 0}}), 1.0, 1e-12);
}

TEST(SceneFootprint, DistanceAndRectangles) {
  const Polygon2 a = square(0.0, 0.0, 0.5);
  EXPECT_NEAR(polygonDistance(a, square(2.0, 0.0, 0.5)), 1.0, 1e-12);
  EXPECT_NEAR(polygonDistance(a, square(2.0, 2.0, 0.5)), std::sqrt(2.0), 1e-12);
  EXPECT_EQ(polygonDistance(a, square(0.2, 0.0, 0.5)), 0.0);

  const Vec2 lo(-0.6, -0.4), hi(0.6, 0.4);
  EXPECT_TRUE(pointInRectangle({0.6, 0.4}, lo, hi));
  EXPECT_TRUE(pointInRectangle({0.60005, 0.0}, lo, hi));
  EXPECT_FALSE(pointInRectangle({0.61, 0.0}, lo, hi));
  EXPECT_FALSE(pointInRectangle({0.0, -0.41}, lo, hi));
  EXPECT_TRUE(polygonInRectangle(square(0.0, 0.0, 0.4), lo, hi));
  EXPECT_FALSE(polygonInRectangle(square(0.0, 0.0, 0.5), lo, hi));
}

}  // namespace
}  // namespace tactex
