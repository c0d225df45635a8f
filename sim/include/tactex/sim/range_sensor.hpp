#pragma once
// The rock paper's range sensor (Sec. 2) simulated: a camera C and a projector P with an LCD mask
// at the scene's calibrated positions. One capture gives the four images (intensity; X, Y, Z coded
// on 16 bits in the world frame) and the sensor's status, with range shadows where P cannot light
// the point C sees. Ground truth (the rock seen at each pixel) comes separately, for scoring only.

#include <tactex/models/range_image.hpp>
#include <tactex/models/terrain.hpp>
#include <tactex/sim/ray_caster.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace tactex::sim {

struct RangeCapture {
  RangeImage image;
  Image<std::uint16_t> rock_ids;  // ground truth: the rock's mask_value where one is seen, else 0
};

class RangeSensor {
 public:
  /// Builds the terrain's and rocks' ray-casting structures (meshes copied).
  explicit RangeSensor(const TerrainScene& scene);
  ~RangeSensor();
  RangeSensor(const RangeSensor&) = delete;
  RangeSensor& operator=(const RangeSensor&) = delete;

  const RangeSensorGeometry& geometry() const { return geometry_; }

  /// Moves the rocks (one pose per rock, scene order; e.g. a picked rock lifted out of view).
  void setRockPoses(const std::vector<Isometry3>& T_world_rocks);

  /// One capture; its noise depends only on the scene's seed and `frame`.
  RangeCapture capture(std::uint64_t frame = 0) const;

 private:
  RangeSensorSpec spec_;
  RangeSensorGeometry geometry_;
  std::uint64_t seed_ = 0;
  std::vector<Rgb8> colors_;              // 0 terrain, 1 + i rock i
  std::vector<std::uint16_t> mask_values_;  // per rock
  std::unique_ptr<RayCaster> caster_;
};

}  // namespace tactex::sim
