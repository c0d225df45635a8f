#include <tactex/perception/scene_perception.hpp>

namespace tactex::perception {

ScenePerception perceiveScene(const std::vector<const RgbdFrame*>& frames, const PinholeCamera& camera,
                              const ScenePerceptionSettings& settings, const std::optional<Isometry3>& T_world_camera,
                              const RobotSpec* robot) {
  ScenePerception p;
  p.statistics = filterNoisyPixels(frames, settings.noisy_pixels);
  p.cloud = toCameraCloud(reliableMeanFrame(p.statistics, *frames.front()), camera);
  p.plane = fitSupportPlane(p.cloud, settings.plane);
  if (p.plane.status != PlaneFitStatus::kOk) return p;
  p.candidates = findCandidates(p.cloud, p.plane.plane, settings.candidates, nullptr, &p.plane.inliers);
  if (T_world_camera && robot) markReachable(p.candidates, *T_world_camera, *robot);
  return p;
}

}  // namespace tactex::perception
