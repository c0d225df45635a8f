// A capture played back through the sensor and manipulator interfaces, and the depth quantisation
// that makes a live run and its replay see the same numbers.

#include <tactex/models/action_io.hpp>
#include <tactex/models/capture.hpp>
#include <tactex/models/capture_replay.hpp>
#include <tactex/models/error.hpp>
#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

namespace tactex {
namespace {

PushAction push(double x) {
  PushAction a;
  a.type = PushAction::Type::kTranslate;
  a.contact = {x, 0.0};
  a.direction = {1.0, 0.0};
  a.distance = 0.05;
  return a;
}

TEST(QuantizeDepth, GivesWhatTheCaptureReadsBackAndIsIdempotent) {
  RgbdFrame f = test::flatFrame(test::tinyIntrinsics(), 0.8123456f);
  f.depth(1, 1) = 70.0f;                          // beyond 16 bits of millimetres: no measurement
  f.status(2, 1) = DepthStatus::kShadow;          // not valid: no measurement
  const std::string folder = test::scratchFolder("quantize") + "/cap";
  {
    CaptureWriter writer(folder, test::tinyIntrinsics(), std::nullopt);
    writer.addFrame(f, 0);
    writer.commit();
  }
  const RgbdFrame read = loadFrame(readCapture(folder), 0);
  RgbdFrame q = f;
  quantizeDepth(q, 0.001);
  for (size_t i = 0; i < q.depth.size(); ++i) {
    EXPECT_EQ(q.depth.data[i], read.depth.data[i]) << i;
    EXPECT_EQ(q.status.data[i], read.status.data[i]) << i;
  }
  EXPECT_EQ(q.status(1, 1), DepthStatus::kNoMeasurement);
  EXPECT_EQ(q.status(2, 1), DepthStatus::kNoMeasurement);
  RgbdFrame twice = q;
  quantizeDepth(twice, 0.001);
  EXPECT_EQ(twice.depth.data, q.depth.data);
  EXPECT_THROW(quantizeDepth(q, 0.0), std::invalid_argument);
}

TEST(CaptureReplay, SensesTheRecordedStatesAndReturnsTheRecordedPushes) {
  const std::string folder = test::scratchFolder("replay") + "/cap";
  {
    CaptureWriter writer(folder, test::tinyIntrinsics(), Isometry3::Identity());
    for (int state = 0; state < 2; ++state)
      for (int k = 0; k < 2; ++k) writer.addFrame(test::flatFrame(test::tinyIntrinsics(), 0.8f + 0.1f * static_cast<float>(state)), state);
    PushAction done = push(0.1);
    done.executed = true;
    done.status = PushStatus::kBlocked;
    done.landed = true;
    writer.addAction(toCaptureAction(done, 0));
    writer.commit();
  }
  RobotSpec robot;
  robot.reach_max = 0.7;
  CaptureReplay replay(readCapture(folder), robot);
  EXPECT_DOUBLE_EQ(replay.robot().reach_max, 0.7);
  EXPECT_EQ(replay.camera().K.width, 4);
  const std::vector<RgbdFrame> first = replay.sense(2);
  ASSERT_EQ(first.size(), 2u);
  EXPECT_FLOAT_EQ(first[0].depth(0, 0), 0.8f);
  // The recorded push, and only that one.
  EXPECT_THROW(replay.execute(push(0.3)), CannotContinue);
  const ExecutionReport r = replay.execute(push(0.1));
  EXPECT_EQ(r.status, PushStatus::kBlocked);
  EXPECT_TRUE(r.landed);
  EXPECT_FLOAT_EQ(replay.sense(1)[0].depth(0, 0), 0.9f);
  EXPECT_EQ(replay.statesSensed(), 2);
  // Nothing recorded after the last state; no state beyond it; not more frames than recorded.
  EXPECT_THROW(replay.execute(push(0.1)), CannotContinue);
  EXPECT_NE(test::inputError([&] { replay.sense(1); }).find("holds 2 state(s)"), std::string::npos);
  CaptureReplay again(readCapture(folder), robot);
  EXPECT_NE(test::inputError([&] { again.sense(3); }).find("has 2 frame(s)"), std::string::npos);
}

}  // namespace
}  // namespace tactex
