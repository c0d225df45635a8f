// Capture: state bookkeeping and loading one frame's images (capture_reader.cpp reads capture.yaml,
// capture_writer.cpp writes a capture).

#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

namespace fs = std::filesystem;

namespace tactex {

int Capture::stateCount() const {
  int largest = -1;
  for (const CaptureFrameInfo& f : frames) largest = std::max(largest, f.state);
  return largest + 1;
}

std::vector<size_t> Capture::framesOfState(int state) const {
  std::vector<size_t> out;
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].state == state) out.push_back(i);
  return out;
}

PinholeCamera Capture::camera() const {
  PinholeCamera camera;
  camera.K = intrinsics;
  camera.T_world_camera = T_world_camera.value_or(Isometry3::Identity());
  return camera;
}

namespace {

template <typename T>
void checkSize(const Image<T>& image, const Intrinsics& K, const std::string& path) {
  if (!image.sameSize(K.width, K.height))
    throw InputError(path, "image is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                               " pixels, but the capture's camera is " + std::to_string(K.width) + "x" +
                               std::to_string(K.height));
}

std::string resolve(const Capture& capture, const std::string& relative) {
  return (fs::path(capture.root) / relative).lexically_normal().string();
}

}  // namespace

RgbdFrame loadFrame(const Capture& capture, size_t i) {
  if (i >= capture.frames.size())
    throw std::out_of_range("loadFrame: frame " + std::to_string(i) + " of a capture with " +
                            std::to_string(capture.frames.size()) + " frames");
  const CaptureFrameInfo& info = capture.frames[i];
  const Intrinsics& K = capture.intrinsics;
  RgbdFrame frame;
  frame.time = info.time;

  const std::string depth_path = resolve(capture, info.depth);
  const Image<std::uint16_t> raw = readImage16(depth_path);
  checkSize(raw, K, depth_path);
  frame.depth = Image<float>(raw.width, raw.height, 0.0f);
  frame.status = Image<DepthStatus>(raw.width, raw.height, DepthStatus::kNoMeasurement);
  for (size_t p = 0; p < raw.size(); ++p) {
    if (raw.data[p] == 0) continue;
    frame.depth.data[p] = static_cast<float>(raw.data[p] * capture.depth_scale);
    frame.status.data[p] = DepthStatus::kValid;
  }

  if (!info.color.empty()) {
    const std::string path = resolve(capture, info.color);
    frame.color = readImageRgb(path);
    checkSize(frame.color, K, path);
  }
  if (!info.mask.empty()) {
    const std::string path = resolve(capture, info.mask);
    frame.instance = readImage16(path);
    checkSize(frame.instance, K, path);
  }
  return frame;
}

}  // namespace tactex
