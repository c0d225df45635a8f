// Multi-view refinement against ground truth: views of the canonical block-with-post object seen
// from known poses (exact surface samples, so the true poses are an exact minimum).

#include <tactex/solvers/multiview_refinement.hpp>

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

namespace tactex {
namespace {

using solvers::MultiViewSettings;
using solvers::RefinementStatus;
using solvers::RefinementView;
using solvers::refineMultiView;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Isometry3 pose(double angle_deg, const Vec3& axis, const Vec3& t) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(angle_deg * kDeg, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

double rotationErrorDeg(const Isometry3& a, const Isometry3& b) { return rotationAngle(a.linear(), b.linear()) / kDeg; }

/// The object's samples (world frame = object frame) as view `T_world_view` sees them: in the view's
/// frame, only the faces turned towards a sensor at the view's origin when `visible_only`.
RefinementView viewOf(const test::OrientedSamples& object, const Isometry3& T_world_view, bool visible_only) {
  const Eigen::Isometry3f T_view_world = T_world_view.inverse().cast<float>();
  const Eigen::Vector3f sensor = T_world_view.translation().cast<float>();
  RefinementView v;
  for (size_t k = 0; k < object.points.size(); ++k) {
    if (visible_only && !(object.normals[k].dot(sensor - object.points[k]) > 0.0f)) continue;
    v.points.push_back(T_view_world * object.points[k]);
    v.normals.push_back(T_view_world.linear() * object.normals[k]);
  }
  return v;
}

const test::OrientedSamples& object() {
  static const test::OrientedSamples samples = test::surfaceSamples(test::blockWithPost(), 0.003, 7);
  return samples;
}

TEST(MultiViewRefinement, TwoViewsWithAKnownMotionAreRecoveredExactly) {
  const Isometry3 T_w_0 = Isometry3::Identity();
  const Isometry3 T_w_1 = pose(20.0, Vec3(0.3, 1.0, 0.2), Vec3(0.02, -0.01, 0.03));
  const std::vector<RefinementView> views = {viewOf(object(), T_w_0, false), viewOf(object(), T_w_1, false)};
  // Start 2 degrees and 3 mm off.
  const Isometry3 start = pose(2.0, Vec3(1.0, -0.5, 0.3), Vec3(0.002, -0.002, 0.001)) * T_w_1;
  const solvers::MultiViewResult r = refineMultiView(views, {T_w_0, start});
  ASSERT_EQ(r.status, RefinementStatus::kOk) << toString(r.status);
  EXPECT_LT(rotationErrorDeg(r.T_world_view[1], T_w_1), 1e-5);
  EXPECT_LT((r.T_world_view[1].translation() - T_w_1.translation()).norm(), 1e-7);
  EXPECT_TRUE(r.T_world_view[0].isApprox(T_w_0, 0.0)) << "the fixed view moved";
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_GT(r.pairs[0].rmse_initial, 1e-4);
  EXPECT_LT(r.pairs[0].rmse_final, 1e-7);
  EXPECT_LT(r.final_cost, r.initial_cost);
}

TEST(MultiViewRefinement, ALoopOfViewsWithInjectedDriftIsClosed) {
  // Eight sensors around the object (45 degrees apart, looking down on it from 30 cm), each seeing
  // only the faces turned towards it; the sequential chain adds 0.6 deg and 0.8 mm of drift per step.
  constexpr int kViews = 8;
  std::vector<Isometry3> truth;
  std::vector<RefinementView> views;
  for (int k = 0; k < kViews; ++k) {
    const double a = (20.0 + 45.0 * k) * kDeg;  // never face-on: every view sees two vertical faces and the top
    const Vec3 eye(0.3 * std::cos(a), 0.3 * std::sin(a), 0.2);
    const Vec3 forward = (-eye).normalized();
    const Vec3 right = forward.cross(Vec3::UnitZ()).normalized();
    Isometry3 T = Isometry3::Identity();
    T.linear() << right, forward.cross(right), forward;  // x right, y down, z forward (right-handed)
    T.translation() = eye;
    truth.push_back(T);
    views.push_back(viewOf(object(), T, true));
  }
  const Isometry3 drift = pose(0.6, Vec3(0.2, 1.0, -0.4), Vec3(0.0008, -0.0003, 0.0002));
  std::vector<Isometry3> chain = {truth[0]};
  std::vector<solvers::RelativePosePrior> priors;
  for (int k = 1; k < kViews; ++k) {
    const Isometry3 T_prev_k = drift * (truth[static_cast<size_t>(k - 1)].inverse() * truth[static_cast<size_t>(k)]);
    chain.push_back(chain.back() * T_prev_k);
    solvers::RelativePosePrior p;
    p.a = k - 1, p.b = k, p.T_a_b = T_prev_k;
    p.information.diagonal() << Vec3::Constant(1.0 / std::pow(1.0 * kDeg, 2)), Vec3::Constant(1.0 / std::pow(0.002, 2));
    priors.push_back(p);
  }
  const double before_deg = rotationErrorDeg(chain.back(), truth.back());
  const double before_m = (chain.back().translation() - truth.back().translation()).norm();
  ASSERT_GT(before_deg, 2.0);

  MultiViewSettings settings;
  settings.max_correspondence_distance = 0.01;  // the chain's end is ~1 cm off
  const solvers::MultiViewResult r = refineMultiView(views, chain, priors, settings);
  ASSERT_TRUE(r.status == RefinementStatus::kOk || r.status == RefinementStatus::kNotConverged) << toString(r.status);
  bool closes_loop = false;
  for (const solvers::PairReport& p : r.pairs) closes_loop = closes_loop || (p.i == 0 && p.j == kViews - 1);
  EXPECT_TRUE(closes_loop) << "the last view was not paired with the first";
  const double after_deg = rotationErrorDeg(r.T_world_view.back(), truth.back());
  const double after_m = (r.T_world_view.back().translation() - truth.back().translation()).norm();
  std::printf("loop: last view %.3f deg / %.2f mm before, %.4f deg / %.3f mm after (%d outer iterations, %.2f s)\n", before_deg, 1e3 * before_m, after_deg, 1e3 * after_m, r.outer_iterations, r.seconds);
  EXPECT_LT(after_deg, before_deg / 3.0) << before_deg << " -> " << after_deg << " deg";
  EXPECT_LT(after_m, before_m / 3.0) << before_m << " -> " << after_m << " m";
  for (int k = 1; k < kViews; ++k) {
    const double chain_deg = rotationErrorDeg(chain[static_cast<size_t>(k)], truth[static_cast<size_t>(k)]);
    EXPECT_LT(rotationErrorDeg(r.T_world_view[static_cast<size_t>(k)], truth[static_cast<size_t>(k)]), std::max(0.3, chain_deg / 3.0))
        << "view " << k;
  }
}

TEST(MultiViewRefinement, PriorsAloneGiveTheMeasuredRelativePoses) {
  // No points: only the priors tie the views, and the answer is their chain.
  const std::vector<RefinementView> views(3);
  const Isometry3 T_01 = pose(30.0, Vec3(0.0, 0.0, 1.0), Vec3(0.1, 0.0, 0.0));
  const Isometry3 T_12 = pose(-15.0, Vec3(1.0, 1.0, 0.0), Vec3(0.0, 0.05, 0.02));
  std::vector<solvers::RelativePosePrior> priors(2);
  priors[0].a = 0, priors[0].b = 1, priors[0].T_a_b = T_01;
  priors[1].a = 1, priors[1].b = 2, priors[1].T_a_b = T_12;
  const Isometry3 T_w_0 = pose(10.0, Vec3(0.0, 1.0, 0.0), Vec3(1.0, 2.0, 3.0));
  const solvers::MultiViewResult r = refineMultiView(views, {T_w_0, T_w_0, T_w_0}, priors);
  ASSERT_EQ(r.status, RefinementStatus::kOk) << toString(r.status);
  EXPECT_TRUE(r.T_world_view[1].isApprox(T_w_0 * T_01, 1e-9));
  EXPECT_TRUE(r.T_world_view[2].isApprox(T_w_0 * T_01 * T_12, 1e-9));
  EXPECT_TRUE(r.pairs.empty());
}

TEST(MultiViewRefinement, AViewThatOverlapsNothingIsReportedDisconnectedAndKeepsItsPose) {
  const Isometry3 T_w_1 = pose(10.0, Vec3(0.0, 0.0, 1.0), Vec3(0.01, 0.0, 0.0));
  const Isometry3 T_w_far = pose(0.0, Vec3::UnitZ(), Vec3(1.0, 0.0, 0.0));
  std::vector<RefinementView> views = {viewOf(object(), Isometry3::Identity(), false), viewOf(object(), T_w_1, false),
                                       viewOf(object(), T_w_far, false)};
  const Isometry3 start_1 = pose(1.0, Vec3::UnitX(), Vec3(0.001, 0.0, 0.0)) * T_w_1;
  const Isometry3 start_far = T_w_far * pose(0.0, Vec3::UnitZ(), Vec3(0.5, 0.0, 0.0));  // wrong by 0.5 m: no overlap
  const solvers::MultiViewResult r = refineMultiView(views, {Isometry3::Identity(), start_1, start_far});
  EXPECT_EQ(r.status, RefinementStatus::kDisconnected);
  ASSERT_EQ(r.connected.size(), 3u);
  EXPECT_TRUE(r.connected[0] && r.connected[1]);
  EXPECT_FALSE(r.connected[2]);
  EXPECT_TRUE(r.T_world_view[2].isApprox(start_far, 0.0));
  EXPECT_LT(rotationErrorDeg(r.T_world_view[1], T_w_1), 1e-4);
}

// pairResiduals scores a pose set without solving: zero at the true poses of exact samples, the
// refinement's own figure at its result, larger off the truth; pooledRmse weighs pairs by matches.
TEST(MultiViewRefinement, PairResidualsScoreAPoseSetWithoutSolving) {
  const Isometry3 T_w_0 = Isometry3::Identity();
  const Isometry3 T_w_1 = pose(20.0, Vec3(0.3, 1.0, 0.2), Vec3(0.02, -0.01, 0.03));
  const std::vector<RefinementView> views = {viewOf(object(), T_w_0, false), viewOf(object(), T_w_1, false)};
  const std::vector<solvers::PairReport> at_truth = solvers::pairResiduals(views, {T_w_0, T_w_1});
  ASSERT_EQ(at_truth.size(), 1u);
  EXPECT_GT(at_truth[0].correspondences, 500u);
  EXPECT_LT(at_truth[0].rmse_final, 1e-6);
  const Isometry3 off = pose(0.5, Vec3(1.0, -0.5, 0.3), Vec3(0.0005, 0.0, 0.0)) * T_w_1;
  const std::vector<solvers::PairReport> at_off = solvers::pairResiduals(views, {T_w_0, off});
  ASSERT_EQ(at_off.size(), 1u);
  EXPECT_GT(at_off[0].rmse_final, 1e-4);
  const solvers::MultiViewResult r = refineMultiView(views, {T_w_0, off});
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_NEAR(solvers::pairResiduals(views, r.T_world_view)[0].rmse_final, r.pairs[0].rmse_final, 1e-9);
  // Pooled: sqrt((n1 r1^2 + n2 r2^2) / (n1 + n2)).
  solvers::PairReport a, b;
  a.correspondences = 100, a.rmse_final = 0.001;
  b.correspondences = 300, b.rmse_final = 0.002;
  EXPECT_NEAR(solvers::pooledRmse({a, b}), std::sqrt((100 * 1e-6 + 300 * 4e-6) / 400.0), 1e-12);
  EXPECT_EQ(solvers::pooledRmse({}), 0.0);
  EXPECT_THROW(solvers::pairResiduals(views, {T_w_0}), std::invalid_argument);  // one pose for two views
}

TEST(MultiViewRefinement, MisuseThrows) {
  const std::vector<RefinementView> views(2);
  EXPECT_THROW(refineMultiView(views, {Isometry3::Identity()}), std::invalid_argument);  // one pose for two views
  std::vector<solvers::RelativePosePrior> bad(1);
  bad[0].a = 0, bad[0].b = 5;
  EXPECT_THROW(refineMultiView(views, {Isometry3::Identity(), Isometry3::Identity()}, bad), std::invalid_argument);
  MultiViewSettings settings;
  settings.max_correspondence_distance = -1.0;
  EXPECT_THROW(refineMultiView(views, {Isometry3::Identity(), Isometry3::Identity()}, {}, settings), std::invalid_argument);
  RefinementView mismatched;
  mismatched.points.resize(3, Eigen::Vector3f::Zero());
  EXPECT_THROW(refineMultiView({mismatched, mismatched}, {Isometry3::Identity(), Isometry3::Identity()}), std::invalid_argument);
}

}  // namespace
}  // namespace tactex
