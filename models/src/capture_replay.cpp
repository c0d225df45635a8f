#include <tactex/models/action_io.hpp>
#include <tactex/models/capture_replay.hpp>
#include <tactex/models/error.hpp>

#include <cmath>
#include <cstdint>

namespace tactex {

CaptureReplay::CaptureReplay(Capture capture, const RobotSpec& robot) : capture_(std::move(capture)), robot_(robot) {}

std::vector<RgbdFrame> CaptureReplay::sense(int count) {
  if (count < 1) throw std::invalid_argument("CaptureReplay::sense: count must be >= 1");
  if (next_state_ >= capture_.stateCount())
    throw InputError(capture_.root, "the replay asked for state " + std::to_string(next_state_) + " but the capture holds " +
                                        std::to_string(capture_.stateCount()) + " state(s)");
  const std::vector<size_t> indices = capture_.framesOfState(next_state_);
  if (indices.size() < static_cast<size_t>(count))
    throw InputError(capture_.root, "state " + std::to_string(next_state_) + " has " + std::to_string(indices.size()) +
                                        " frame(s), the replay asked for " + std::to_string(count));
  std::vector<RgbdFrame> frames;
  for (size_t k = 0; k < static_cast<size_t>(count); ++k) frames.push_back(loadFrame(capture_, indices[k]));
  ++next_state_;
  return frames;
}

ExecutionReport CaptureReplay::execute(const PushAction& action) {
  const int after = next_state_ - 1;
  const CaptureAction* recorded = nullptr;
  for (const CaptureAction& a : capture_.actions)
    if (a.after_state == after) recorded = &a;
  if (!recorded) throw CannotContinue(capture_.root, "the replay pushed after state " + std::to_string(after) + ", the capture recorded no push there");
  const PushAction r = fromCaptureAction(*recorded);
  if (r.type != action.type || (r.type != PushAction::Type::kWaypoints && (r.contact - action.contact).norm() > 1e-3))
    throw CannotContinue(capture_.root, "the replay's push after state " + std::to_string(after) + " (" + toString(action.type) +
                                        ") differs from the recorded one (" + toString(r.type) +
                                        "): replay with the configuration and seed of the recording run");
  ExecutionReport report;
  report.status = r.executed ? r.status : PushStatus::kOk;
  report.landed = r.landed;
  report.gripper_path = r.gripper_path;
  return report;
}

void quantizeDepth(RgbdFrame& frame, double depth_scale) {
  if (!(std::isfinite(depth_scale) && depth_scale > 0.0)) throw std::invalid_argument("quantizeDepth: depth_scale must be positive");
  for (size_t p = 0; p < frame.depth.size(); ++p) {
    const double d = frame.depth.data[p];
    std::uint16_t units = 0;  // what CaptureWriter::addFrame stores
    if (frame.status.data[p] == DepthStatus::kValid && d > 0 && std::isfinite(d)) {
      const double u = std::round(d / depth_scale);
      units = u > 65535.0 ? 0 : static_cast<std::uint16_t>(u);
    }
    if (units == 0) {  // what loadFrame reads back
      frame.depth.data[p] = 0.0f;
      frame.status.data[p] = DepthStatus::kNoMeasurement;
    } else {
      frame.depth.data[p] = static_cast<float>(units * depth_scale);
      frame.status.data[p] = DepthStatus::kValid;
    }
  }
}

}  // namespace tactex
