#pragma once
// The scene perception pipeline on the frames of one state (thesis Sec. 3.3, 4.2): noisy-pixel
// filter, the reliable mean depth as an organized cloud, support plane, object candidates.

#include <tactex/perception/candidates.hpp>
#include <tactex/perception/noisy_pixels.hpp>
#include <tactex/perception/support_plane.hpp>

#include <optional>
#include <vector>

namespace tactex::perception {

struct ScenePerceptionSettings {  // one config fans out to the steps
  NoisyPixelSettings noisy_pixels;
  PlaneFitSettings plane;
  CandidateSettings candidates;
};

struct ScenePerception {
  DepthStatistics statistics;
  OrganizedCloud cloud;           // reliable mean depth, camera frame
  PlaneFitResult plane;
  CandidateResult candidates;     // empty when the plane was not found
};

/// Runs the pipeline. With `T_world_camera` and a robot, candidates out of reach are marked.
ScenePerception perceiveScene(const std::vector<const RgbdFrame*>& frames, const PinholeCamera& camera,
                              const ScenePerceptionSettings& settings = {},
                              const std::optional<Isometry3>& T_world_camera = std::nullopt,
                              const RobotSpec* robot = nullptr);

}  // namespace tactex::perception
