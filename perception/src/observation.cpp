#include <tactex/perception/initial_push.hpp>
#include <tactex/perception/observation.hpp>

#include <tactex/models/error.hpp>

#include <stdexcept>

namespace tactex::perception {

std::string ObservationSettings::validate() const {
  if (const std::string p = noisy_pixels.validate(); !p.empty()) return "noisy_pixels: " + p;
  if (normal_radius < 1) return "normal_radius must be >= 1";
  return "";
}

Observation observe(const std::vector<const RgbdFrame*>& frames, const PinholeCamera& camera, int state,
                    const ObservationSettings& settings) {
  if (const std::string problem = settings.validate(); !problem.empty())
    throw std::invalid_argument("ObservationSettings: " + problem);
  Observation o;
  o.state = state;
  o.intrinsics = camera.K;
  DepthStatistics stats = filterNoisyPixels(frames, settings.noisy_pixels);
  o.filter_status = stats.status;
  o.frame = reliableMeanFrame(stats, *frames.front());
  o.stddev = std::move(stats.stddev);
  o.samples = std::move(stats.samples);
  o.cloud = toCameraCloud(o.frame, camera);
  o.normals = organizedNormals(o.cloud, settings.normal_radius);
  return o;
}

Observation observeCaptureState(const Capture& capture, int state, const ObservationSettings& settings,
                                Image<std::uint16_t>* instance) {
  const std::vector<size_t> indices = capture.framesOfState(state);
  if (indices.empty()) throw InputError(capture.root, "no frames of state " + std::to_string(state));
  std::vector<RgbdFrame> frames;
  for (const size_t i : indices) frames.push_back(loadFrame(capture, i));
  if (instance) *instance = frames.front().instance;
  for (RgbdFrame& f : frames) {  // perception never sees ground truth
    f.instance = {};
    f.depth_ground_truth = {};
  }
  std::vector<const RgbdFrame*> pointers;
  for (const RgbdFrame& f : frames) pointers.push_back(&f);
  return observe(pointers, capture.camera(), state, settings);
}

}  // namespace tactex::perception
