#pragma once
// `tactex noise-test`: the noisy-pixel filter (thesis Sec. 3.3, Sec. 5.2.5, Fig. 5.13) on a simulated
// scene. Two states of the unchanged scene are sensed (`frames` frames each, fresh noise): the
// per-pixel depth spread over the first state's frames gives the histogram and the share of pixels
// above eps_std; nothing moved between the states, so every change-set pixel between them is a false
// positive, counted with the filter (the configuration's `filter` section) and without it (every
// pixel valid in at least one frame, its mean depth).

#include <tactex/models/scene.hpp>
#include <tactex/perception/change_sets.hpp>
#include <tactex/perception/observation.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tactex {

struct NoiseTestOptions {
  std::string out;                         // output folder (noise_test.json; replaced atomically)
  int frames = 10;                         // per state (the thesis's histogram: ten)
  std::uint64_t seed = 0;                  // sensor noise
  perception::ObservationSettings filter;  // config section `filter`
  perception::ChangeSetSettings change_sets;  // config tracking.change_sets
  double histogram_max = 0.02;             // m: the spread histogram covers [0, max) in `bins` bins ...
  int bins = 40;                           // ... and a last bin for everything above
  std::string validate() const;
};

struct ChangeSetCount {
  size_t minus = 0, plus = 0;  // |C-|, |C+| between the two still states: all false positives
  size_t compared = 0;         // pixels reliable in both states
  double rate() const { return compared ? static_cast<double>(minus + plus) / static_cast<double>(compared) : 0.0; }
};

struct NoiseTestSummary {
  int frames = 0;
  size_t pixels = 0;           // in the image
  size_t measured = 0;         // with at least two valid frames (a spread)
  size_t above_eps = 0;        // of those, spread above eps_std
  double share_above_eps = 0.0;
  double eps_std = 0.0;        // m
  std::vector<size_t> histogram;  // bins of `bin_width` from 0, the last one open
  double bin_width = 0.0;      // m
  ChangeSetCount filtered, unfiltered;
  size_t object_pixels = 0;    // ground truth (scoring only): pixels on an object in the first frame
  double seconds = 0.0;
};

NoiseTestSummary runNoiseTest(const Scene& scene, const NoiseTestOptions& options);

}  // namespace tactex
