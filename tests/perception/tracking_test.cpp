// Tracking (thesis Sec. 3.2): known rigid motions of a box, rendered with the simulated Kinect, are
// recovered from the change sets (C- against the new view, C+ against the old as the check), and the
// statuses say when they cannot be.

#include <tactex/perception/change_sets.hpp>
#include <tactex/perception/tracking.hpp>
#include <tactex/sim/rgbd_sensor.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <sstream>

namespace tactex::perception {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// Five frames (indices first..first+4) of the sensor's current scene state, observed.
Observation observeState(sim::RgbdSensor& sensor, int state, std::uint64_t first, RgbdFrame* first_frame = nullptr,
                         int count = 5) {
  std::vector<RgbdFrame> frames;
  for (int k = 0; k < count; ++k) frames.push_back(sensor.render(first + static_cast<std::uint64_t>(k)));
  std::vector<const RgbdFrame*> pointers;
  for (const RgbdFrame& f : frames) pointers.push_back(&f);
  if (first_frame) *first_frame = frames.front();
  return observe(pointers, sensor.camera(), state);
}

/// The object's pose after a planar push: turned by `yaw_deg` about its own vertical axis, moved by
/// (dx, dy) on the table.
Isometry3 pushed(const Isometry3& T_world_object, double dx, double dy, double yaw_deg) {
  Isometry3 T = T_world_object;
  T.linear() = Eigen::AngleAxisd(yaw_deg * kDeg, Vec3::UnitZ()).toRotationMatrix() * T_world_object.linear();
  T.translation() += Vec3(dx, dy, 0.0);
  return T;
}

/// Per pixel: reliable and more than 8 mm above the (known) table z = 0.
std::vector<std::uint8_t> aboveTable(const Observation& o, const PinholeCamera& camera) {
  std::vector<std::uint8_t> fg(o.cloud.points.size(), 0);
  for (size_t i = 0; i < fg.size(); ++i) {
    const Eigen::Vector3f& p = o.cloud.points[i];
    if (o.reliable(i) && p.allFinite()) fg[i] = (camera.T_world_camera * p.cast<double>()).z() > 0.008;
  }
  return fg;
}

struct Rendered {
  PinholeCamera camera;
  Observation P, Q;
  RgbdFrame P_frame, Q_frame;  // first frames, with the instance masks
  Isometry3 T_true;            // camera frame, old object points -> new
  Vec3 centroid;               // the object's centroid in the old view, camera frame
};

/// Renders `scene` as it is and with object `moved` at `T_world_new`, five frames each.
Rendered renderMotion(const Scene& scene, size_t moved, const Isometry3& T_world_new, std::uint64_t seed = 11) {
  sim::RgbdSensorSettings settings;
  settings.seed = seed;
  sim::RgbdSensor sensor(scene, settings);
  Rendered r;
  r.camera = sensor.camera();
  r.P = observeState(sensor, 0, 0, &r.P_frame);
  std::vector<Isometry3> poses;
  for (const SceneObject& o : scene.objects) poses.push_back(o.T_world_object);
  poses[moved] = T_world_new;
  sensor.setObjectPoses(poses);
  r.Q = observeState(sensor, 1, 100, &r.Q_frame);
  const Isometry3 T_camera_world = r.camera.T_world_camera.inverse();
  const SceneObject& object = scene.objects[moved];
  r.T_true = T_camera_world * T_world_new * object.T_world_object.inverse() * r.camera.T_world_camera;
  r.centroid = T_camera_world * object.T_world_object * objectCentroid(object);
  return r;
}

struct Error {
  double mm = 0.0, deg = 0.0;
};

Error motionError(const Isometry3& T, const Rendered& r) {
  return {(T * r.centroid - r.T_true * r.centroid).norm() * 1e3, rotationAngle(T.linear(), r.T_true.linear()) / kDeg};
}

TrackingResult track(const Rendered& r, const TrackingSettings& settings = {}, const Isometry3& T_initial = Isometry3::Identity()) {
  const ChangeSets c = computeChangeSets(r.P, r.Q);
  return trackMotion(r.P, r.Q, c.minus, c.plus, T_initial, aboveTable(r.P, r.camera), aboveTable(r.Q, r.camera), settings);
}

std::string describe(const TrackingResult& t) {
  std::ostringstream out;
  out << toString(t.status) << ", check " << toString(t.check) << ", |C-| " << t.minus_points << ", |C+| "
             << t.plus_points << ", fitness " << t.fitness << ", rmse " << t.inlier_rmse * 1e3 << " mm, loop "
             << t.inverse_translation * 1e3 << " mm / " << t.inverse_rotation_deg << " deg (normal displacement " << t.inverse_displacement * 1e3 << " mm), " << t.iterations
             << " iterations, " << t.seconds << " s";
  return out.str();
}

/// A 10 x 7 x 12 cm box at the table's centre turned by 35 deg: the camera sees its top and two sides,
/// so every direction of motion is held by some face. (Turned by 0 deg only the top and the front
/// face show, and a point-to-plane fit slides along their common edge: up to 5 mm off noise-free.)
Scene threeFaceBox(SensorSpec::Noise noise = SensorSpec::Noise::kKinect) {
  Scene scene = test::singleBoxScene({0.10, 0.07, 0.12});
  scene.objects[0].T_world_object = fromPose2({0.0, 0.0, 35.0 * kDeg}, 0.06);
  scene.sensor.noise = noise;
  return scene;
}

struct Push {
  double dx, dy, yaw_deg;
};

const Push kPushes[] = {{0.04, 0.0, 10.0}, {0.0, 0.04, -10.0}, {-0.028, 0.028, 10.0}, {0.03, -0.02, -5.0}, {0.04, 0.0, 0.0}};

TEST(Tracking, KnownPlanarMotionsAreRecoveredFromNoisyRenderedFrames) {
  const Scene scene = threeFaceBox();
  for (const Push& p : kPushes) {
    const Rendered r = renderMotion(scene, 0, pushed(scene.objects[0].T_world_object, p.dx, p.dy, p.yaw_deg));
    ASSERT_EQ(r.P.filter_status, NoisyPixelStatus::kOk);
    const TrackingResult t = track(r);
    const Error e = motionError(t.T_motion, r);
    std::cout << "[ measured ] push (" << p.dx << ", " << p.dy << ", " << p.yaw_deg << " deg): error " << e.mm
              << " mm at the centroid, " << e.deg << " deg; " << describe(t) << "\n";
    EXPECT_EQ(t.status, TrackingStatus::kOk) << "an accurate track is not reported ok: " << describe(t);
    EXPECT_LE(e.mm, 3.0) << "push " << p.dx << ", " << p.dy << ", " << p.yaw_deg;
    EXPECT_LE(e.deg, 1.0) << "push " << p.dx << ", " << p.dy << ", " << p.yaw_deg;
    EXPECT_GE(t.fitness, 0.5);
    if (t.check != InverseCheck::kSkipped) {  // an accurate forward motion must pass the inverse check
      EXPECT_EQ(t.check, InverseCheck::kPassed) << describe(t);
      const Error back = motionError(t.backward.T_target_source.inverse(), r);
      std::cout << "[ measured ]   backward (C+ -> P) inverted: error " << back.mm << " mm, " << back.deg << " deg\n";
    }
  }
}

TEST(Tracking, NoiseFreeFramesAreTrackedMoreTightly) {
  const Scene scene = threeFaceBox(SensorSpec::Noise::kNone);
  for (const Push& p : kPushes) {
    const Rendered r = renderMotion(scene, 0, pushed(scene.objects[0].T_world_object, p.dx, p.dy, p.yaw_deg));
    const TrackingResult t = track(r);
    const Error e = motionError(t.T_motion, r);
    std::cout << "[ measured ] noise-free push (" << p.dx << ", " << p.dy << ", " << p.yaw_deg << " deg): error " << e.mm
              << " mm, " << e.deg << " deg; " << describe(t) << "\n";
    EXPECT_EQ(t.status, TrackingStatus::kOk) << describe(t);
    // The check runs when C+ is large enough to hold a motion, and then it must pass.
    EXPECT_EQ(t.check, t.plus_points >= static_cast<size_t>(TrackingSettings{}.check_min_points) ? InverseCheck::kPassed
                                                                                               : InverseCheck::kSkipped)
        << describe(t);
    EXPECT_LE(e.mm, 0.5) << "push " << p.dx << ", " << p.dy << ", " << p.yaw_deg;
    EXPECT_LE(e.deg, 0.2) << "push " << p.dx << ", " << p.dy << ", " << p.yaw_deg;
  }
}

TEST(Tracking, AMovedObjectAmongOthersIsTracked) {
  // The default scene: the book is pushed, the others stand (and flicker) around it. The book is
  // flat (4 cm): its yaw is held only by its low sides, so under noise the bound on rotation is 2 deg.
  for (const SensorSpec::Noise noise : {SensorSpec::Noise::kNone, SensorSpec::Noise::kKinect}) {
    Scene scene = test::defaultScene();
    scene.sensor.noise = noise;
    ASSERT_EQ(scene.objects[0].id, "book");
    const Rendered r = renderMotion(scene, 0, pushed(scene.objects[0].T_world_object, 0.04, 0.0, 10.0));
    const TrackingResult t = track(r);
    const Error e = motionError(t.T_motion, r);
    const bool noisy = noise == SensorSpec::Noise::kKinect;
    std::cout << "[ measured ] default scene" << (noisy ? "" : " (noise-free)") << ", book pushed 4 cm + 10 deg: error "
              << e.mm << " mm, " << e.deg << " deg; " << describe(t) << "\n";
    EXPECT_EQ(t.status, TrackingStatus::kOk) << describe(t);
    EXPECT_LE(e.mm, noisy ? 3.0 : 1.0);
    EXPECT_LE(e.deg, noisy ? 2.0 : 0.2);
  }
}

// A tall box (the default scene's cereal: 19 x 7 x 28 cm) facing the camera with its wide face, pushed
// sideways: that face slides in its own plane, so from identity a free coarse fit can settle with the
// box tipped (measured here: 6 mm / 2.5 deg off, and the inverse check still passes). Coarse stages
// kept on the support plane (TrackingSettings::planar, given the table's normal) track it; the fine
// stages are free.
TEST(Tracking, ATallBoxSlidingAlongItsWideFaceIsTrackedWithPlanarCoarseStages) {
  Scene scene = test::singleBoxScene({0.19, 0.07, 0.28});
  scene.objects[0].T_world_object = fromPose2({0.0, 0.05, -10.0 * kDeg}, 0.14);
  const Rendered r = renderMotion(scene, 0, pushed(scene.objects[0].T_world_object, 0.07, 0.005, 12.0));
  const ChangeSets c = computeChangeSets(r.P, r.Q);
  const Eigen::Vector3d up_camera = r.camera.T_world_camera.linear().transpose() * Vec3::UnitZ();
  for (const auto planar : {TrackingSettings::Planar::kNone, TrackingSettings::Planar::kCoarse}) {
    TrackingSettings settings;
    settings.planar = planar;
    const TrackingResult t = trackMotion(r.P, r.Q, c.minus, c.plus, Isometry3::Identity(), aboveTable(r.P, r.camera),
                                         aboveTable(r.Q, r.camera), settings, up_camera);
    const Error e = motionError(t.T_motion, r);
    const bool constrained = planar == TrackingSettings::Planar::kCoarse;
    std::cout << "[ measured ] tall box, 7 cm sideways + 12 deg, " << (constrained ? "planar coarse" : "free")
              << ": error " << e.mm << " mm, " << e.deg << " deg; " << describe(t) << "\n";
    if (!constrained) continue;  // reported: what the constraint is for
    EXPECT_EQ(t.status, TrackingStatus::kOk) << describe(t);
    EXPECT_LE(e.mm, 3.0);
    EXPECT_LE(e.deg, 1.0);
  }
}

TEST(Tracking, TheStartDoesNotMatterForAFourCentimetrePush) {
  const Scene scene = threeFaceBox(SensorSpec::Noise::kNone);
  const Rendered r = renderMotion(scene, 0, pushed(scene.objects[0].T_world_object, 0.04, 0.0, 10.0));
  const TrackingResult from_truth = track(r, {}, r.T_true), from_identity = track(r);
  const Error e = motionError(from_truth.T_motion, r);
  std::cout << "[ measured ] noise-free, from the true motion: error " << e.mm << " mm, " << e.deg << " deg; "
            << describe(from_truth) << "\n";
  EXPECT_EQ(from_truth.status, TrackingStatus::kOk) << describe(from_truth);
  EXPECT_LE(e.mm, 0.5);
  EXPECT_LE(e.deg, 0.2);
  EXPECT_LE((from_truth.T_motion * r.centroid - from_identity.T_motion * r.centroid).norm(), 0.5e-3);
}

TEST(Tracking, TooSmallChangeSetsAreTooFewPoints) {
  const Scene scene = threeFaceBox(SensorSpec::Noise::kNone);
  const Rendered r = renderMotion(scene, 0, pushed(scene.objects[0].T_world_object, 0.04, 0.0, 10.0));
  const ChangeSets c = computeChangeSets(r.P, r.Q);
  TrackingSettings settings;
  ASSERT_GT(c.minus.size(), static_cast<size_t>(settings.min_points));
  const std::vector<std::uint32_t> few(c.minus.begin(), c.minus.begin() + settings.min_points - 1);
  const TrackingResult t = trackMotion(r.P, r.Q, few, c.plus, Isometry3::Identity(), {}, {}, settings);
  EXPECT_EQ(t.status, TrackingStatus::kTooFewPoints);
  EXPECT_EQ(t.minus_points, few.size());
  EXPECT_EQ(t.check, InverseCheck::kSkipped);
  EXPECT_TRUE(t.T_motion.isApprox(Isometry3::Identity())) << "no motion is claimed";
  EXPECT_EQ(trackMotion(r.P, r.Q, {}, {}, Isometry3::Identity(), {}, {}).status, TrackingStatus::kTooFewPoints);
  // Pixels without a point (not reliable in P) do not count.
  std::vector<std::uint32_t> holes;
  for (std::uint32_t i = 0; i < r.P.cloud.points.size() && holes.size() < 500; ++i)
    if (!r.P.cloud.points[i].allFinite()) holes.push_back(i);
  ASSERT_EQ(holes.size(), 500u);
  const TrackingResult h = trackMotion(r.P, r.Q, holes, c.plus, Isometry3::Identity(), {}, {});
  EXPECT_EQ(h.status, TrackingStatus::kTooFewPoints);
  EXPECT_EQ(h.minus_points, 0u);
  // A stricter setting turns the full set down.
  settings.min_points = static_cast<int>(c.minus.size()) + 1;
  EXPECT_EQ(trackMotion(r.P, r.Q, c.minus, c.plus, Isometry3::Identity(), {}, {}, settings).status,
            TrackingStatus::kTooFewPoints);
  // A small C+ skips the check but still tracks (noise-free: see KnownPlanarMotions... for noise).
  TrackingSettings tolerant;
  const std::vector<std::uint32_t> few_plus(c.plus.begin(), c.plus.begin() + std::min<size_t>(c.plus.size(), 50));
  const TrackingResult s = trackMotion(r.P, r.Q, c.minus, few_plus, Isometry3::Identity(), aboveTable(r.P, r.camera),
                                       aboveTable(r.Q, r.camera), tolerant);
  EXPECT_EQ(s.check, InverseCheck::kSkipped);
  EXPECT_EQ(s.status, TrackingStatus::kOk) << describe(s);
}

TEST(Tracking, ACPlusOfAnotherObjectIsInconsistent) {
  // The book moves; as C+ we give the pixels of the cereal box, which stood still: C- -> Q finds the
  // book's motion, C+ -> P the identity, and the two are not inverse.
  const Scene scene = test::defaultScene();
  ASSERT_EQ(scene.objects[1].id, "cereal");
  const Rendered r = renderMotion(scene, 0, pushed(scene.objects[0].T_world_object, 0.04, 0.0, 10.0));
  const ChangeSets c = computeChangeSets(r.P, r.Q);
  std::vector<std::uint32_t> cereal;
  for (std::uint32_t i = 0; i < r.Q_frame.instance.size(); ++i)
    if (r.Q_frame.instance.data[i] == scene.objects[1].mask_value && r.Q.reliable(i)) cereal.push_back(i);
  ASSERT_GT(cereal.size(), 1000u);
  const TrackingResult t =
      trackMotion(r.P, r.Q, c.minus, cereal, Isometry3::Identity(), aboveTable(r.P, r.camera), aboveTable(r.Q, r.camera));
  std::cout << "[ measured ] C+ of the cereal box: " << describe(t) << "\n";
  EXPECT_TRUE(t.status == TrackingStatus::kInconsistent || t.status == TrackingStatus::kNotConverged) << describe(t);
  EXPECT_NE(t.status, TrackingStatus::kOk);
  if (t.status == TrackingStatus::kInconsistent) {
    EXPECT_EQ(t.check, InverseCheck::kFailed);
  }
  // Without the check the same input passes: the check is what caught it.
  TrackingSettings unchecked;
  unchecked.check_inverse = false;
  const TrackingResult u = trackMotion(r.P, r.Q, c.minus, cereal, Isometry3::Identity(), aboveTable(r.P, r.camera),
                                       aboveTable(r.Q, r.camera), unchecked);
  EXPECT_EQ(u.status, TrackingStatus::kOk) << describe(u);
  EXPECT_EQ(u.check, InverseCheck::kSkipped);
}

TEST(Tracking, AChangeSetWithNothingToMatchDoesNotConverge) {
  // Every view pixel is excluded from matching: nothing for C- to land on.
  const Scene scene = threeFaceBox();
  const Rendered r = renderMotion(scene, 0, pushed(scene.objects[0].T_world_object, 0.04, 0.0, 10.0));
  const ChangeSets c = computeChangeSets(r.P, r.Q);
  const std::vector<std::uint8_t> nothing(r.Q.cloud.points.size(), 0);
  TrackingResult t;
  EXPECT_NO_THROW(t = trackMotion(r.P, r.Q, c.minus, c.plus, Isometry3::Identity(), nothing, nothing))
      << "an empty target is a tracking failure (a status), not misuse";
  EXPECT_NE(t.status, TrackingStatus::kOk) << describe(t);
  EXPECT_TRUE(t.status == TrackingStatus::kNotConverged || t.status == TrackingStatus::kTooFewPoints) << describe(t);
}

TEST(Tracking, AModelSeenFromEverySideRegistersToAViewOfItsNearSide) {
  // A whole model (every face of a tall box, as after a full exploration) against a view of its top
  // and two sides, from 1 cm and 3 deg off: alignToView leaves out the faces turned away from the
  // camera. (Kept, they find no partner: the fitness here falls from 0.89 to 0.45, and under
  // min_fitness for a box seen end-on, where the tabletop explorations' relocalizations failed.)
  Scene scene = test::singleBoxScene({0.19, 0.07, 0.28});
  scene.objects[0].T_world_object = fromPose2({0.0, 0.05, 40.0 * kDeg}, 0.14);
  const Rendered r = renderMotion(scene, 0, scene.objects[0].T_world_object);
  const test::OrientedSamples model = test::surfaceSamples(makeBox({0.19, 0.07, 0.28}), 0.004, 5);
  const Eigen::Isometry3f T_camera_object = (r.camera.T_world_camera.inverse() * scene.objects[0].T_world_object).cast<float>();
  std::vector<Eigen::Vector3f> points, normals;
  for (size_t i = 0; i < model.points.size(); ++i) {
    points.push_back(T_camera_object * model.points[i]);
    normals.push_back(T_camera_object.linear() * model.normals[i]);
  }
  const Eigen::Vector3d up_camera = r.camera.T_world_camera.linear().transpose() * Vec3::UnitZ();
  Isometry3 start = Isometry3::Identity();
  start.linear() = Eigen::AngleAxisd(3.0 * kDeg, up_camera).toRotationMatrix();
  start.translation() = 0.01 * up_camera.unitOrthogonal();
  bool converged = false;
  const solvers::IcpResult fit = alignToView(points, normals, r.Q, aboveTable(r.Q, r.camera), start, {}, up_camera, converged);
  const Vec3 c = r.camera.T_world_camera.inverse() * scene.objects[0].T_world_object.translation();
  const double mm = (fit.T_target_source * c - c).norm() * 1e3;
  const double deg = Eigen::AngleAxisd(fit.T_target_source.linear()).angle() / kDeg;
  std::cout << "[ measured ] whole box model: fitness " << fit.fitness << ", error " << mm << " mm, " << deg << " deg\n";
  EXPECT_TRUE(converged);
  EXPECT_GT(fit.fitness, 0.8) << "of the points facing the camera";
  EXPECT_LE(mm, 1.0);
  EXPECT_LE(deg, 0.3);
}

TEST(Tracking, MisuseThrows) {
  const Scene scene = threeFaceBox();
  const Rendered r = renderMotion(scene, 0, pushed(scene.objects[0].T_world_object, 0.04, 0.0, 10.0));
  const ChangeSets c = computeChangeSets(r.P, r.Q);
  const auto run = [&](const TrackingSettings& s) {
    return trackMotion(r.P, r.Q, c.minus, c.plus, Isometry3::Identity(), {}, {}, s);
  };
  EXPECT_EQ(TrackingSettings{}.validate(), "");
  std::vector<TrackingSettings> bad(7);
  bad[0].min_points = 2;
  bad[1].min_fitness = 1.5;
  bad[2].coarse_distances.clear();
  bad[2].fine_distances.clear();
  bad[3].coarse_distances = {0.05, -0.01};
  bad[4].fine_distances = {0.0};
  bad[5].target_margin = -0.1;
  bad[6].icp.max_iterations = -1;
  for (size_t k = 0; k < bad.size(); ++k) {
    EXPECT_NE(bad[k].validate(), "") << k;
    EXPECT_THROW(run(bad[k]), std::invalid_argument) << k;
  }
  // Views of different sizes, missing normals, use masks of the wrong size, pixels outside the view.
  Observation small = r.Q;
  small.frame.depth = Image<float>(10, 10);
  EXPECT_THROW(trackMotion(r.P, small, c.minus, c.plus, Isometry3::Identity(), {}, {}), std::invalid_argument);
  Observation no_normals = r.Q;
  no_normals.normals.clear();
  EXPECT_THROW(trackMotion(r.P, no_normals, c.minus, c.plus, Isometry3::Identity(), {}, {}), std::invalid_argument);
  EXPECT_THROW(trackMotion(r.P, r.Q, c.minus, c.plus, Isometry3::Identity(), std::vector<std::uint8_t>(5, 1), {}),
               std::invalid_argument);
  EXPECT_THROW(trackMotion(r.P, r.Q, c.minus, c.plus, Isometry3::Identity(), {}, std::vector<std::uint8_t>(5, 1)),
               std::invalid_argument);
  std::vector<std::uint32_t> outside = c.minus;
  outside.push_back(static_cast<std::uint32_t>(r.P.cloud.points.size()));
  EXPECT_THROW(trackMotion(r.P, r.Q, outside, c.plus, Isometry3::Identity(), {}, {}), std::invalid_argument);
  // Only fine or only coarse stages are valid schedules.
  TrackingSettings fine_only;
  fine_only.coarse_distances.clear();
  EXPECT_EQ(fine_only.validate(), "");
  EXPECT_NO_THROW(run(fine_only));
}

}  // namespace
}  // namespace tactex::perception
