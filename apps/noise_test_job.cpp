#include "noise_test_job.hpp"

#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/perception/noisy_pixels.hpp>
#include <tactex/sim/rgbd_sensor.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <ostream>

namespace tactex {

namespace fs = std::filesystem;
using nlohmann::json;

std::string NoiseTestOptions::validate() const {
  if (out.empty()) return "noise-test: no output folder";
  if (frames < 2 || frames > 255) return "noise-test: frames must be in [2, 255]";
  if (!(histogram_max > 0.0) || bins < 1) return "noise-test: histogram_max must be positive and bins >= 1";
  if (const std::string p = filter.validate(); !p.empty()) return "filter: " + p;
  if (const std::string p = change_sets.validate(); !p.empty()) return "tracking.change_sets: " + p;
  return "";
}

NoiseTestSummary runNoiseTest(const Scene& scene, const NoiseTestOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string problem = options.validate(); !problem.empty()) throw InputError(problem);
  sim::RgbdSensorSettings sensor_settings;
  sensor_settings.seed = options.seed;
  sim::RgbdSensor sensor(scene, sensor_settings);
  std::vector<RgbdFrame> first(static_cast<size_t>(options.frames)), second(first.size());
  std::uint64_t index = 0;
  for (RgbdFrame& f : first) sensor.render(index++, 0.0, f);
  for (RgbdFrame& f : second) sensor.render(index++, 1.0, f);
  std::vector<const RgbdFrame*> a, b;
  for (const RgbdFrame& f : first) a.push_back(&f);
  for (const RgbdFrame& f : second) b.push_back(&f);

  NoiseTestSummary s;
  s.frames = options.frames;
  s.eps_std = options.filter.noisy_pixels.eps_std;
  // The spread of each pixel over the first state's frames (thesis Eq. 3.4, Fig. 5.13 (e)).
  const perception::DepthStatistics stats = perception::filterNoisyPixels(a, options.filter.noisy_pixels);
  s.pixels = stats.stddev.size();
  s.bin_width = options.histogram_max / options.bins;
  s.histogram.assign(static_cast<size_t>(options.bins) + 1, 0);
  for (size_t i = 0; i < stats.stddev.size(); ++i) {
    if (stats.samples.data[i] < 2) continue;
    const double sd = stats.stddev.data[i];
    ++s.measured;
    s.above_eps += sd > s.eps_std;
    ++s.histogram[std::min(s.histogram.size() - 1, static_cast<size_t>(sd / s.bin_width))];
  }
  s.share_above_eps = s.measured ? static_cast<double>(s.above_eps) / static_cast<double>(s.measured) : 0.0;
  for (const std::uint16_t id : first.front().instance.data) s.object_pixels += id != 0;

  // Change sets between the two still states: with the filter, and without it (every pixel valid in
  // any frame, its mean depth: eps_std and the missing share at their limits).
  const auto count = [&](const perception::ObservationSettings& settings) {
    const perception::Observation P = perception::observe(a, sensor.camera(), 0, settings);
    const perception::Observation Q = perception::observe(b, sensor.camera(), 1, settings);
    const perception::ChangeSets c = perception::computeChangeSets(P, Q, options.change_sets);
    return ChangeSetCount{c.minus.size(), c.plus.size(), c.compared};
  };
  s.filtered = count(options.filter);
  perception::ObservationSettings off = options.filter;
  off.noisy_pixels.eps_std = 1e9;
  off.noisy_pixels.max_missing_fraction = std::nextafter(1.0, 0.0);
  s.unfiltered = count(off);
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  json j = {{"frames", s.frames},
            {"pixels", s.pixels},
            {"measured_pixels", s.measured},
            {"eps_std_m", s.eps_std},
            {"above_eps_pixels", s.above_eps},
            {"share_above_eps", s.share_above_eps},
            {"object_pixels", s.object_pixels},
            {"seconds", s.seconds}};
  for (const auto& [name, c] : {std::pair<const char*, const ChangeSetCount&>{"filtered", s.filtered},
                                std::pair<const char*, const ChangeSetCount&>{"unfiltered", s.unfiltered}})
    j["change_sets"][name] = {{"minus", c.minus}, {"plus", c.plus}, {"compared", c.compared}, {"false_positive_rate", c.rate()},
                              {"false_positives_per_object_pixel",
                               s.object_pixels ? static_cast<double>(c.minus + c.plus) / static_cast<double>(s.object_pixels) : 0.0}};
  j["histogram"] = json::array();
  for (size_t k = 0; k < s.histogram.size(); ++k)
    j["histogram"].push_back({{"std_from_m", static_cast<double>(k) * s.bin_width},
                              {"std_to_m", k + 1 < s.histogram.size() ? static_cast<double>(k + 1) * s.bin_width : -1.0},
                              {"pixels", s.histogram[k]}});
  writeFolderAtomically(options.out, "noise_test.json", "noise-test output", [&](const std::string& staging) {
    writeFileAtomically((fs::path(staging) / "noise_test.json").string(), [&](std::ostream& o) { o << j.dump(2) << "\n"; }, false);
  });
  return s;
}

}  // namespace tactex
