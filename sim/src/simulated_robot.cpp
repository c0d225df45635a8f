#include <tactex/models/error.hpp>
#include <tactex/sim/simulated_robot.hpp>

#include <chrono>
#include <stdexcept>

namespace tactex::sim {

std::string SimulatedRobotSettings::validate() const {
  if (std::string p = sensor.validate(); !p.empty()) return "sensor: " + p;
  if (std::string p = physics.validate(); !p.empty()) return "physics: " + p;
  if (!(frame_period > 0.0)) return "frame_period must be positive";
  if (!(max_object_jump > 0.0)) return "max_object_jump must be positive";
  if (!(min_timestep > 0.0 && min_timestep <= physics.timestep)) return "min_timestep must be in (0, physics.timestep]";
  return "";
}

namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

SimulatedRobot::SimulatedRobot(const Scene& scene, const SimulatedRobotSettings& settings)
    : scene_(scene), settings_(settings), sensor_(scene, settings.sensor) {
  if (const std::string p = settings.validate(); !p.empty()) throw std::invalid_argument("SimulatedRobotSettings: " + p);
  const auto t0 = std::chrono::steady_clock::now();
  physics_ = std::make_unique<PhysicsWorld>(scene_, settings_.physics);
  physics_seconds_ += since(t0);
}

SimulatedRobot::~SimulatedRobot() = default;

std::vector<Isometry3> SimulatedRobot::objectPoses() const { return physics_->objectPoses(); }

std::vector<RgbdFrame> SimulatedRobot::sense(int count) {
  if (count < 1) throw std::invalid_argument("SimulatedRobot::sense: count must be >= 1");
  const auto t0 = std::chrono::steady_clock::now();
  sensor_.setObjectPoses(physics_->objectPoses());
  std::vector<RgbdFrame> frames(static_cast<size_t>(count));
  for (RgbdFrame& f : frames) {
    const double time = static_cast<double>(frame_index_) * settings_.frame_period + simulated_seconds_;
    sensor_.render(frame_index_++, time, f);
  }
  rendering_seconds_ += since(t0);
  return frames;
}

ExecutionReport SimulatedRobot::execute(const PushAction& action) {
  if (const std::string problem = checkAction(action, scene_); !problem.empty()) throw InputError("push: " + problem);
  const std::vector<Isometry3> before = physics_->objectPoses();
  const auto t0 = std::chrono::steady_clock::now();
  const auto rebuild = [&](const std::vector<Isometry3>& poses, double timestep) {
    Scene restart = scene_;
    for (size_t i = 0; i < restart.objects.size(); ++i) restart.objects[i].T_world_object = poses[i];
    PhysicsSettings physics = settings_.physics;
    physics.timestep = timestep;
    physics_ = std::make_unique<PhysicsWorld>(restart, physics);
  };
  // MuJoCo diverges on a few contacts (the tall box; notebooks_docs/physics.md): the push is run
  // again from the same poses with half the time step, down to min_timestep, before it fails.
  std::string failure;
  PushOutcome outcome;
  double timestep = settings_.physics.timestep;
  for (;;) {
    failure.clear();
    try {
      outcome = physics_->execute(action);
      for (size_t i = 0; i < before.size() && failure.empty(); ++i) {
        const double jump = (outcome.poses_after[i].translation() - before[i].translation()).norm();
        if (jump > settings_.max_object_jump)
          failure = "the simulation flung '" + scene_.objects[i].id + "' " + std::to_string(jump) + " m";
      }
    } catch (const std::runtime_error& e) {
      failure = e.what();
    }
    if (failure.empty() || timestep / 2 < settings_.min_timestep) break;
    timestep /= 2;
    rebuild(before, timestep);
    ++reruns_;
  }
  if (!failure.empty()) {  // undo the push
    rebuild(before, settings_.physics.timestep);
    physics_seconds_ += since(t0);
    throw std::runtime_error("simulation failed: " + failure);
  }
  ExecutionReport report;
  report.status = outcome.status;
  report.detail = outcome.detail;
  report.landed = outcome.landed;
  if (timestep != settings_.physics.timestep) {
    report.detail += (report.detail.empty() ? "" : "; ") + std::string("simulated again with a ") +
                     std::to_string(timestep * 1e3) + " ms step (MuJoCo diverged at the default)";
    rebuild(outcome.poses_after, settings_.physics.timestep);
  }
  physics_seconds_ += since(t0);
  simulated_seconds_ += outcome.simulated_seconds;
  report.gripper_path = std::move(outcome.gripper_path);
  report.seconds = outcome.simulated_seconds;
  return report;
}

}  // namespace tactex::sim
