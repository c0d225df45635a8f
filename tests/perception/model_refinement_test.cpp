// Multi-view refinement of a tracked object's poses (refinement issue) over rendered states: a box
// pushed round a loop that ends where it started. With a known drift injected into every tracked
// motion, the refinement closes the loop (the error at the last state drops by >= 3x); without it,
// refined poses are no worse than the tracker's. Rebuilding a model from its own chain reproduces it.

#include <tactex/perception/model_refinement.hpp>
#include <tactex/perception/scene_tracker.hpp>
#include <tactex_test/fixtures.hpp>

#include "rendered_world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

namespace tactex::perception {
namespace {

constexpr int kPushes = 12;

/// A rendered world and the tracker that followed it, tracked once per test binary (rendering and
/// tracking take seconds).
struct TrackedRun {
  std::unique_ptr<World> world;
  std::unique_ptr<SceneTracker> tracker;
};

/// The box pushed round a loop: 30 deg turns and 1 cm steps along a circle, kPushes of them, so that
/// the last state is the first.
const TrackedRun& loopRun() {
  static const TrackedRun run = [] {
    TrackedRun r;
    Scene scene = test::singleBoxScene(Eigen::Vector3d(0.10, 0.07, 0.06));
    scene.objects[0].T_world_object = fromPose2({0.0, 0.0, 20.0 * kDeg}, 0.03);
    r.world = std::make_unique<World>(scene, 5);
    r.tracker = std::make_unique<SceneTracker>(r.world->camera());
    r.tracker->start(r.world->observe());
    for (int k = 0; k < kPushes; ++k) {
      const double heading = 2.0 * M_PI * k / kPushes;
      r.world->push(0, 0.01 * std::cos(heading), 0.01 * std::sin(heading), 360.0 / kPushes);
      r.tracker->step(r.world->observe());
    }
    return r;
  }();
  return run;
}

/// The error of a pose chain at state s: its motion from state 0 against the true one, at the box's
/// centre where it stood in state 0.
Error chainError(const std::vector<Isometry3>& T_camera_obj, int s) {
  const World& w = *loopRun().world;
  return poseError(T_camera_obj[static_cast<size_t>(s)] * T_camera_obj[0].inverse(), w.cameraMotion(0, s, 0), w.centroidCamera(0, 0));
}

double medianRotation(const std::vector<Isometry3>& chain) {
  std::vector<double> e;
  for (int s = 1; s < static_cast<int>(chain.size()); ++s) e.push_back(chainError(chain, s).deg);
  std::nth_element(e.begin(), e.begin() + static_cast<long>(e.size() / 2), e.end());
  return e[e.size() / 2];
}

const ObjectModel& loopModel() {
  const SceneTracker& tracker = *loopRun().tracker;
  EXPECT_EQ(tracker.models().size(), 1u);
  return tracker.models().front();
}

/// The views SceneTracker::refineModel gives the refinement: the model's surface in every state.
std::vector<Image<std::uint8_t>> surfaceMasks(const ObjectModel& m) {
  std::vector<Image<std::uint8_t>> masks;
  for (int s = 0; s <= m.lastState(); ++s) masks.push_back(loopRun().tracker->surfaceMask(m, s, ModelRefinementSettings{}.mask_depth_tolerance));
  return masks;
}

TEST(ModelRefinement, TheLoopIsTrackedThroughout) {
  const ObjectModel& m = loopModel();
  ASSERT_EQ(m.transitions().size(), static_cast<size_t>(kPushes));
  for (const ModelTransition& t : m.transitions()) {
    EXPECT_TRUE(t.tracked) << "transition from state " << t.from_state;
    EXPECT_GT(t.information.trace(), 0.0) << "the tracking ICP's information is kept";
  }
}

/// The known drift of the loop test: every tracked motion turned by a further 0.5 deg about the
/// table's normal through the box and shifted 1 mm sideways, as a biased tracker would.
ObjectModel drifted(const ObjectModel& m) {
  const SceneTracker& tracker = *loopRun().tracker;
  const Vec3 c = loopRun().world->centroidCamera(0, 0);
  Isometry3 D = Isometry3::Identity();
  D.linear() = Eigen::AngleAxisd(0.5 * kDeg, tracker.plane().plane.normal).toRotationMatrix();
  D.translation() = c - D.linear() * c + Vec3(0.001, 0.0, 0.0);
  std::vector<Isometry3> chain{Isometry3::Identity()};
  for (int s = 0; s < m.lastState(); ++s) chain.push_back(D * m.T_camera_obj(s + 1) * m.T_camera_obj(s).inverse() * chain.back());
  return rebuildModel(m, chain, tracker.observations());
}

TEST(ModelRefinement, WithChangeSetsAloneAnInjectedDriftIsReduced) {
  const SceneTracker& tracker = *loopRun().tracker;
  const ObjectModel drifting = drifted(loopModel());
  const ModelRefinementResult r = refineModelPoses(drifting, tracker.observations());
  ASSERT_EQ(r.status, ModelRefinementStatus::kOk) << solvers::toString(r.multiview.status);
  const Error before = chainError(r.T_camera_obj_sequential, kPushes), after = chainError(r.T_camera_obj_refined, kPushes);
  std::cout << "[ measured ] change sets alone, injected drift: last state " << before.deg << " deg / " << before.mm << " mm sequential, "
            << after.deg << " deg / " << after.mm << " mm refined; median rotation error " << medianRotation(r.T_camera_obj_sequential)
            << " -> " << medianRotation(r.T_camera_obj_refined) << " deg; first view " << r.view_points.front() << " points, "
            << r.seconds << " s\n";
  EXPECT_LE(after.deg, before.deg / 2.0);
}

TEST(ModelRefinement, AnInjectedDriftIsClosedByTheLoop) {
  const SceneTracker& tracker = *loopRun().tracker;
  const ObjectModel drifting = drifted(loopModel());
  const std::vector<Image<std::uint8_t>> masks = surfaceMasks(drifting);
  const ModelRefinementResult r = refineModelPoses(drifting, tracker.observations(), {}, &masks);
  ASSERT_EQ(r.status, ModelRefinementStatus::kOk) << solvers::toString(r.multiview.status);
  EXPECT_EQ(r.view_states.size(), static_cast<size_t>(kPushes + 1));
  EXPECT_EQ(r.priors, kPushes);
  const Error before = chainError(r.T_camera_obj_sequential, kPushes), after = chainError(r.T_camera_obj_refined, kPushes);
  std::cout << "[ measured ] injected drift 0.5 deg + 1 mm per push: last state " << before.deg << " deg / " << before.mm
            << " mm sequential, " << after.deg << " deg / " << after.mm << " mm refined; median rotation error "
            << medianRotation(r.T_camera_obj_sequential) << " -> " << medianRotation(r.T_camera_obj_refined) << " deg; "
            << r.multiview.pairs.size() << " overlapping pairs, " << r.multiview.outer_iterations << " outer / "
            << r.multiview.solver_iterations << " solver iterations, " << r.seconds << " s\n";
  EXPECT_GE(before.deg, 4.0) << "the drift is there before";
  EXPECT_LE(after.deg, before.deg / 3.0);
  EXPECT_LE(after.mm, before.mm / 3.0);
  EXPECT_LT(medianRotation(r.T_camera_obj_refined), medianRotation(r.T_camera_obj_sequential));
  // Loop closure: the last view is paired with the first.
  bool closed = false;
  for (const solvers::PairReport& p : r.multiview.pairs) closed = closed || (p.i == 0 && p.j == kPushes);
  EXPECT_TRUE(closed);
}

TEST(ModelRefinement, RefinedPosesAreNoWorseThanTheTrackersOwn) {
  const SceneTracker& tracker = *loopRun().tracker;
  const std::vector<Image<std::uint8_t>> masks = surfaceMasks(loopModel());
  const ModelRefinementResult r = refineModelPoses(loopModel(), tracker.observations(), {}, &masks);
  ASSERT_EQ(r.status, ModelRefinementStatus::kOk);
  const Error before = chainError(r.T_camera_obj_sequential, kPushes), after = chainError(r.T_camera_obj_refined, kPushes);
  const double median_before = medianRotation(r.T_camera_obj_sequential), median_after = medianRotation(r.T_camera_obj_refined);
  std::cout << "[ measured ] the tracker's own chain: last state " << before.deg << " deg / " << before.mm << " mm sequential, "
            << after.deg << " deg / " << after.mm << " mm refined; median rotation error " << median_before << " -> " << median_after
            << " deg, " << r.seconds << " s\n";
  EXPECT_LE(after.deg, std::max(before.deg, 0.3));
  EXPECT_LE(after.mm, std::max(before.mm, 1.0));
  EXPECT_LE(median_after, std::max(median_before, 0.3));
}

TEST(ModelRefinement, TheTrackerRebuildsTheModelFromTheRefinedPoses) {
  SceneTracker tracker = *loopRun().tracker;  // a copy: the loop is shared by the tests
  const std::string id = tracker.models().front().id();
  const ModelRefinementResult r = tracker.refineModel(id);
  ASSERT_EQ(r.status, ModelRefinementStatus::kOk);
  const ObjectModel& m = tracker.models().front();
  EXPECT_EQ(m.id(), id);
  EXPECT_EQ(m.transitions().size(), static_cast<size_t>(kPushes));
  for (int s = 0; s <= m.lastState(); ++s)
    EXPECT_TRUE(m.T_camera_obj(s).isApprox(r.T_camera_obj_refined[static_cast<size_t>(s)] * r.T_camera_obj_refined[0].inverse(), 1e-9));
  // The rebuilt model is as large as the tracked one or tighter (fewer voxels where images now agree).
  EXPECT_LE(m.size(), loopModel().size() * 11 / 10);
  EXPECT_GE(m.size(), loopModel().size() / 2);
}

TEST(ModelRefinement, RebuildingFromTheModelsOwnChainReproducesIt) {
  const SceneTracker& tracker = *loopRun().tracker;
  const ObjectModel& m = loopModel();
  std::vector<Isometry3> chain;
  for (int s = 0; s <= m.lastState(); ++s) chain.push_back(m.T_camera_obj(s));
  const ObjectModel again = rebuildModel(m, chain, tracker.observations());
  EXPECT_EQ(again.id(), m.id());
  EXPECT_EQ(again.lastState(), m.lastState());
  EXPECT_EQ(again.segments(), m.segments());
  ASSERT_EQ(again.size(), m.size());
  for (size_t i = 0; i < m.size(); ++i) ASSERT_LT((again.points()[i] - m.points()[i]).norm(), 1e-6f);
  for (int s = 0; s <= m.lastState(); ++s) EXPECT_TRUE(again.T_camera_obj(s).isApprox(m.T_camera_obj(s), 1e-9));
}

/// The mug turned 25 deg and moved 1 cm per push, 8 pushes, its handle in view: as on the tabletop,
/// where a relocalization took the mug 65-70 deg the wrong way round and every later pose carried it.
const TrackedRun& mugRun() {
  static const TrackedRun run = [] {
    TrackedRun r;
    r.world = std::make_unique<World>(test::singleMugScene(0.04, 0.10, 0.0, 0.02, 60.0 * kDeg), 7);
    r.tracker = std::make_unique<SceneTracker>(r.world->camera());
    r.tracker->start(r.world->observe());
    for (int k = 0; k < 8; ++k) {
      r.world->push(0, k % 2 ? 0.01 : -0.01, 0.0, k < 4 ? 25.0 : -25.0);
      r.tracker->step(r.world->observe());
    }
    return r;
  }();
  return run;
}

TEST(ModelRefinement, AMugTakenTheWrongWayRoundAtOneLinkIsTurnedBack) {
  const TrackedRun& run = mugRun();
  ASSERT_EQ(run.tracker->models().size(), 1u);
  const ObjectModel& m = run.tracker->models().front();
  ASSERT_EQ(m.lastState(), 8);
  const Vec3 up = run.tracker->plane().plane.normal;
  const auto error = [&](const std::vector<Isometry3>& chain, int s) {
    return poseError(chain[static_cast<size_t>(s)] * chain[0].inverse(), run.world->cameraMotion(0, s, 0), run.world->centroidCamera(0, 0));
  };
  // Transition 3 -> 4 taken 65 deg the wrong way: about the vertical through the mug in state 4.
  Isometry3 D = Isometry3::Identity();
  D.linear() = Eigen::AngleAxisd(65.0 * kDeg, up).toRotationMatrix();
  const Vec3 c = run.world->centroidCamera(4, 0);
  D.translation() = c - D.linear() * c;
  std::vector<Isometry3> chain{Isometry3::Identity()};
  for (int s = 0; s < m.lastState(); ++s)
    chain.push_back((s == 3 ? D : Isometry3::Identity()) * m.T_camera_obj(s + 1) * m.T_camera_obj(s).inverse() * chain.back());
  const ObjectModel wrong = rebuildModel(m, chain, run.tracker->observations());
  std::vector<Image<std::uint8_t>> masks;
  for (int s = 0; s <= wrong.lastState(); ++s)
    masks.push_back(run.tracker->surfaceMask(wrong, s, ModelRefinementSettings{}.mask_depth_tolerance));

  ModelRefinementSettings settings;
  settings.turn_search.every_link = true;  // the tracker did not mark this link: it was made wrong here
  const ModelRefinementResult r = refineModelPoses(wrong, run.tracker->observations(), settings, &masks, up);
  ASSERT_EQ(r.status, ModelRefinementStatus::kOk);
  ASSERT_EQ(r.turn_searches.size(), 8u);
  for (const LinkTurnSearch& l : r.turn_searches) {
    std::cout << "[ measured ] link to state " << l.state << ": corrected " << l.search.corrected << " by " << l.search.turn_deg
              << " deg, clashes " << l.search.clashes_before << " -> " << l.search.clashes_after << ", agreement "
              << l.search.agreement_before << " -> " << l.search.agreement_after << "\n";
    EXPECT_EQ(l.search.corrected, l.state == 4) << l.state;
  }
  const Error before = error(r.T_camera_obj_sequential, 8), after = error(r.T_camera_obj_refined, 8);
  std::cout << "[ measured ] mug with a wrong turn of 65 deg at 3 -> 4: last state " << before.deg << " deg sequential, " << after.deg
            << " deg refined, " << r.seconds << " s\n";
  EXPECT_GE(before.deg, 50.0);
  EXPECT_LE(after.deg, 5.0);

  // Without the search the local solve keeps the wrong turn; with it and no support normal, too.
  settings.turn_search.enabled = false;
  const ModelRefinementResult off = refineModelPoses(wrong, run.tracker->observations(), settings, &masks, up);
  EXPECT_TRUE(off.turn_searches.empty());
  EXPECT_GE(error(off.T_camera_obj_refined, 8).deg, 30.0);
  settings.turn_search.enabled = true;
  EXPECT_TRUE(refineModelPoses(wrong, run.tracker->observations(), settings, &masks).turn_searches.empty());
  // By default only relocalized and untracked links are searched: none here.
  EXPECT_TRUE(refineModelPoses(wrong, run.tracker->observations(), {}, &masks, up).turn_searches.empty());
}

TEST(ModelRefinement, AModelThatNeverMovedHasTooFewViews) {
  ObjectModel still("o0", 0);
  still.addStillState();
  const std::vector<Observation> views(2);
  const ModelRefinementResult r = refineModelPoses(still, views);
  EXPECT_EQ(r.status, ModelRefinementStatus::kTooFewViews);
  ASSERT_EQ(r.T_camera_obj_refined.size(), 2u);
  EXPECT_TRUE(r.T_camera_obj_refined[1].isApprox(Isometry3::Identity()));
}

TEST(ModelRefinement, MisuseThrows) {
  const ObjectModel& m = loopModel();
  const std::vector<Observation> too_few(3);
  EXPECT_THROW(refineModelPoses(m, too_few), std::invalid_argument);
  EXPECT_THROW(rebuildModel(m, {Isometry3::Identity()}, loopRun().tracker->observations()), std::invalid_argument);
  ModelRefinementSettings bad;
  bad.prior_sigma = 0.0;
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_THROW(refineModelPoses(m, loopRun().tracker->observations(), bad), std::invalid_argument);
  SceneTracker tracker(loopRun().world->camera());
  EXPECT_THROW(tracker.refineModel("nope"), std::out_of_range);
}

}  // namespace
}  // namespace tactex::perception
