// The object model (thesis Sec. 3.2, Eq. 3.1-3.2): voxel deduplication, the pose chain
// T_camera_obj(n+1) = T_motion T_camera_obj(n), and C- / C+ of a rigid motion landing in one place.

#include <tactex/perception/object_model.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tactex::perception {
namespace {

using Points = std::vector<Eigen::Vector3f>;

constexpr double kVoxel = 0.002;

/// Points at voxel centres of a kVoxel grid on two faces of a 4 cm box standing 1 m in front of the
/// camera: far from voxel borders, so float rounding cannot move them to a neighbour voxel.
Points boxSurface(int from_row, int rows) {
  Points out;
  for (int a = from_row; a < from_row + rows; ++a)
    for (int b = 0; b < 20; ++b) {
      const float x = static_cast<float>((a + 0.5) * kVoxel), y = static_cast<float>((b + 0.5) * kVoxel);
      out.emplace_back(x, y, static_cast<float>(1.0 + 0.5 * kVoxel));   // front face
      out.emplace_back(x, static_cast<float>(0.5 * kVoxel), static_cast<float>(1.0 + (b + 1.5) * kVoxel));  // top face
    }
  return out;
}

Points transformed(const Isometry3& T, const Points& points) {
  Points out;
  for (const Eigen::Vector3f& p : points) out.push_back((T * p.cast<double>()).cast<float>());
  return out;
}

Isometry3 motion(double x, double y, double z, double yaw_deg, double pitch_deg = 0.0) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Vec3::UnitY()) *
                Eigen::AngleAxisd(pitch_deg * M_PI / 180.0, Vec3::UnitX()))
                   .toRotationMatrix();
  T.translation() = Vec3(x, y, z);
  return T;
}

double poseDistance(const Isometry3& a, const Isometry3& b) { return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff(); }

/// The largest distance from a model point to the nearest of `truth`.
double farthestFrom(const Points& model, const Points& truth) {
  double worst = 0.0;
  for (const Eigen::Vector3f& p : model) {
    double best = INFINITY;
    for (const Eigen::Vector3f& q : truth) best = std::min(best, static_cast<double>((p - q).norm()));
    worst = std::max(worst, best);
  }
  return worst;
}

ModelTransition transition(int from, const Isometry3& T, const Points& minus, const Points& plus, bool tracked = true) {
  ModelTransition t;
  t.from_state = from;
  t.T_motion = T;
  t.minus = minus;
  t.plus = plus;
  t.tracked = tracked;
  return t;
}

TEST(ObjectModel, ANewModelKnowsOnlyItsFirstStateAtIdentity) {
  const ObjectModel m("o3", 2);
  EXPECT_EQ(m.id(), "o3");
  EXPECT_EQ(m.firstState(), 2);
  EXPECT_EQ(m.lastState(), 2);
  EXPECT_TRUE(m.knowsState(2));
  EXPECT_FALSE(m.knowsState(1));
  EXPECT_FALSE(m.knowsState(3));
  EXPECT_EQ(m.size(), 0u);
  EXPECT_TRUE(m.movable);
  EXPECT_LT(poseDistance(m.T_camera_obj(2), Isometry3::Identity()), 1e-15);
  EXPECT_THROW(m.T_camera_obj(1), std::out_of_range);
  EXPECT_THROW(m.T_camera_obj(3), std::out_of_range);
  EXPECT_THROW(m.T_camera_obj(-1), std::out_of_range);
  EXPECT_THROW(ObjectModel("bad", -1), std::invalid_argument);
  ObjectModelSettings bad;
  bad.voxel = 0.0;
  EXPECT_THROW(ObjectModel("bad", 0, bad), std::invalid_argument);
}

TEST(ObjectModel, InsertingTheSamePointsTwiceKeepsTheSize) {
  ObjectModel m("o0", 0);
  const Points points = boxSurface(0, 10);
  m.insert(0, points, {}, {});
  const size_t once = m.size();
  EXPECT_EQ(once, points.size()) << "every point is in its own voxel";
  m.insert(0, points, {}, {});
  EXPECT_EQ(m.size(), once);
  for (size_t k = 0; k < m.size(); ++k) {
    EXPECT_EQ(m.weights()[k], 2u);
    EXPECT_LT((m.points()[k] - points[k]).norm(), 1e-6f);  // the mean of two equal points
  }
  // NaN points are skipped.
  m.insert(0, {Eigen::Vector3f(NAN, 0.0f, 1.0f), Eigen::Vector3f(0.0f, 0.0f, INFINITY)}, {}, {});
  EXPECT_EQ(m.size(), once);
  // Counts that differ from the points' are misuse.
  EXPECT_THROW(m.insert(0, points, Points(3, Eigen::Vector3f::UnitZ()), {}), std::invalid_argument);
  EXPECT_THROW(m.insert(0, points, {}, std::vector<Rgb8>(points.size() + 1)), std::invalid_argument);
  EXPECT_THROW(m.insert(1, points, {}, {}), std::out_of_range);  // a state it does not know
}

TEST(ObjectModel, PointsWithinOneVoxelMergeIntoTheirMean) {
  ObjectModel m("o0", 0);  // voxel 2 mm
  const Eigen::Vector3f a(0.0002f, 0.0003f, 1.0001f), b(0.0018f, 0.0011f, 1.0019f), c(0.0010f, 0.0016f, 1.0004f);
  const Eigen::Vector3f na = Eigen::Vector3f(0.0f, 0.0f, -1.0f), nb = Eigen::Vector3f(0.0f, -1.0f, -1.0f).normalized();
  m.insert(0, {a, b}, {na, nb}, {Rgb8{10, 20, 30}, Rgb8{30, 40, 51}});
  ASSERT_EQ(m.size(), 1u);
  EXPECT_LT((m.points()[0] - (a + b) / 2.0f).norm(), 1e-7f);
  EXPECT_EQ(m.weights()[0], 2u);
  EXPECT_LT((m.normals()[0] - (na + nb).normalized()).norm(), 1e-6f);
  EXPECT_EQ(m.colors()[0], (Rgb8{20, 30, 41}));  // 40.5 rounds up
  m.insert(0, {c}, {}, {});  // a third point without normal or colour: still the running mean ...
  ASSERT_EQ(m.size(), 1u);
  EXPECT_LT((m.points()[0] - (a + b + c) / 3.0f).norm(), 1e-7f);
  EXPECT_EQ(m.weights()[0], 3u);
  // ... of the positions, while the normal and the colour stay those of the points that had one
  // (a point without colour is not black).
  EXPECT_LT((m.normals()[0] - (na + nb).normalized()).norm(), 1e-6f);
  EXPECT_EQ(m.colors()[0], (Rgb8{20, 30, 41})) << "a colour-less point was averaged in as black";
  // The next voxel over is a new point; seen first without, then with a colour, it takes that colour.
  m.insert(0, {Eigen::Vector3f(0.0021f, 0.0003f, 1.0001f)}, {}, {});
  EXPECT_EQ(m.size(), 2u);
  EXPECT_TRUE(m.normals()[1].array().isNaN().all()) << "no normal given: NaN";
  m.insert(0, {Eigen::Vector3f(0.0023f, 0.0005f, 1.0003f)}, {}, {Rgb8{50, 60, 70}});
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m.colors()[1], (Rgb8{50, 60, 70}));
  // A coarser grid merges what a finer one keeps apart.
  ObjectModelSettings coarse;
  coarse.voxel = 0.01;
  ObjectModel big("o1", 0, coarse);
  big.insert(0, boxSurface(0, 4), {}, {});
  EXPECT_LT(big.size(), boxSurface(0, 4).size() / 10);
}

TEST(ObjectModel, TheTransitionMovesThePoseChainByTheMotion) {
  ObjectModel m("o0", 0);
  const Isometry3 T1 = motion(0.04, 0.0, 0.01, 10.0), T2 = motion(-0.02, 0.01, 0.03, -25.0, 5.0);
  m.addTransition(transition(0, T1, {}, {}), {}, {}, {}, {});
  EXPECT_EQ(m.lastState(), 1);
  EXPECT_LT(poseDistance(m.T_camera_obj(0), Isometry3::Identity()), 1e-15);
  EXPECT_LT(poseDistance(m.T_camera_obj(1), T1), 1e-12);
  m.addStillState();
  EXPECT_EQ(m.lastState(), 2);
  EXPECT_LT(poseDistance(m.T_camera_obj(2), T1), 1e-12) << "a still state repeats the pose";
  m.addTransition(transition(2, T2, {}, {}), {}, {}, {}, {});
  EXPECT_LT(poseDistance(m.T_camera_obj(3), T2 * T1), 1e-12) << "T_camera_obj(n+1) = T_motion T_camera_obj(n)";
  EXPECT_NE(poseDistance(m.T_camera_obj(3), T1 * T2), 0.0) << "(the order matters for these motions)";
  ASSERT_EQ(m.transitions().size(), 2u);
  EXPECT_EQ(m.transitions()[0].from_state, 0);
  EXPECT_EQ(m.transitions()[1].from_state, 2);
  EXPECT_LT(poseDistance(m.transitions()[1].T_motion, T2), 1e-15);
  EXPECT_THROW(m.T_camera_obj(4), std::out_of_range);
}

TEST(ObjectModel, CMinusThroughTheOldPoseAndCPlusThroughTheNewLandInOnePlace) {
  // The object's points X (obj_0 frame = the camera frame of state 0). Each transition's C- is part of
  // it as the old view saw it, C+ the same or other parts as the new view sees them.
  const Points front = boxSurface(0, 10), back = boxSurface(10, 10);
  Points all = front;
  all.insert(all.end(), back.begin(), back.end());
  const Isometry3 T1 = motion(0.04, 0.0, 0.01, 10.0), T2 = motion(-0.03, 0.0, 0.02, -15.0, 3.0);
  ObjectModel m("o0", 0);
  // 0 -> 1: C- and C+ of the same surface.
  m.addTransition(transition(0, T1, front, transformed(T1, front)), {}, {}, {}, {});
  EXPECT_EQ(m.size(), front.size()) << "C+ of the same points merges with C- in the model frame";
  for (const std::uint32_t w : m.weights()) EXPECT_EQ(w, 2u);
  EXPECT_LT(farthestFrom(m.points(), front), 1e-5);
  // 1 -> 2: C- seen at state 1 (camera frame: T1 X), C+ at state 2 (T2 T1 X); other surface parts.
  m.addTransition(transition(1, T2, transformed(T1, back), transformed(T2 * T1, back)), {}, {}, {}, {});
  EXPECT_EQ(m.size(), all.size());
  EXPECT_LT(farthestFrom(m.points(), all), 1e-5);
  EXPECT_LT(farthestFrom(all, m.points()), 1e-5);
  // Placed by the pose chain, the model is where the object stands in each state's camera frame.
  for (int s = 0; s <= 2; ++s) {
    const Isometry3 T_true = s == 0 ? Isometry3::Identity() : s == 1 ? T1 : T2 * T1;
    EXPECT_LT(farthestFrom(transformed(m.T_camera_obj(s), m.points()), transformed(T_true, all)), 1e-5) << "state " << s;
  }
  // Normals go into the model frame the same way.
  ObjectModel n("o1", 0);
  const Eigen::Vector3f normal = Eigen::Vector3f(0.3f, -0.2f, -1.0f).normalized();
  const Eigen::Vector3f moved_normal = (T1.linear() * normal.cast<double>()).cast<float>();
  n.addTransition(transition(0, T1, {front[0]}, transformed(T1, {front[0]})), {normal}, {moved_normal}, {}, {});
  ASSERT_EQ(n.size(), 1u);
  EXPECT_LT((n.normals()[0] - normal).norm(), 1e-5f);
}

TEST(ObjectModel, AWrongMotionPutsCPlusElsewhere) {
  // The counterpart of the test above (it could fail): C+ entered with a motion 5 cm off (along y,
  // beyond the 4 cm patch) does not merge with C-.
  const Points front = boxSurface(0, 10);
  const Isometry3 T1 = motion(0.04, 0.0, 0.01, 10.0);
  ObjectModel m("o0", 0);
  m.addTransition(transition(0, motion(0.04, 0.05, 0.01, 10.0), front, transformed(T1, front)), {}, {}, {}, {});
  EXPECT_EQ(m.size(), 2 * front.size());
  EXPECT_GT(farthestFrom(m.points(), front), 0.049);
}

TEST(ObjectModel, AnUntrackedTransitionMovesThePoseAndAddsOnlyCPlus) {
  // Header: "when the transition is not tracked, the pose chain moves by the best estimate and only
  // C+ enters" (C+ as seen in the new view agrees with the new pose whatever the estimate's error).
  const Points front = boxSurface(0, 5), back = boxSurface(10, 5);
  const Isometry3 T1 = motion(0.04, 0.0, 0.01, 10.0);
  ObjectModel m("o0", 0);
  m.addTransition(transition(0, T1, back, transformed(T1, front), false), {}, {}, {}, {});
  EXPECT_EQ(m.lastState(), 1);
  EXPECT_LT(poseDistance(m.T_camera_obj(1), T1), 1e-12);
  EXPECT_EQ(m.size(), front.size()) << "C+ only: C- (the back rows) must not enter";
  EXPECT_LT(farthestFrom(m.points(), front), 1e-5);
  ASSERT_EQ(m.transitions().size(), 1u);
  EXPECT_FALSE(m.transitions()[0].tracked);
  EXPECT_EQ(m.transitions()[0].minus.size(), back.size()) << "the change sets are kept for a later refinement";
  // A later tracked transition adds both of its sets where they belong.
  const Isometry3 T2 = motion(0.0, 0.0, 0.02, 5.0);
  m.addTransition(transition(1, T2, transformed(T1, back), transformed(T2 * T1, back)), {}, {}, {}, {});
  EXPECT_EQ(m.size(), front.size() + back.size());
  Points all = front;
  all.insert(all.end(), back.begin(), back.end());
  EXPECT_LT(farthestFrom(m.points(), all), 1e-5);
  EXPECT_LT(farthestFrom(all, m.points()), 1e-5);
}

TEST(ObjectModel, SplitOffMovesThePointsAndTheirChangeSetsIntoAModelWithTheSamePoseChain) {
  // Two patches 6 cm apart along x (two touching objects' surfaces seen as one model), moved by T1
  // with C- and C+ of both; the second patch is split off.
  Points a = boxSurface(0, 10), b = transformed(motion(0.06, 0.0, 0.0, 0.0), boxSurface(0, 10));
  Points both = a;
  both.insert(both.end(), b.begin(), b.end());
  const Isometry3 T1 = motion(0.04, 0.0, 0.01, 10.0);
  ObjectModel m("o0", 0);
  m.addTransition(transition(0, T1, both, transformed(T1, both)), {}, {}, {}, {});
  m.addStillState();
  ASSERT_EQ(m.size(), both.size());
  std::vector<bool> take(m.size());
  for (size_t i = 0; i < m.size(); ++i) take[i] = m.points()[i].x() > 0.04f;  // patch b
  ObjectModel other = m.splitOff(take, "o1");
  EXPECT_EQ(other.id(), "o1");
  EXPECT_EQ(m.size(), a.size());
  EXPECT_EQ(other.size(), b.size());
  EXPECT_LT(farthestFrom(m.points(), a), 1e-5);
  EXPECT_LT(farthestFrom(other.points(), b), 1e-5);
  EXPECT_EQ(other.firstState(), 0);
  EXPECT_EQ(other.lastState(), 2);
  for (int s = 0; s <= 2; ++s) EXPECT_LT(poseDistance(other.T_camera_obj(s), m.T_camera_obj(s)), 1e-15) << s;
  ASSERT_EQ(other.transitions().size(), 1u);
  EXPECT_EQ(m.transitions()[0].minus.size(), a.size()) << "each part keeps the change-set points nearer to it";
  EXPECT_EQ(other.transitions()[0].minus.size(), b.size());
  EXPECT_EQ(other.transitions()[0].plus.size(), b.size());
  EXPECT_LT(farthestFrom(other.transitions()[0].minus, b), 1e-5);
  // Inserting into a part after the split still deduplicates on its own voxels.
  other.insert(2, transformed(T1, b), {}, {});
  EXPECT_EQ(other.size(), b.size());
  EXPECT_THROW(m.splitOff(std::vector<bool>(3, true), "o2"), std::invalid_argument);
}

TEST(ObjectModel, StillStatesAndTransitionsFromTheWrongStateThrow) {
  ObjectModel m("o0", 0);
  m.addStillState();
  m.addStillState();
  EXPECT_EQ(m.lastState(), 2);
  for (int s = 0; s <= 2; ++s) EXPECT_LT(poseDistance(m.T_camera_obj(s), Isometry3::Identity()), 1e-15);
  EXPECT_EQ(m.size(), 0u);
  EXPECT_TRUE(m.transitions().empty());
  const Isometry3 T = motion(0.01, 0.0, 0.0, 3.0);
  EXPECT_THROW(m.addTransition(transition(1, T, {}, {}), {}, {}, {}, {}), std::invalid_argument);
  EXPECT_THROW(m.addTransition(transition(3, T, {}, {}), {}, {}, {}, {}), std::invalid_argument);
  EXPECT_EQ(m.lastState(), 2) << "a refused transition changes nothing";
  EXPECT_TRUE(m.transitions().empty());
  m.addTransition(transition(2, T, {}, {}), {}, {}, {}, {});
  EXPECT_EQ(m.lastState(), 3);
  // A model first seen at state 4 counts from there.
  ObjectModel late("o1", 4);
  EXPECT_THROW(late.addTransition(transition(0, T, {}, {}), {}, {}, {}, {}), std::invalid_argument);
  late.addTransition(transition(4, T, {}, {}), {}, {}, {}, {});
  EXPECT_LT(poseDistance(late.T_camera_obj(5), T), 1e-12);
  EXPECT_THROW(late.T_camera_obj(3), std::out_of_range);
}

}  // namespace
}  // namespace tactex::perception
