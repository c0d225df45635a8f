#pragma once
// Simulated RGB-D sensor: renders what a static structured-light camera (Kinect / Xtion class) sees
// of a scene — depth with range shadows, noise, edge flicker and dropouts; Lambertian colour; the
// ground-truth instance mask and, on request, noise-free depth.

#include <tactex/models/rgbd_frame.hpp>
#include <tactex/models/scene.hpp>
#include <tactex/sim/noise_model.hpp>
#include <tactex/sim/ray_caster.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace tactex::sim {

struct RgbdSensorSettings {
  std::uint64_t seed = 0;            // all random draws flow from it
  NoiseSettings noise;
  bool ground_truth_depth = false;   // also fill RgbdFrame::depth_ground_truth
  double ambient = 0.35;             // share of the colour lit regardless of the light direction
  Eigen::Vector3d light_direction{0.3, -0.5, 1.0};  // world frame, towards the light (normalised on use)
  Rgb8 background{35, 35, 40};       // colour where no surface is hit
  int build_threads = 1;             // Embree device threads

  std::string validate() const;
};

class RgbdSensor {
 public:
  /// Builds the ray-casting structures for `scene` (meshes are copied; the scene may go away).
  RgbdSensor(const Scene& scene, const RgbdSensorSettings& settings);

  /// Moves the objects (one pose per scene object, in scene order).
  void setObjectPoses(const std::vector<Isometry3>& T_world_objects);
  /// Changes the seed (e.g. for a new episode) without rebuilding the scene.
  void setSeed(std::uint64_t seed) { settings_.seed = seed; }

  /// Renders frame number `frame_index` (temporal noise and flicker are drawn per frame index; the
  /// static noise only per seed) at time `time` (s).
  RgbdFrame render(std::uint64_t frame_index, double time = 0.0);
  /// The same into `frame`, reusing its buffers (a sensor loop allocates once).
  void render(std::uint64_t frame_index, double time, RgbdFrame& frame);

  const RgbdSensorSettings& settings() const { return settings_; }
  const PinholeCamera& camera() const { return camera_; }
  /// Instance mask value of scene.objects[i] is maskValues()[i].
  const std::vector<std::uint16_t>& maskValues() const { return mask_values_; }

 private:
  /// The colour image from shaded_: the camera's blur and noise (NoiseSettings), when it is noisy.
  void finishColor(std::uint64_t frame_index, Image<Rgb8>& color);

  PinholeCamera camera_;
  SensorSpec spec_;
  RgbdSensorSettings settings_;
  RayCaster caster_;
  RayHits hits_;  // reused between frames
  std::vector<Rgb8> surface_colors_;         // by RayHits::surface
  std::vector<std::uint16_t> surface_masks_;  // by RayHits::surface
  std::vector<std::uint16_t> mask_values_;
  // Noise split tabulated over z-depth in kNoiseTableStep bins (noise_model.hpp).
  static constexpr double kNoiseTableStep = 0.001;  // m
  std::vector<float> static_sigma_, temporal_sigma_;
  std::vector<Eigen::Vector3f> shaded_, blurred_;  // the colour before the camera's blur and noise (reused)
};

}  // namespace tactex::sim
