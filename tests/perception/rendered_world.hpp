#pragma once
// A rendered world for perception tests: a simulated scene whose objects a test moves by hand
// (no physics), observed state by state with the sensor's noise. Shared by the tracker and the
// refinement tests.

#include <tactex/models/pose.hpp>
#include <tactex/models/scene.hpp>
#include <tactex/perception/observation.hpp>
#include <tactex/sim/rgbd_sensor.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <vector>

namespace tactex::perception {

constexpr double kDeg = M_PI / 180.0;

inline sim::RgbdSensorSettings sensorSettings(std::uint64_t seed) {
  sim::RgbdSensorSettings s;
  s.seed = seed;
  return s;
}

/// A simulated scene whose objects the test moves by hand; every observe() renders five fresh frames
/// (new frame indices: new temporal noise and flicker) and remembers the objects' poses of that state.
class World {
 public:
  explicit World(Scene scene, std::uint64_t seed = 21) : scene_(std::move(scene)), sensor_(scene_, sensorSettings(seed)) {
    for (const SceneObject& o : scene_.objects) poses_.push_back(o.T_world_object);
  }

  Observation observe() {
    std::vector<RgbdFrame> frames;
    for (int k = 0; k < 5; ++k) frames.push_back(sensor_.render(next_frame_++));
    std::vector<const RgbdFrame*> pointers;
    for (const RgbdFrame& f : frames) pointers.push_back(&f);
    first_frames_.push_back(frames.front());
    history_.push_back(poses_);
    return perception::observe(pointers, sensor_.camera(), static_cast<int>(history_.size()) - 1);
  }

  /// Turns object k by yaw_deg about its vertical axis and moves it by (dx, dy) on the table.
  void push(size_t k, double dx, double dy, double yaw_deg) {
    Isometry3& T = poses_[k];
    T.linear() = Eigen::AngleAxisd(yaw_deg * kDeg, Vec3::UnitZ()).toRotationMatrix() * T.linear();
    T.translation() += Vec3(dx, dy, 0.0);
    sensor_.setObjectPoses(poses_);
  }

  const Scene& scene() const { return scene_; }
  const PinholeCamera& camera() const { return sensor_.camera(); }
  /// Ground truth of state s: object k's pose, its camera-frame motion since state `from`, its mask.
  const Isometry3& pose(int s, size_t k) const { return history_.at(static_cast<size_t>(s))[k]; }
  Isometry3 cameraMotion(int from, int to, size_t k) const {
    const Isometry3& T_wc = camera().T_world_camera;
    return T_wc.inverse() * pose(to, k) * pose(from, k).inverse() * T_wc;
  }
  Vec3 centroidCamera(int s, size_t k) const {
    return camera().T_world_camera.inverse() * pose(s, k) * objectCentroid(scene_.objects[k]);
  }
  Image<std::uint8_t> truthMask(int s, size_t k) const {
    const RgbdFrame& f = first_frames_.at(static_cast<size_t>(s));
    Image<std::uint8_t> m(f.width(), f.height(), 0);
    for (size_t i = 0; i < m.size(); ++i) m.data[i] = f.instance.data[i] == scene_.objects[k].mask_value;
    return m;
  }

 private:
  Scene scene_;
  sim::RgbdSensor sensor_;
  std::vector<Isometry3> poses_;
  std::vector<std::vector<Isometry3>> history_;
  std::vector<RgbdFrame> first_frames_;
  std::uint64_t next_frame_ = 0;
};

/// Position (mm, at `at`) and rotation (deg) errors of a pose.
struct Error {
  double mm = 0.0, deg = 0.0;
};

inline Error poseError(const Isometry3& T, const Isometry3& T_true, const Vec3& at) {
  return {(T * at - T_true * at).norm() * 1e3, rotationAngle(T.linear(), T_true.linear()) / kDeg};
}

}  // namespace tactex::perception
