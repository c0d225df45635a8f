// The scene tracker over rendered states (thesis Ch. 3): a push that moved nothing, one object moved
// (a new model, tracked, its projected mask on the ground-truth mask), the same object pushed again
// (the same model, a pose chain that follows the truth), several objects, and views with no data.

#include <tactex/perception/scene_tracker.hpp>
#include <tactex_test/fixtures.hpp>

#include "rendered_world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <sstream>

namespace tactex::perception {
namespace {

double iou(const Image<std::uint8_t>& a, const Image<std::uint8_t>& b) {
  size_t both = 0, either = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    both += a.data[i] && b.data[i];
    either += a.data[i] || b.data[i];
  }
  return either ? static_cast<double>(both) / static_cast<double>(either) : 0.0;
}

/// Model motion from state `from` to `to` per its pose chain.
Isometry3 modelMotion(const ObjectModel& m, int from, int to) { return m.T_camera_obj(to) * m.T_camera_obj(from).inverse(); }

const ObjectModel* findModel(const SceneTracker& tracker, const std::string& id) {
  for (const ObjectModel& m : tracker.models())
    if (m.id() == id) return &m;
  return nullptr;
}

/// The middle of the box's face towards the robot (-y), camera frame: where a push would touch it.
Eigen::Vector3d frontFace(const World& world, size_t k, int state) {
  const SceneObject& o = world.scene().objects[k];
  const Vec3 face(0.0, -0.5 * o.shape.size.y(), 0.5 * o.shape.size.z());
  return world.camera().T_world_camera.inverse() * world.pose(state, k) * face;
}

std::string describe(const StepReport& r) {
  std::ostringstream out;
  out << toString(r.outcome) << " model '" << r.model << "'" << (r.new_model ? " (new)" : "") << ", |C-| " << r.minus
      << ", |C+| " << r.plus << ", enlarged with " << r.enlarged_with << ", tracking " << toString(r.tracking.status)
      << " (check " << toString(r.tracking.check) << ", fitness " << r.tracking.fitness << ", loop "
      << r.tracking.inverse_translation * 1e3 << " mm / " << r.tracking.inverse_rotation_deg << " deg, normal displacement " << r.tracking.inverse_displacement * 1e3 << " mm), " << r.seconds_total
      << " s";
  return out.str();
}

const Eigen::Vector3d kBox{0.10, 0.07, 0.12};

/// The 10 x 7 x 12 cm box turned by 35 deg: top and two sides in view, so its motion is well
/// conditioned for ICP (tracking_test.cpp).
Scene threeFaceBox(SensorSpec::Noise noise) {
  Scene scene = test::singleBoxScene(kBox);
  scene.objects[0].T_world_object = fromPose2({0.0, 0.0, 35.0 * kDeg}, 0.5 * kBox.z());
  scene.sensor.noise = noise;
  return scene;
}

const char* name(SensorSpec::Noise noise) { return noise == SensorSpec::Noise::kNone ? "noise-free" : "Kinect noise"; }

TEST(SceneTracker, APushThatMovedNothingMarksThePushedObjectNotMovable) {
  World world(test::singleBoxScene(kBox));
  SceneTracker tracker(world.camera());
  ASSERT_EQ(tracker.start(world.observe()).status, PlaneFitStatus::kOk);
  ASSERT_EQ(tracker.candidates().candidates.size(), 1u);
  const StepReport r = tracker.step(world.observe(), frontFace(world, 0, 0));  // the same scene, new noise
  std::cout << "[ measured ] no motion: " << describe(r) << ", raw |C-| " << r.change_sets.minus.size() << ", |C+| "
            << r.change_sets.plus.size() << "\n";
  EXPECT_EQ(r.outcome, StepOutcome::kNothingMoved) << describe(r);
  EXPECT_LT(r.change_sets.minus.size() + r.change_sets.plus.size(), 150u) << "noise alone makes no change set";
  ASSERT_EQ(tracker.models().size(), 1u);
  const ObjectModel& m = tracker.models()[0];
  EXPECT_EQ(r.model, m.id());
  EXPECT_TRUE(r.new_model);
  EXPECT_FALSE(m.movable);
  EXPECT_GT(m.size(), 500u) << "its model is the candidate as seen (no motion segmented it)";
  EXPECT_EQ(m.lastState(), 1);
  const std::string id = m.id();  // (m may dangle once the tracker adds a model)
  // Pushed again, still nothing: the same model, not a second one for the same box.
  const StepReport again = tracker.step(world.observe(), frontFace(world, 0, 0));
  EXPECT_EQ(again.outcome, StepOutcome::kNothingMoved);
  EXPECT_NE(again.model, "") << "the box was not found at the second push";
  EXPECT_EQ(tracker.models().size(), 1u) << "a second push at the same immovable box made a second model '" << again.model
                                         << "'";
  EXPECT_EQ(again.model, id);
  for (const ObjectModel& each : tracker.models()) EXPECT_EQ(each.lastState(), 2) << each.id();
}

TEST(SceneTracker, NothingMovedWithoutAPushOrAwayFromObjectsMarksNothing) {
  World world(test::singleBoxScene(kBox));
  SceneTracker tracker(world.camera());
  tracker.start(world.observe());
  const StepReport r = tracker.step(world.observe());
  EXPECT_EQ(r.outcome, StepOutcome::kNothingMoved);
  EXPECT_EQ(r.model, "");
  EXPECT_TRUE(tracker.models().empty());
  // A push on the empty table 30 cm from the box.
  const Eigen::Vector3d table = world.camera().T_world_camera.inverse() * Vec3(0.3, -0.15, 0.0);
  const StepReport s = tracker.step(world.observe(), table);
  EXPECT_EQ(s.outcome, StepOutcome::kNothingMoved);
  EXPECT_EQ(s.model, "");
  EXPECT_TRUE(tracker.models().empty());
  EXPECT_EQ(tracker.observations().size(), 3u);
}

void oneMovedObject(SensorSpec::Noise noise) {
  World world(threeFaceBox(noise));
  SceneTracker tracker(world.camera());
  tracker.start(world.observe());
  world.push(0, 0.04, 0.0, 10.0);
  const StepReport r = tracker.step(world.observe(), frontFace(world, 0, 0));
  ASSERT_EQ(r.outcome, StepOutcome::kMoved) << describe(r);
  EXPECT_TRUE(r.new_model);
  ASSERT_EQ(tracker.models().size(), 1u);
  const ObjectModel& m = tracker.models()[0];
  EXPECT_EQ(r.model, m.id());
  EXPECT_TRUE(m.movable);
  EXPECT_EQ(r.tracking.status, TrackingStatus::kOk) << describe(r);
  const Error e = poseError(modelMotion(m, 0, 1), world.cameraMotion(0, 1, 0), world.centroidCamera(0, 0));
  const ProjectedMask p1 = tracker.projectedMask(m, 1), p0 = tracker.projectedMask(m, 0);
  const double iou1 = iou(p1.mask, world.truthMask(1, 0)), iou0 = iou(p0.mask, world.truthMask(0, 0));
  std::cout << "[ measured ] " << name(noise) << ", one push: " << describe(r) << "; motion error " << e.mm << " mm, " << e.deg << " deg; model "
            << m.size() << " points; IoU of the projected mask " << iou1 << " (new state), " << iou0
            << " (old state); partial mask " << iou(tracker.partialMask(m, 1), world.truthMask(1, 0)) << "\n";
  EXPECT_LE(e.mm, 3.0);
  EXPECT_LE(e.deg, 1.0);
  EXPECT_GT(m.size(), 300u);
  EXPECT_GE(iou1, 0.5);
  EXPECT_GE(iou0, 0.5);
  // Every model point stands on the box where the pose chain says (within 1 cm of its surface box).
  const SceneObject& box = world.scene().objects[0];
  size_t off = 0;
  for (const Eigen::Vector3f& p : m.points()) {
    for (int s = 0; s <= 1; ++s) {
      const Vec3 in_box = world.pose(s, 0).inverse() * world.camera().T_world_camera * (m.T_camera_obj(s) * p.cast<double>());
      off += (in_box.cwiseAbs() - 0.5 * box.shape.size).maxCoeff() > 0.01;
    }
  }
  EXPECT_LE(off, m.size() / 50) << off << " of " << 2 * m.size() << " placed model points are off the box";
  ASSERT_EQ(tracker.foreground(1).size(), static_cast<size_t>(world.camera().K.width * world.camera().K.height));
}

TEST(SceneTracker, OneMovedObjectBecomesATrackedModelWhoseProjectionIsItsMask) { oneMovedObject(SensorSpec::Noise::kKinect); }
TEST(SceneTracker, OneMovedObjectBecomesATrackedModelWhoseProjectionIsItsMaskNoiseFree) {
  oneMovedObject(SensorSpec::Noise::kNone);
}

void twoPushes(SensorSpec::Noise noise) {
  World world(threeFaceBox(noise));
  SceneTracker tracker(world.camera());
  tracker.start(world.observe());
  world.push(0, 0.04, 0.0, 10.0);
  const StepReport first = tracker.step(world.observe());
  ASSERT_EQ(first.outcome, StepOutcome::kMoved) << describe(first);
  const size_t after_one = tracker.models().at(0).size();
  world.push(0, -0.01, 0.04, -12.0);
  const StepReport second = tracker.step(world.observe());
  std::cout << "[ measured ] " << name(noise) << ", second push: " << describe(second) << "\n";
  ASSERT_EQ(second.outcome, StepOutcome::kMoved) << describe(second);
  EXPECT_EQ(second.model, first.model);
  EXPECT_FALSE(second.new_model);
  ASSERT_EQ(tracker.models().size(), 1u);
  const ObjectModel& m = tracker.models()[0];
  EXPECT_EQ(second.tracking.status, TrackingStatus::kOk) << describe(second);
  EXPECT_EQ(m.lastState(), 2);
  EXPECT_GT(m.size(), after_one) << "the second push adds what the first did not see";
  const Vec3 c0 = world.centroidCamera(0, 0);
  const Error e1 = poseError(modelMotion(m, 0, 1), world.cameraMotion(0, 1, 0), c0);
  const Error e12 = poseError(modelMotion(m, 1, 2), world.cameraMotion(1, 2, 0), world.centroidCamera(1, 0));
  const Error e2 = poseError(modelMotion(m, 0, 2), world.cameraMotion(0, 2, 0), c0);
  const double iou2 = iou(tracker.projectedMask(m, 2).mask, world.truthMask(2, 0));
  std::cout << "[ measured ] " << name(noise) << ", pose chain error: state 1 " << e1.mm << " mm / " << e1.deg << " deg, step 1->2 " << e12.mm
            << " mm / " << e12.deg << " deg, state 2 " << e2.mm << " mm / " << e2.deg << " deg; model " << after_one
            << " -> " << m.size() << " points; IoU state 2 " << iou2 << ", state 1 "
            << iou(tracker.projectedMask(m, 1).mask, world.truthMask(1, 0)) << ", state 0 "
            << iou(tracker.projectedMask(m, 0).mask, world.truthMask(0, 0)) << "\n";
  EXPECT_LE(e1.mm, 3.0);
  EXPECT_LE(e1.deg, 1.0);
  EXPECT_LE(e12.mm, 3.0);
  EXPECT_LE(e12.deg, 1.0);
  EXPECT_LE(e2.mm, 6.0) << "two steps of at most 3 mm";
  EXPECT_LE(e2.deg, 2.0);
  EXPECT_GE(iou2, 0.5);
}

TEST(SceneTracker, TwoPushesOfTheSameObjectGrowOneModelAlongTheTruePoses) { twoPushes(SensorSpec::Noise::kKinect); }
TEST(SceneTracker, TwoPushesOfTheSameObjectGrowOneModelAlongTheTruePosesNoiseFree) { twoPushes(SensorSpec::Noise::kNone); }

/// Share of the projected pixels that are on the object (the model must not bleed onto others).
double precision(const Image<std::uint8_t>& projected, const Image<std::uint8_t>& truth) {
  size_t on = 0, all = 0;
  for (size_t i = 0; i < projected.size(); ++i) {
    all += projected.data[i] != 0;
    on += projected.data[i] && truth.data[i];
  }
  return all ? static_cast<double>(on) / static_cast<double>(all) : 0.0;
}

void defaultScenePushes(SensorSpec::Noise noise) {
  // The book (a flat box), the can (a cylinder: its yaw is unobservable, only its axis is compared) and
  // the book again. The book is 4 cm thin: its yaw is held only by its low sides, so under noise the
  // rotation bound is 2 deg (noise-free 0.2 deg). After one push a model holds only the change sets
  // (Eq. 3.2): a large object moved by less than its size misses its unchanged middle, so IoU >= 0.5
  // is asked from its second push on; the projection must be on the object from the first.
  Scene scene = test::defaultScene();
  scene.sensor.noise = noise;
  const bool noisy = noise == SensorSpec::Noise::kKinect;
  World world(scene);
  ASSERT_EQ(world.scene().objects[0].id, "book");
  ASSERT_EQ(world.scene().objects[2].id, "can");
  SceneTracker tracker(world.camera());
  ASSERT_EQ(tracker.start(world.observe()).status, PlaneFitStatus::kOk);
  struct Step {
    size_t object;
    double dx, dy, yaw_deg;
  };
  const Step steps[] = {{0, 0.04, 0.0, 10.0}, {2, -0.03, -0.03, 0.0}, {0, 0.0, -0.04, -10.0}};
  std::vector<std::string> model_of(world.scene().objects.size());
  int state = 0;
  for (const Step& s : steps) {
    world.push(s.object, s.dx, s.dy, s.yaw_deg);
    const StepReport r = tracker.step(world.observe());
    ++state;
    const SceneObject& object = world.scene().objects[s.object];
    const std::string& id = object.id;
    ASSERT_EQ(r.outcome, StepOutcome::kMoved) << id << ": " << describe(r);
    // The can is symmetric: its backward match (the inverse check) may turn about the axis and fail
    // the check although the motion is right; the closing note reports this. Its error is checked below.
    if (!object.symmetric) {
      EXPECT_EQ(r.tracking.status, TrackingStatus::kOk) << id << ": " << describe(r);
    }
    EXPECT_TRUE(r.also_moved.empty()) << id << ": one object moved, " << r.also_moved.size() << " more reported";
    const bool first_push = model_of[s.object].empty();
    if (first_push) {
      EXPECT_TRUE(r.new_model) << id;
      for (const std::string& other : model_of) EXPECT_NE(other, r.model) << id << " was given another object's model";
      model_of[s.object] = r.model;
    } else {
      EXPECT_FALSE(r.new_model) << id;
      EXPECT_EQ(r.model, model_of[s.object]) << id;
    }
    const ObjectModel* m = findModel(tracker, r.model);
    ASSERT_NE(m, nullptr);
    const Isometry3 T = modelMotion(*m, state - 1, state), T_true = world.cameraMotion(state - 1, state, s.object);
    Error e = poseError(T, T_true, world.centroidCamera(state - 1, s.object));
    if (object.symmetric) {  // the tilt of its axis only
      const Vec3 axis = world.camera().T_world_camera.linear().transpose() * world.pose(state - 1, s.object).linear() * Vec3::UnitZ();
      e.deg = std::acos(std::min(1.0, (T.linear() * axis).dot(T_true.linear() * axis))) / kDeg;
    }
    const Image<std::uint8_t> projected = tracker.projectedMask(*m, state).mask, truth = world.truthMask(state, s.object);
    const double overlap = iou(projected, truth), on_object = precision(projected, truth);
    std::cout << "[ measured ] " << name(noise) << ", default scene, " << id << ": " << describe(r) << "; error " << e.mm
              << " mm, " << e.deg << " deg; IoU " << overlap << ", precision " << on_object << "\n";
    EXPECT_LE(e.mm, noisy ? 3.0 : 1.0) << id;
    EXPECT_LE(e.deg, noisy ? 2.0 : 0.2) << id;
    EXPECT_GE(on_object, 0.9) << id;
    if (!first_push) {
      EXPECT_GE(overlap, 0.5) << id;
    }
  }
  EXPECT_EQ(tracker.models().size(), 2u);
  for (const ObjectModel& m : tracker.models()) EXPECT_EQ(m.lastState(), state) << m.id();
}

TEST(SceneTracker, EachPushedObjectOfTheDefaultSceneGetsItsOwnModel) { defaultScenePushes(SensorSpec::Noise::kKinect); }
TEST(SceneTracker, EachPushedObjectOfTheDefaultSceneGetsItsOwnModelNoiseFree) { defaultScenePushes(SensorSpec::Noise::kNone); }

// One push moved two known objects (one shoved into the other, or both moving): the second is
// reported, kept out of the first's change sets and registered apart; both pose chains follow the
// truth and neither model bleeds onto the other object.
void twoObjectsInOneStep(SensorSpec::Noise noise) {
  Scene scene = test::defaultScene();
  scene.sensor.noise = noise;
  World world(scene);
  ASSERT_EQ(world.scene().objects[0].id, "book");
  ASSERT_EQ(world.scene().objects[1].id, "cereal");
  SceneTracker tracker(world.camera());
  ASSERT_EQ(tracker.start(world.observe()).status, PlaneFitStatus::kOk);
  std::string model_of[2];
  world.push(0, 0.04, 0.0, 10.0);
  model_of[0] = tracker.step(world.observe()).model;
  world.push(1, 0.0, -0.04, -8.0);
  model_of[1] = tracker.step(world.observe()).model;
  ASSERT_FALSE(model_of[0].empty());
  ASSERT_FALSE(model_of[1].empty());
  ASSERT_NE(model_of[0], model_of[1]);
  world.push(0, 0.02, -0.03, -6.0);
  world.push(1, 0.03, -0.01, 7.0);
  const StepReport r = tracker.step(world.observe());
  ASSERT_EQ(r.outcome, StepOutcome::kMoved) << describe(r);
  ASSERT_TRUE(r.model == model_of[0] || r.model == model_of[1]) << r.model;
  ASSERT_EQ(r.also_moved.size(), 1u) << "the second motion was not reported";
  const std::string second = r.model == model_of[0] ? model_of[1] : model_of[0];
  EXPECT_EQ(r.also_moved[0].model, second);
  EXPECT_TRUE(r.also_moved[0].tracked);
  EXPECT_GE(r.also_moved[0].minus, 150u);
  for (size_t k = 0; k < 2; ++k) {
    const ObjectModel* m = findModel(tracker, model_of[k]);
    ASSERT_NE(m, nullptr);
    ASSERT_EQ(m->lastState(), 3);
    const Error e = poseError(modelMotion(*m, 2, 3), world.cameraMotion(2, 3, k), world.centroidCamera(2, k));
    const Image<std::uint8_t> projected = tracker.projectedMask(*m, 3).mask, truth = world.truthMask(3, k);
    const double on_object = precision(projected, truth);
    std::cout << "[ measured ] " << name(noise) << ", two objects in one step, " << world.scene().objects[k].id
              << (model_of[k] == r.model ? " (tracked)" : " (also moved, registered apart)") << ": error " << e.mm << " mm, "
              << e.deg << " deg; IoU " << iou(projected, truth) << ", precision " << on_object << "\n";
    EXPECT_LE(e.mm, 3.0) << model_of[k];
    EXPECT_LE(e.deg, 1.0) << model_of[k];
    EXPECT_GE(on_object, 0.9) << model_of[k];
  }
}

TEST(SceneTracker, APushThatMovesTwoKnownObjectsReportsTheSecondAndTracksItApart) {
  twoObjectsInOneStep(SensorSpec::Noise::kKinect);
}
TEST(SceneTracker, APushThatMovesTwoKnownObjectsReportsTheSecondAndTracksItApartNoiseFree) {
  twoObjectsInOneStep(SensorSpec::Noise::kNone);
}

// Two touching boxes pushed together become one model; when a later push moves only one of them,
// the part that stood still is split off into a model of its own, and both follow their truth.
void touchingBoxesPartWays(SensorSpec::Noise noise) {
  // Turned by 30 deg: fronts, sides and tops in view, so the pair's motion is well conditioned.
  Scene scene = test::touchingBoxesScene({0.08, 0.08, 0.07}, 0.0, 0.05, 30.0 * kDeg);
  scene.sensor.noise = noise;
  World world(scene);
  SceneTrackerSettings settings;
  settings.split_parts = true;  // off by default (notebooks_docs/explore.md)
  SceneTracker tracker(world.camera(), settings);
  ASSERT_EQ(tracker.start(world.observe()).status, PlaneFitStatus::kOk);
  world.push(0, 0.0, 0.04, 0.0);
  world.push(1, 0.0, 0.04, 0.0);
  const StepReport together = tracker.step(world.observe());
  std::cout << "[ measured ] " << name(noise) << ", touching boxes pushed together: " << describe(together) << "\n";
  ASSERT_EQ(together.outcome, StepOutcome::kMoved) << describe(together);
  ASSERT_EQ(tracker.models().size(), 1u) << "two touching boxes moved together are one model";
  world.push(1, 0.03, 0.03, 10.0);
  const StepReport apart = tracker.step(world.observe());
  std::cout << "[ measured ] " << name(noise) << ", touching boxes part ways: " << describe(apart) << ", split off '"
            << apart.split_model << "', free space " << apart.free_space << "\n";
  ASSERT_EQ(apart.outcome, StepOutcome::kMoved) << describe(apart);
  EXPECT_EQ(apart.model, together.model);
  EXPECT_EQ(apart.tracking.status, TrackingStatus::kOk) << describe(apart);
  ASSERT_FALSE(apart.split_model.empty()) << "the box that stood still was not split off";
  const ObjectModel* pushed = findModel(tracker, apart.model);
  const ObjectModel* still = findModel(tracker, apart.split_model);
  ASSERT_NE(pushed, nullptr);
  ASSERT_NE(still, nullptr);
  const Error e = poseError(modelMotion(*pushed, 1, 2), world.cameraMotion(1, 2, 1), world.centroidCamera(1, 1));
  const Error e_still = poseError(modelMotion(*still, 1, 2), world.cameraMotion(1, 2, 0), world.centroidCamera(1, 0));
  const double on_right = precision(tracker.projectedMask(*pushed, 2).mask, world.truthMask(2, 1));
  const double on_left = precision(tracker.projectedMask(*still, 2).mask, world.truthMask(2, 0));
  std::cout << "[ measured ] " << name(noise) << ", touching boxes: pushed part " << pushed->size() << " points, error " << e.mm
            << " mm / " << e.deg << " deg, mask precision " << on_right << "; still part " << still->size() << " points, error "
            << e_still.mm << " mm, mask precision " << on_left << "\n";
  EXPECT_LE(e.mm, 3.0);
  EXPECT_LE(e.deg, 1.0);
  EXPECT_LE(e_still.mm, 1e-9) << "the split-off part stood still";
  EXPECT_GE(on_right, 0.9);
  EXPECT_GE(on_left, 0.9);
  EXPECT_EQ(still->lastState(), 2);
}

TEST(SceneTracker, TouchingBoxesPushedTogetherThenApartBecomeTwoModels) { touchingBoxesPartWays(SensorSpec::Noise::kKinect); }
TEST(SceneTracker, TouchingBoxesPushedTogetherThenApartBecomeTwoModelsNoiseFree) {
  touchingBoxesPartWays(SensorSpec::Noise::kNone);
}

Observation blank(const PinholeCamera& camera, int state) {
  RgbdFrame f;
  f.depth = Image<float>(camera.K.width, camera.K.height, 0.0f);
  f.status = Image<DepthStatus>(camera.K.width, camera.K.height, DepthStatus::kNoMeasurement);
  f.color = Image<Rgb8>(camera.K.width, camera.K.height);
  return observe({&f}, camera, state);
}

TEST(SceneTracker, RelocalizationKeepsTheSmallestTurnAmongHypothesesTheViewCannotTellApart) {
  // As for the exploration's mug (tabletop seed 0, its last push): the hypothesis kept before this
  // rule saw through 0.008 % of the model and turned it by 52 deg, where the push turned it by 2.
  const std::vector<RelocalizationHypothesis> h = {{0.0001, 52.0 * kDeg}, {0.004, 2.0 * kDeg}, {0.02, 0.0}, {0.006, 31.0 * kDeg}};
  EXPECT_EQ(pickRelocalization(h, 0.01), 1);   // within 1 % of the least: 52, 2 and 31 deg; 2 is kept
  EXPECT_EQ(pickRelocalization(h, 0.001), 0);  // only the least contradicted one is alike
  EXPECT_EQ(pickRelocalization(h, 0.0), 0);
  EXPECT_EQ(pickRelocalization(h, 1.0), 2);    // everything alike: no turn
  EXPECT_EQ(pickRelocalization({}, 0.01), -1);
}

/// The single-box scene's box made an upright cylinder (m) where the box stood, under Kinect noise.
Scene cylinderScene(double radius, double height) {
  Scene scene = test::singleBoxScene(kBox);
  SceneObject& can = scene.objects[0];
  can.shape.type = ShapeSpec::Type::kCylinder;
  can.shape.radius = radius, can.shape.height = height;
  can.mesh = makeCylinder(radius, height);
  can.T_world_object = fromPose2(can.rest, restingHeight(can.mesh, 0.0));
  scene.sensor.noise = SensorSpec::Noise::kKinect;
  return scene;
}

TEST(SceneTracker, RelocalizationWeighsWhatTheViewExplainsAgainstWhatItContradicts) {
  // A box's half-turned twin can hide the model's measured side behind the faces the view shows:
  // seen through nowhere, but it explains less of the model. Measured on the tabletop (seed 1, the
  // cereal box's push 51 -> 52): the true turn, 21.7 deg, fitness 0.70 with 3.0 % seen through;
  // the twins, 145-157 deg, fitness 0.44-0.57 and 0 %. Scores (fitness less free space) 0.67 / 0.57.
  const std::vector<RelocalizationHypothesis> box = {{0.0, 156.4 * kDeg, 0.573}, {0.030, 21.7 * kDeg, 0.698}, {0.0, 145.4 * kDeg, 0.443}};
  EXPECT_EQ(pickRelocalization(box, 0.05), 1);
  EXPECT_EQ(pickRelocalization(box, 0.2), 1);  // all alike: the smallest turn, which is also the true one
  // A smaller turn that explains much less is not alike.
  EXPECT_EQ(pickRelocalization({{0.0, 2.0 * kDeg, 0.40}, {0.0, 30.0 * kDeg, 0.80}}, 0.05), 1);
  EXPECT_EQ(pickRelocalization({{0.0, 2.0 * kDeg, 0.78}, {0.0, 30.0 * kDeg, 0.80}}, 0.05), 0);
}

TEST(SceneTracker, RelocalizationPaysForTurningSoABoxsTwinMustExplainMuchMore) {
  // Measured on the tabletop (seed 2 with the turn response, the cereal box's 9 cm push 60 -> 61,
  // true turn 1.6 deg): the twins at 172.5 and 179.7 deg explained 0.47 and 0.51 of the model, the
  // registration near the true pose 0.43 with 0.9 % seen through. Without a turn cost the twin at
  // 172.5 deg was kept (it ties with 179.7 and turns less).
  const std::vector<RelocalizationHypothesis> box = {
      {0.0, 172.5 * kDeg, 0.469}, {0.0012, 179.7 * kDeg, 0.509}, {0.0, 153.1 * kDeg, 0.402}, {0.0088, 1.7 * kDeg, 0.430}};
  EXPECT_EQ(pickRelocalization(box, 0.05), 0);
  EXPECT_EQ(pickRelocalization(box, 0.05, 0.1), 3);
  // The cost is a prior, not a veto: a twin that explains far more is still kept ...
  EXPECT_EQ(pickRelocalization({{0.0, 178.0 * kDeg, 0.80}, {0.0, 2.0 * kDeg, 0.50}}, 0.05, 0.1), 0);
  // ... and the turns a push makes cost little: 40 deg against 5 deg that explains 0.1 less.
  EXPECT_EQ(pickRelocalization({{0.0, 40.0 * kDeg, 0.80}, {0.0, 5.0 * kDeg, 0.70}}, 0.05, 0.1), 0);
}

TEST(SceneTracker, ARelocalizedCylinderMovesWithoutTurning) {
  // A cylinder's turn about its axis is invisible: every relocalization hypothesis explains the view
  // alike. Tracking is made to fail (an inverse check no motion passes), so each push after the first
  // is recovered by relocalization; its motion must be the push's (no turn), not an arbitrary one.
  World world(cylinderScene(0.04, 0.11));
  SceneTrackerSettings settings;
  settings.tracking.max_inverse_displacement = 1e-9;
  SceneTracker tracker(world.camera(), settings);
  tracker.start(world.observe());
  int relocalized = 0;
  for (int push = 0; push < 6; ++push) {
    world.push(0, push % 2 ? 0.0 : (push < 3 ? 0.03 : -0.03), push % 2 ? 0.03 : 0.0, 0.0);
    const StepReport r = tracker.step(world.observe());
    ASSERT_EQ(r.outcome, StepOutcome::kMoved) << describe(r);
    ASSERT_EQ(tracker.models().size(), 1u);
    // The model's transition says how its motion was found (the refinement's turn search reads it).
    EXPECT_EQ(tracker.models().front().transitions().back().relocalized, r.relocalized) << "push " << push;
    if (!r.relocalized) continue;
    ++relocalized;
    EXPECT_LT(Eigen::AngleAxisd(r.tracking.T_motion.linear()).angle() / kDeg, 5.0) << "push " << push << ": " << describe(r);
  }
  EXPECT_GE(relocalized, 4);
}

TEST(SceneTracker, ATallBoxPushedAwaySeesTheFarPartOfItsTopAgainstTheDarkBeyondTheTable) {
  // The camera sees the top of a 28 cm box near the table's far edge against nothing in range. Pushed
  // 4 cm away, the top's far part appears where the old view measured nothing: with
  // unmeasured_is_far it joins C+, and the model spans the box's depth.
  Scene scene = test::singleBoxScene({0.19, 0.07, 0.28}, 0.0, 0.30);
  for (const bool rule : {true, false}) {
    World world(scene);
    SceneTrackerSettings settings;
    settings.unmeasured_is_far = rule;
    SceneTracker tracker(world.camera(), settings);
    tracker.start(world.observe());
    world.push(0, 0.0, 0.04, 0.0);
    const StepReport r = tracker.step(world.observe(), frontFace(world, 0, 0));
    ASSERT_EQ(r.outcome, StepOutcome::kMoved) << describe(r);
    ASSERT_EQ(tracker.models().size(), 1u);
    const ObjectModel& model = tracker.models()[0];
    // The model's extent along the push (world y) above 20 cm, where only the top is: the far part.
    const Isometry3 T_world_obj = world.camera().T_world_camera * model.T_camera_obj(1);
    double y_min = 1e9, y_max = -1e9;
    for (const Eigen::Vector3f& p : model.points()) {
      const Vec3 w = T_world_obj * p.cast<double>();
      if (w.z() < 0.20) continue;
      y_min = std::min(y_min, w.y());
      y_max = std::max(y_max, w.y());
    }
    const double far_edge = world.pose(1, 0).translation().y() + 0.035;
    std::cout << describe(r) << "\n[ measured ] unmeasured_is_far " << rule << ": top from y = " << y_min
              << " to " << y_max << " m (the far edge at " << far_edge << ")\n";
    if (rule) EXPECT_NEAR(y_max, far_edge, 0.006);
    else EXPECT_LT(y_max, far_edge - 0.015) << "the test needs a far part the depth rules miss";
  }
}

TEST(SceneTracker, ATallBoxPushedAwayIsCheckedAlongWhatItsThinCPlusShows) {
  // The tabletop's cereal box (19 x 7 x 28 cm) as on seed 2's exploration, pushed 5 cm away from the
  // camera: its front face moves back (C-, thousands of points), and C+ is little more than the strip
  // of its top that appears against the dark beyond the table. That strip slides along the top, so
  // C+ -> P is known only across it: the loop measured at C-'s points shows the slide, at C+'s own
  // points it does not.
  Scene scene = test::singleBoxScene({0.19, 0.07, 0.28});
  scene.objects[0].T_world_object = fromPose2({0.02, 0.22, -10.0 * kDeg}, 0.14);
  for (const auto along : {TrackingSettings::CheckAlong::kEither, TrackingSettings::CheckAlong::kMinus}) {
    World world(scene);
    SceneTrackerSettings settings;
    settings.tracking.check_along = along;
    SceneTracker tracker(world.camera(), settings);
    tracker.start(world.observe());
    world.push(0, 0.008, 0.048, 0.4);
    const StepReport r = tracker.step(world.observe(), frontFace(world, 0, 0));
    ASSERT_EQ(r.outcome, StepOutcome::kMoved) << describe(r);
    ASSERT_EQ(tracker.models().size(), 1u);
    const bool either = along == TrackingSettings::CheckAlong::kEither;
    const Error e = poseError(modelMotion(tracker.models()[0], 0, 1), world.cameraMotion(0, 1, 0), world.centroidCamera(0, 0));
    std::cout << "[ measured ] checked at " << (either ? "C- or C+" : "C-") << ": " << describe(r) << "; at C+ "
              << r.tracking.inverse_displacement_plus * 1e3 << " mm; motion error " << e.mm << " mm, " << e.deg << " deg\n";
    ASSERT_EQ(r.tracking.check == InverseCheck::kSkipped, false) << "the test needs a C+ large enough to check";
    ASSERT_GT(r.minus, 4 * r.plus) << "the test needs a thin C+";
    if (!either) {  // what it is for: C-'s points see the strip's slide
      EXPECT_EQ(r.tracking.check, InverseCheck::kFailed) << describe(r);
      EXPECT_GT(r.tracking.inverse_displacement, settings.tracking.max_inverse_displacement);
      continue;
    }
    EXPECT_EQ(r.tracking.status, TrackingStatus::kOk) << describe(r);
    EXPECT_EQ(r.tracking.check, InverseCheck::kPassed);
    EXPECT_FALSE(r.relocalized);
    EXPECT_FALSE(r.tracking.averaged) << "a slid C+ -> P is not averaged in";
    EXPECT_LE(e.mm, 3.0);
    EXPECT_LE(e.deg, 1.0);
  }
  // A C+ above check_plus_max_share of C- (here about a tenth) is checked at C-'s points only.
  World world(scene);
  SceneTrackerSettings settings;
  settings.tracking.check_plus_max_share = 0.05;
  SceneTracker tracker(world.camera(), settings);
  tracker.start(world.observe());
  world.push(0, 0.008, 0.048, 0.4);
  const StepReport r = tracker.step(world.observe(), frontFace(world, 0, 0));
  EXPECT_EQ(r.tracking.check, InverseCheck::kFailed) << describe(r);
}

/// Recall and false-positive rate (per truth pixel) of a mask, and how many truth pixels the view
/// never measured.
struct Fill {
  double recall = 0.0, false_positives = 0.0;
  size_t dark_truth = 0;
};

Fill fillScores(const Image<std::uint8_t>& mask, const Image<std::uint8_t>& truth, const Observation& view) {
  size_t t = 0, hit = 0, fp = 0, dark = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    t += truth.data[i] != 0;
    hit += truth.data[i] && mask.data[i];
    fp += !truth.data[i] && mask.data[i];
    dark += truth.data[i] && view.unmeasured(i);
  }
  return {static_cast<double>(hit) / static_cast<double>(t), static_cast<double>(fp) / static_cast<double>(t), dark};
}

/// A rule of the segmentation masks, on or off. The fill's rules are measured without the colour
/// border, which would settle what they leave along the silhouette.
using Rule = void (*)(SceneTrackerSettings&, bool);
void fillRule(SceneTrackerSettings& s, bool on) { s.fill_to_support = on, s.color_border.enabled = false; }
void fillByColorRule(SceneTrackerSettings& s, bool on) { s.fill_by_color = on, s.color_border.enabled = false; }
void colorBorderRule(SceneTrackerSettings& s, bool on) { s.color_border.enabled = on; }

/// Pushes object 0 of `scene` twice and scores its last-state mask with and without a rule.
std::array<Fill, 2> pushedTwice(const Scene& scene, const char* what, Rule rule = fillRule) {
  std::array<Fill, 2> out;
  for (const bool fill : {true, false}) {
    World world(scene);
    SceneTrackerSettings settings;
    rule(settings, fill);
    SceneTracker tracker(world.camera(), settings);
    EXPECT_EQ(tracker.start(world.observe()).status, PlaneFitStatus::kOk);
    world.push(0, 0.0, 0.03, 0.0);
    StepReport r = tracker.step(world.observe());
    EXPECT_EQ(r.outcome, StepOutcome::kMoved) << describe(r);
    world.push(0, 0.03, 0.0, 0.0);
    r = tracker.step(world.observe());
    EXPECT_EQ(r.outcome, StepOutcome::kMoved) << describe(r);
    if (tracker.models().size() != 1u) {
      ADD_FAILURE() << what << ": " << tracker.models().size() << " models";
      return out;
    }
    const Fill f = fillScores(tracker.projectedMask(tracker.models()[0], 2).mask, world.truthMask(2, 0), tracker.observations()[2]);
    std::cout << "[ measured ] " << what << ", " << (fill ? "with" : "without") << " the rule: recall " << f.recall << ", false positives "
              << f.false_positives << " (" << f.dark_truth << " of its pixels never measured)\n";
    out[fill ? 0 : 1] = f;
  }
  return out;
}

TEST(SceneTracker, ATallBoxsFaceAtGrazingLightIsFilledDownToTheTable) {
  // The tabletop's 19 x 7 x 28 cm cereal box turned so that its narrow face meets the camera's rays
  // at about 82 deg, past the sensor's grazing limit (75 deg): no frame measures that face, and the
  // model holds none of it. The columns under the top's rim fill it.
  Scene scene = test::singleBoxScene({0.19, 0.07, 0.28}, 0.0, 0.20);
  scene.objects[0].T_world_object = fromPose2({-0.03, 0.17, -15.0 * kDeg}, 0.14);
  scene.sensor.noise = SensorSpec::Noise::kKinect;
  const auto [on, off] = pushedTwice(scene, "a box's face at grazing light");
  ASSERT_GE(on.dark_truth, 400u) << "the test needs a face the sensor does not measure";
  // Measured: 0.912 -> 0.970; what stays missed is a pixel along the silhouette.
  EXPECT_GE(on.recall, 0.95);
  EXPECT_GE(on.recall, off.recall + 0.03);
  EXPECT_LE(on.false_positives, off.false_positives + 0.01);
}

/// The tabletop's stone (a superquadric, 12 x 9 x 7 cm, grey) alone on the table, turned by 15 deg.
Scene stoneScene() {
  Scene scene = test::singleBoxScene(kBox);
  SceneObject& stone = scene.objects[0];
  stone.shape.type = ShapeSpec::Type::kSuperquadric;
  stone.shape.a = {0.06, 0.045, 0.035};
  stone.shape.e = {0.6, 0.8};
  stone.mesh = makeSuperquadric(stone.shape.a, stone.shape.e);
  stone.T_world_object = fromPose2({0.0, 0.0, 15.0 * kDeg}, restingHeight(stone.mesh, 0.0));
  stone.color = {100, 100, 90};
  scene.sensor.noise = SensorSpec::Noise::kKinect;
  return scene;
}

TEST(SceneTracker, ARoundedStonesSidesAreNotExtendedOverTheTableInFrontOfIt) {
  // The stone bulges: under its widest rim its sides curve in. The columns from that rim pass in
  // front of the table, which the view measures there: they take no pixel whose point is on the support.
  const auto [on, off] = pushedTwice(stoneScene(), "a rounded stone");
  EXPECT_GE(on.recall, off.recall - 0.005);
  EXPECT_LE(on.false_positives, off.false_positives + 0.01);
  EXPECT_LE(on.false_positives, 0.03);
}

TEST(SceneTracker, ACansFootIsToldFromTheTableByItsColour) {
  // The tabletop's blue can: at its foot the view measures points at the table's height, which depth
  // cannot tell from the table, and along its silhouette strips it measures nothing; the columns take
  // those whose colour is the can's (fill_by_color).
  Scene scene = cylinderScene(0.033, 0.12);
  scene.objects[0].color = {40, 110, 200};
  const auto [on, off] = pushedTwice(scene, "a can's foot", fillByColorRule);
  EXPECT_GE(on.recall, off.recall + 0.005);
  EXPECT_LE(on.false_positives, off.false_positives + 0.002);
}

TEST(SceneTracker, ASegmentationsBorderIsSettledOnTheColourImage) {
  // The projection's silhouette is off by the splats and the depth edges' noise (mixed pixels along
  // a rounded stone's rim, the can's sides at grazing light); the colour camera's edge is a pixel
  // sharp (blurred by 0.7 px, noisy). Settled on it (color_border), the masks gain recall at no more
  // than a few false pixels. Measured: stone recall 0.969 -> 1 (false positives 0.0026 -> 0.0052),
  // can 0.962 -> 1 (0.0030 -> 0).
  Scene can = cylinderScene(0.033, 0.12);
  can.objects[0].color = {40, 110, 200};
  for (const auto& [scene, what] : {std::pair{stoneScene(), "a stone's border"}, std::pair{can, "a can's border"}}) {
    const auto [on, off] = pushedTwice(scene, what, colorBorderRule);
    EXPECT_GE(on.recall, 0.99) << what;
    EXPECT_GE(on.recall, off.recall) << what;
    EXPECT_LE(on.false_positives, 0.01) << what;
    EXPECT_LE(on.false_positives, off.false_positives + 0.005) << what;
    EXPECT_GE(on.recall - on.false_positives, off.recall - off.false_positives + 0.01) << what;
  }
}

TEST(SceneTracker, EmptyAndAllInvalidViewsDoNotCrash) {
  const Scene scene = test::singleBoxScene(kBox);
  {
    SceneTracker tracker(scene.camera);
    EXPECT_NE(tracker.start(blank(scene.camera, 0)).status, PlaneFitStatus::kOk);
    const Eigen::Vector3d somewhere(0.0, 0.0, 1.0);
    StepReport r = tracker.step(blank(scene.camera, 1), somewhere);
    EXPECT_EQ(r.outcome, StepOutcome::kNothingMoved);
    EXPECT_TRUE(tracker.models().empty());
    // Then a real view: compared with nothing, still nothing moved.
    World world(scene);
    r = tracker.step(world.observe(), somewhere);
    EXPECT_EQ(r.outcome, StepOutcome::kNothingMoved);
    EXPECT_EQ(r.change_sets.compared, 0u);
    r = tracker.step(blank(scene.camera, 3));
    EXPECT_EQ(r.outcome, StepOutcome::kNothingMoved);
  }
  {
    SceneTracker tracker(scene.camera);
    tracker.start(Observation{});
    const StepReport r = tracker.step(Observation{}, Eigen::Vector3d(0.0, 0.0, 1.0));
    EXPECT_EQ(r.outcome, StepOutcome::kNothingMoved);
  }
  {
    // A model exists, then the views go blank: nothing moved, the model stands still.
    World world(scene);
    SceneTracker tracker(world.camera());
    tracker.start(world.observe());
    world.push(0, 0.04, 0.0, 10.0);
    ASSERT_EQ(tracker.step(world.observe()).outcome, StepOutcome::kMoved);
    const StepReport r = tracker.step(blank(scene.camera, 2), frontFace(world, 0, 1));
    EXPECT_EQ(r.outcome, StepOutcome::kNothingMoved);
    ASSERT_EQ(tracker.models().size(), 1u);
    EXPECT_EQ(tracker.models()[0].lastState(), 2);
    EXPECT_TRUE(tracker.models()[0].T_camera_obj(2).isApprox(tracker.models()[0].T_camera_obj(1)));
    const ProjectedMask p = tracker.projectedMask(tracker.models()[0], 2);  // against a view without depth
    EXPECT_GT(p.pixels, 0u);
  }
}

TEST(SceneTracker, MisuseThrowsAndLeavesTheTrackerUsable) {
  World world(test::singleBoxScene(kBox));
  SceneTracker tracker(world.camera());
  EXPECT_THROW(tracker.step(world.observe()), std::logic_error);
  tracker.start(world.observe());
  EXPECT_THROW(tracker.start(world.observe()), std::logic_error);
  // A view of another size is refused ...
  PinholeCamera small = world.camera();
  small.K.width = 320;
  small.K.height = 240;
  EXPECT_THROW(tracker.step(blank(small, 1)), std::invalid_argument);
  // ... and leaves the tracker as it was: the next push is tracked against the first view.
  EXPECT_EQ(tracker.observations().size(), 1u) << "the refused view was kept";
  world.push(0, 0.04, 0.0, 10.0);
  StepReport r;
  EXPECT_NO_THROW(r = tracker.step(world.observe()));
  EXPECT_EQ(r.outcome, StepOutcome::kMoved) << describe(r);
  EXPECT_EQ(r.from_state, 0);
  SceneTrackerSettings bad;
  bad.min_moved_pixels = 0;
  EXPECT_THROW(SceneTracker(world.camera(), bad), std::invalid_argument);
  bad = {};
  bad.tracking.min_points = 1;
  EXPECT_THROW(SceneTracker(world.camera(), bad), std::invalid_argument);
  // The fourteenth session's keys.
  for (const auto& spoil : std::vector<std::function<void(SceneTrackerSettings&)>>{
           [](SceneTrackerSettings& s) { s.free_space_grazing_deg = 90.0; },
           [](SceneTrackerSettings& s) { s.relocalize_min_fitness = 1.5; },
           [](SceneTrackerSettings& s) { s.hole_fill.min_consistent = -0.1; },
           [](SceneTrackerSettings& s) { s.tracking.check_plus_max_share = -1.0; }}) {
    bad = {};
    spoil(bad);
    EXPECT_NE(bad.validate(), "");
    EXPECT_THROW(SceneTracker(world.camera(), bad), std::invalid_argument);
  }
}

}  // namespace
}  // namespace tactex::perception
