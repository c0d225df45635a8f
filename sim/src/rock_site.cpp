#include <tactex/sim/rock_site.hpp>

#include <stdexcept>
#include <utility>

namespace tactex::sim {

SimulatedRockSite::SimulatedRockSite(TerrainScene scene, const GraspExecutionSettings& settings)
    : initial_(std::move(scene)), settings_(settings) {
  if (const std::string problem = settings_.validate(); !problem.empty())
    throw std::invalid_argument("GraspExecutionSettings: " + problem);
  for (const Rock& r : initial_.rocks) poses_.push_back(r.T_world_rock);
  picked_.assign(initial_.rocks.size(), false);
  sensor_ = std::make_unique<RangeSensor>(initial_);
}

SimulatedRockSite::~SimulatedRockSite() = default;

RangeSensorGeometry SimulatedRockSite::geometry() const { return sensor_->geometry(); }

RangeImage SimulatedRockSite::capture() {
  // Picked rocks are in the bin, far out of the sensor's view.
  std::vector<Isometry3> poses = poses_;
  for (size_t i = 0; i < poses.size(); ++i)
    if (picked_[i]) poses[i].translation() = Vec3(0.0, 0.0, -100.0);
  sensor_->setRockPoses(poses);
  RangeCapture c = sensor_->capture(frames_++);
  last_ids_ = std::move(c.rock_ids);
  return std::move(c.image);
}

ClamshellGripperSpec SimulatedRockSite::gripper() const { return {settings_.jaw_radius, settings_.open_angle}; }

TerrainScene SimulatedRockSite::currentScene(std::vector<int>* kept) const {
  TerrainScene s = initial_;
  s.rocks.clear();
  if (kept) kept->clear();
  for (size_t i = 0; i < initial_.rocks.size(); ++i) {
    if (picked_[i]) continue;
    Rock r = initial_.rocks[i];
    r.T_world_rock = poses_[i];
    s.rocks.push_back(std::move(r));
    if (kept) kept->push_back(static_cast<int>(i));
  }
  return s;
}

GraspReport SimulatedRockSite::grasp(const Isometry3& T_world_gripper) {
  if (!T_world_gripper.matrix().allFinite()) throw std::invalid_argument("SimulatedRockSite::grasp: non-finite pose");
  std::vector<int> kept;
  const TerrainScene now = currentScene(&kept);
  GraspTruth truth;
  truth.execution = executeClamshellGrasp(now, T_world_gripper, settings_);
  // A diverged simulation is the integrator's failure, not the gripper's: once more at half the step.
  for (GraspExecutionSettings finer = settings_; truth.execution.status == GraspExecutionResult::kFailed && finer.timestep > 0.0006;) {
    finer.timestep *= 0.5;
    truth.execution = executeClamshellGrasp(now, T_world_gripper, finer);
    truth.retried_timestep = finer.timestep;
  }
  GraspExecutionResult& e = truth.execution;
  // Back to the initial scene's indices; the rocks stay where the physics left them.
  if (e.rock >= 0) e.rock = kept[static_cast<size_t>(e.rock)];
  for (int& i : e.lifted_rocks) i = kept[static_cast<size_t>(i)];
  std::vector<double> displacement(initial_.rocks.size(), 0.0);
  std::vector<Isometry3> final_poses = poses_;
  for (size_t k = 0; k < kept.size(); ++k) {
    const auto i = static_cast<size_t>(kept[k]);
    displacement[i] = e.displacement[k];
    if (e.status != GraspExecutionResult::kFailed) final_poses[i] = e.final_poses[k];
  }
  e.displacement = std::move(displacement);
  e.final_poses = final_poses;
  poses_ = std::move(final_poses);
  GraspReport report;
  report.seconds = e.seconds;
  report.wall_seconds = e.wall_seconds;
  if (e.status == GraspExecutionResult::kFailed) {
    report.status = GraspReport::kFailed;
    report.detail = e.detail;
  } else if (!e.lifted_rocks.empty()) {
    report.status = GraspReport::kHolding;
    report.detail = "holding a load";
    for (int i : e.lifted_rocks) picked_[static_cast<size_t>(i)] = true;
    truth.picked = e.lifted_rocks;
  } else {
    report.status = GraspReport::kEmpty;
    report.detail = e.status == GraspExecutionResult::kDropped ? "the load slipped out during the hold" : "nothing in the jaws";
  }
  grasps_.push_back(std::move(truth));
  return report;
}

}  // namespace tactex::sim
