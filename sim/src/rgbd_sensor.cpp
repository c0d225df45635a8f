#include <tactex/sim/counter_rng.hpp>
#include <tactex/sim/rgbd_sensor.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tactex::sim {

std::string RgbdSensorSettings::validate() const {
  if (const std::string n = noise.validate(); !n.empty()) return "noise: " + n;
  if (!(ambient >= 0.0 && ambient <= 1.0)) return "ambient must be in [0, 1]";
  if (!light_direction.allFinite() || light_direction.norm() < 1e-9) return "light_direction must be a non-zero vector";
  if (build_threads < 0) return "build_threads must be >= 0";
  return "";
}

namespace {

RayCasterSettings casterSettings(const RgbdSensorSettings& s) {
  if (const std::string problem = s.validate(); !problem.empty())
    throw std::invalid_argument("RgbdSensorSettings: " + problem);
  RayCasterSettings c;
  c.build_threads = s.build_threads;
  return c;
}

/// Baseline (m) the disparity noise is computed with; an ideal sensor (no projector, perhaps no
/// baseline given) still quantises like a Kinect.
double disparityBaseline(const SensorSpec& spec) { return std::abs(spec.baseline) > 0.0 ? std::abs(spec.baseline) : 0.075; }

}  // namespace

RgbdSensor::RgbdSensor(const Scene& scene, const RgbdSensorSettings& settings)
    : camera_(scene.camera), spec_(scene.sensor), settings_(settings), caster_(scene, casterSettings(settings)) {
  if (const std::string problem = camera_.K.validate(); !problem.empty())
    throw std::invalid_argument("RgbdSensor: camera: " + problem);
  if (!(spec_.min_range >= 0.0 && spec_.min_range < spec_.max_range))
    throw std::invalid_argument("RgbdSensor: need 0 <= min_range < max_range");
  if (spec_.model == SensorSpec::Model::kStructuredLight && !(std::abs(spec_.baseline) > 0.0))
    throw std::invalid_argument("RgbdSensor: a structured-light sensor needs a non-zero baseline");
  surface_colors_ = {settings_.background, scene.table.color};
  surface_masks_ = {0, 0};  // nothing hit and the table are background
  for (const SceneObject& object : scene.objects) {
    surface_colors_.push_back(object.color);
    surface_masks_.push_back(object.mask_value);
    mask_values_.push_back(object.mask_value);
  }
  const size_t bins = static_cast<size_t>((spec_.max_range + 1.0) / kNoiseTableStep) + 1;
  for (size_t b = 0; b < bins; ++b) {
    const NoiseSplit split =
        splitKinectNoise((static_cast<double>(b) + 0.5) * kNoiseTableStep, camera_.K.fx, disparityBaseline(spec_), settings_.noise);
    static_sigma_.push_back(static_cast<float>(split.static_part));
    temporal_sigma_.push_back(static_cast<float>(split.temporal));
  }
}

void RgbdSensor::setObjectPoses(const std::vector<Isometry3>& T_world_objects) {
  caster_.setObjectPoses(T_world_objects);
}

RgbdFrame RgbdSensor::render(std::uint64_t frame_index, double time) {
  RgbdFrame frame;
  render(frame_index, time, frame);
  return frame;
}

void RgbdSensor::render(std::uint64_t frame_index, double time, RgbdFrame& frame) {
  const bool structured_light = spec_.model == SensorSpec::Model::kStructuredLight;
  caster_.trace(camera_, structured_light ? spec_.baseline : 0.0, hits_);

  const int W = camera_.K.width, H = camera_.K.height;
  const bool noisy = spec_.noise == SensorSpec::Noise::kKinect;
  const NoiseSettings& ns = settings_.noise;
  const bool flicker = noisy && ns.edge_flicker;
  const float cos_grazing = static_cast<float>(std::cos(ns.grazing_limit_deg * M_PI / 180.0));
  const float min_range = static_cast<float>(spec_.min_range), max_range = static_cast<float>(spec_.max_range);
  const float jump_min = static_cast<float>(ns.edge_jump_min), jump_relative = static_cast<float>(ns.edge_jump_relative);
  const double flicker_p = ns.edge_flicker_probability;
  const std::uint64_t static_key = frameKey(settings_.seed, Stream::kStaticNoise, 0);
  const std::uint64_t temporal_key = frameKey(settings_.seed, Stream::kTemporalNoise, frame_index);
  const std::uint64_t flicker_key = frameKey(settings_.seed, Stream::kEdgeFlicker, frame_index);
  const float fb = static_cast<float>(camera_.K.fx * disparityBaseline(spec_));  // px m
  const float step = static_cast<float>(ns.disparity_step), inv_step = 1.0f / step;  // px

  frame.time = time;
  if (!frame.depth.sameSize(W, H)) frame.depth = Image<float>(W, H);
  if (!frame.status.sameSize(W, H)) frame.status = Image<DepthStatus>(W, H);
  if (!frame.color.sameSize(W, H)) frame.color = Image<Rgb8>(W, H);
  if (!frame.instance.sameSize(W, H)) frame.instance = Image<std::uint16_t>(W, H);
  if (settings_.ground_truth_depth) {
    if (!frame.depth_ground_truth.sameSize(W, H)) frame.depth_ground_truth = Image<float>(W, H);
    for (size_t i = 0; i < hits_.size(); ++i) frame.depth_ground_truth.data[i] = hits_.data[i].z;
  } else {
    frame.depth_ground_truth = Image<float>();
  }

  const Eigen::Vector3f light = settings_.light_direction.normalized().cast<float>();
  const float ambient = static_cast<float>(settings_.ambient);
  const RayHit* hit = hits_.data.data();
  const float* quantiles = normalQuantileTable();
  shaded_.resize(hits_.size());

  // What the sensor could measure at pixel i, noise-free: shadows, dropouts, range limits.
  auto measurable = [&](const RayHit& h) {
    if (h.surface == 0) return DepthStatus::kNoMeasurement;
    if (h.shadowed) return DepthStatus::kShadow;
    if (noisy && h.cos_incidence < cos_grazing) return DepthStatus::kGrazing;
    if (h.z < min_range || h.z > max_range) return DepthStatus::kOutOfRange;
    return DepthStatus::kValid;
  };

  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const size_t i = static_cast<size_t>(v) * W + u;
      const RayHit& h = hit[i];
      const std::uint16_t s = h.surface;

      // Colour (Lambertian with an ambient term; shade <= 1) and the ground-truth instance mask.
      frame.instance.data[i] = surface_masks_[s];
      const Rgb8 base = surface_colors_[s];
      if (s == 0) {
        shaded_[i] = Eigen::Vector3f(base.r, base.g, base.b);
        frame.status.data[i] = DepthStatus::kNoMeasurement;
        frame.depth.data[i] = 0.0f;
        continue;
      }
      const float shade = ambient + (1.0f - ambient) * std::max(0.0f, h.normal.dot(light));
      shaded_[i] = Eigen::Vector3f(base.r, base.g, base.b) * shade;

      DepthStatus status = measurable(h);
      float z = h.z;

      // Edge flicker (thesis Sec. 3.3, Fig. 5.13): a pixel on a depth discontinuity shows, frame by
      // frame at random, what its neighbour across the jump measures, or its own depth.
      if (flicker) {
        const float threshold = std::max(jump_min, jump_relative * z);
        size_t other = i;
        float largest = threshold;
        auto consider = [&](size_t j) {
          // A neighbour that hit nothing counts as infinitely far: the pixel may drop out.
          const float jump = hit[j].surface == 0 ? std::numeric_limits<float>::infinity() : std::abs(hit[j].z - z);
          if (jump > largest) {
            largest = jump;
            other = j;
          }
        };
        if (u + 1 < W) consider(i + 1);
        if (u > 0) consider(i - 1);
        if (v + 1 < H) consider(i + W);
        if (v > 0) consider(i - W);
        if (other != i && toUniform(pixelHash(flicker_key, i)) < flicker_p) {
          status = measurable(hit[other]);
          z = hit[other].z;
        }
      }

      // Axial noise (noise_model.hpp): static pattern error + temporal error, then quantisation of
      // the disparity d = f b / z to `disparity_step` pixels.
      if (status == DepthStatus::kValid && noisy) {
        const size_t bin = std::min(static_cast<size_t>(z * (1.0 / kNoiseTableStep)), static_sigma_.size() - 1);
        const float z_noisy = z + static_sigma_[bin] * toStandardNormal(pixelHash(static_key, i), quantiles) +
                              temporal_sigma_[bin] * toStandardNormal(pixelHash(temporal_key, i), quantiles);
        // Round to the nearest step (the value is positive, so truncating x + 0.5 rounds).
        const float steps = static_cast<float>(static_cast<std::int64_t>(fb / z_noisy * inv_step + 0.5f));
        z = steps > 0.0f ? fb / (steps * step) : 0.0f;
        if (z < min_range || z > max_range) status = DepthStatus::kOutOfRange;
      }
      frame.status.data[i] = status;
      frame.depth.data[i] = status == DepthStatus::kValid ? z : 0.0f;
    }
  }
  finishColor(frame_index, frame.color);
}

void RgbdSensor::finishColor(std::uint64_t frame_index, Image<Rgb8>& color) {
  const int W = camera_.K.width, H = camera_.K.height;
  const bool noisy = spec_.noise == SensorSpec::Noise::kKinect;
  const double sigma = noisy ? settings_.noise.color_blur_sigma_px : 0.0;
  const float noise = noisy ? static_cast<float>(settings_.noise.color_noise_sigma) : 0.0f;
  if (sigma > 0.0) {
    // Separable Gaussian, truncated at 3 sigma, edges clamped.
    const int radius = static_cast<int>(std::ceil(3.0 * sigma));
    std::vector<float> weights(static_cast<size_t>(2 * radius + 1));
    float total = 0.0f;
    for (int k = -radius; k <= radius; ++k)
      total += weights[static_cast<size_t>(k + radius)] = static_cast<float>(std::exp(-0.5 * k * k / (sigma * sigma)));
    for (float& w : weights) w /= total;
    // On the interleaved floats of a row (3 per pixel), the interior in one pass per tap (the
    // compiler vectorises it), the clamped ends apart; each output sums its taps in the same order.
    static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "the colour buffers are read as interleaved floats");
    blurred_.resize(shaded_.size());
    float* const in = shaded_.data()->data();
    float* const mid = blurred_.data()->data();
    const int row = 3 * W;
    const auto clampedSum = [&](const float* line, int stride, int n, int i, int c) {
      float sum = 0.0f;
      for (int k = -radius; k <= radius; ++k)
        sum += weights[static_cast<size_t>(k + radius)] * line[static_cast<size_t>(std::clamp(i + k, 0, n - 1)) * stride + c];
      return sum;
    };
    for (int v = 0; v < H; ++v) {  // along rows: shaded_ -> blurred_
      const float* src = in + static_cast<size_t>(v) * row;
      float* dst = mid + static_cast<size_t>(v) * row;
      for (int j = 3 * radius; j < row - 3 * radius; ++j) dst[j] = 0.0f;
      for (int k = -radius; k <= radius; ++k) {
        const float w = weights[static_cast<size_t>(k + radius)];
        for (int j = 3 * radius; j < row - 3 * radius; ++j) dst[j] += w * src[j + 3 * k];
      }
      for (int u = 0; u < W; ++u) {
        if (u >= radius && u < W - radius) continue;
        for (int c = 0; c < 3; ++c) dst[3 * u + c] = clampedSum(src, 3, W, u, c);
      }
    }
    for (int v = 0; v < H; ++v) {  // along columns: blurred_ -> shaded_
      float* dst = in + static_cast<size_t>(v) * row;
      if (v >= radius && v < H - radius) {
        for (int j = 0; j < row; ++j) dst[j] = 0.0f;
        for (int k = -radius; k <= radius; ++k) {
          const float w = weights[static_cast<size_t>(k + radius)];
          const float* src = mid + static_cast<size_t>(v + k) * row;
          for (int j = 0; j < row; ++j) dst[j] += w * src[j];
        }
      } else {
        for (int u = 0; u < W; ++u)
          for (int c = 0; c < 3; ++c) dst[3 * u + c] = clampedSum(mid + 3 * u, row, H, v, c);
      }
    }
  }
  const std::uint64_t key = frameKey(settings_.seed, Stream::kColorNoise, frame_index);
  const float* quantiles = normalQuantileTable();
  for (size_t i = 0; i < shaded_.size(); ++i) {
    Eigen::Vector3f c = shaded_[i];
    if (noise > 0.0f)
      for (int k = 0; k < 3; ++k) c[k] += noise * toStandardNormal(pixelHash(key, 3 * i + static_cast<size_t>(k)), quantiles);
    const auto level = [](float x) { return static_cast<std::uint8_t>(std::clamp(x, 0.0f, 255.0f) + 0.5f); };
    color.data[i] = Rgb8{level(c[0]), level(c[1]), level(c[2])};
  }
}

}  // namespace tactex::sim
