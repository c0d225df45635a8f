#include <tactex/sim/counter_rng.hpp>
#include <tactex/sim/rgbd_sensor.hpp>

#include <algorithm>
#include <cmath>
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
}

void RgbdSensor::setObjectPoses(const std::vector<Isometry3>& T_world_objects) {
  caster_.setObjectPoses(T_world_objects);
}

RgbdFrame RgbdSensor::render(std::uint64_t frame_index, double time) {
  const bool structured_light = spec_.model == SensorSpec::Model::kStructuredLight;
  caster_.trace(camera_, structured_light ? spec_.baseline : 0.0, hits_);

  const int W = camera_.K.width, H = camera_.K.height;
  const bool noisy = spec_.noise == SensorSpec::Noise::kKinect;
  const NoiseSettings& ns = settings_.noise;
  const std::uint64_t seed = settings_.seed;
  const double focal = camera_.K.fx;
  // The noise model needs a baseline for the disparity; an ideal sensor still quantises like one.
  const double baseline = std::abs(spec_.baseline) > 0.0 ? std::abs(spec_.baseline) : 0.075;
  const float cos_grazing = static_cast<float>(std::cos(ns.grazing_limit_deg * M_PI / 180.0));

  RgbdFrame frame;
  frame.time = time;
  frame.depth = Image<float>(W, H, 0.0f);
  frame.status = Image<DepthStatus>(W, H, DepthStatus::kNoMeasurement);
  frame.color = Image<Rgb8>(W, H);
  frame.instance = Image<std::uint16_t>(W, H, 0);
  if (settings_.ground_truth_depth) frame.depth_ground_truth = hits_.z;

  // 1. What the sensor could measure, noise-free: shadows, dropouts, range limits.
  auto measurable = [&](size_t i) {
    if (hits_.surface.data[i] == 0) return DepthStatus::kNoMeasurement;
    if (hits_.shadowed.data[i]) return DepthStatus::kShadow;
    if (noisy && hits_.cos_incidence.data[i] < cos_grazing) return DepthStatus::kGrazing;
    const float z = hits_.z.data[i];
    if (z < spec_.min_range || z > spec_.max_range) return DepthStatus::kOutOfRange;
    return DepthStatus::kValid;
  };
  for (size_t i = 0; i < frame.status.size(); ++i) {
    frame.status.data[i] = measurable(i);
    if (frame.status.data[i] == DepthStatus::kValid) frame.depth.data[i] = hits_.z.data[i];
  }

  // 2. Edge flicker (thesis Sec. 3.3, Fig. 5.13): a pixel on a depth discontinuity shows, frame by
  //    frame at random, the depth on the other side of the jump (its neighbour's), or its own.
  if (noisy && ns.edge_flicker) {
    const Image<float> clean_depth = frame.depth;
    const Image<DepthStatus> clean_status = frame.status;
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u < W; ++u) {
        const size_t i = frame.depth.index(u, v);
        if (hits_.surface.data[i] == 0) continue;
        const float z = hits_.z.data[i];
        const float threshold = static_cast<float>(std::max(ns.edge_jump_min, ns.edge_jump_relative * z));
        size_t other = i;
        float largest = threshold;
        const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
        for (int k = 0; k < 4; ++k) {
          const int un = u + du[k], vn = v + dv[k];
          if (!frame.depth.contains(un, vn)) continue;
          const size_t j = frame.depth.index(un, vn);
          // A neighbour that hit nothing is "infinitely far": the pixel may drop out.
          const float jump = hits_.surface.data[j] == 0 ? std::numeric_limits<float>::infinity()
                                                        : std::abs(hits_.z.data[j] - z);
          if (jump > largest) {
            largest = jump;
            other = j;
          }
        }
        if (other == i) continue;
        if (toUniform(counterHash(seed, Stream::kEdgeFlicker, frame_index, i)) < ns.edge_flicker_probability) {
          frame.depth.data[i] = clean_depth.data[other];
          frame.status.data[i] = clean_status.data[other];
        }
      }
    }
  }

  // 3. Axial noise (noise_model.hpp): static pattern error + temporal error, then disparity quantisation.
  if (noisy) {
    const double fb = focal * baseline;
    const double step = ns.disparity_step;
    for (size_t i = 0; i < frame.depth.size(); ++i) {
      if (frame.status.data[i] != DepthStatus::kValid) continue;
      const double z = frame.depth.data[i];
      const NoiseSplit split = splitKinectNoise(z, focal, baseline, ns);
      const double z_noisy = z + split.static_part * toStandardNormal(counterHash(seed, Stream::kStaticNoise, 0, i)) +
                             split.temporal * toStandardNormal(counterHash(seed, Stream::kTemporalNoise, frame_index, i));
      const double disparity = std::round(fb / z_noisy / step) * step;  // px
      const double z_out = disparity > 0.0 ? fb / disparity : 0.0;
      if (z_out < spec_.min_range || z_out > spec_.max_range) {
        frame.status.data[i] = DepthStatus::kOutOfRange;
        frame.depth.data[i] = 0.0f;
      } else {
        frame.depth.data[i] = static_cast<float>(z_out);
      }
    }
  }

  // 4. Colour (Lambertian with an ambient term) and the ground-truth instance mask.
  const Eigen::Vector3f light = settings_.light_direction.normalized().cast<float>();
  const float ambient = static_cast<float>(settings_.ambient);
  for (size_t i = 0; i < frame.color.size(); ++i) {
    const std::uint16_t s = hits_.surface.data[i];
    frame.instance.data[i] = surface_masks_[s];
    const Rgb8 base = surface_colors_[s];
    if (s == 0) {
      frame.color.data[i] = base;
      continue;
    }
    const float shade = ambient + (1.0f - ambient) * std::max(0.0f, hits_.normal.data[i].dot(light));
    auto channel = [shade](std::uint8_t c) {
      return static_cast<std::uint8_t>(std::min(255.0f, std::round(static_cast<float>(c) * shade)));
    };
    frame.color.data[i] = Rgb8{channel(base.r), channel(base.g), channel(base.b)};
  }
  return frame;
}

}  // namespace tactex::sim
