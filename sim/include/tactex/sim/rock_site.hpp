#pragma once
// A simulated rock-sampling site (rock sampling issue, part II): a terrain scene behind the cycle's
// two interfaces (models/rock_interfaces.hpp). capture() is the paper's range sensor over the rocks
// still on the terrain; grasp() runs the clam-shell grasp in MuJoCo (grasp_world.hpp) without being
// told which rock is meant: whatever the jaws lift and hold goes into the sample bin, every other rock
// stays where the physics left it (a nudged neighbour is nudged for the next capture). A simulation
// that diverges is rerun at half the time step (down to 0.5 ms) before the grasp counts as failed.
//
// Ground truth (the rocks' poses, what each grasp lifted, the last capture's rock ids) is kept for
// scoring only, through truth accessors the cycle does not see.

#include <tactex/models/rock_interfaces.hpp>
#include <tactex/sim/grasp_world.hpp>
#include <tactex/sim/range_sensor.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace tactex::sim {

/// One grasp as the simulation saw it (indices into the site's initial scene.rocks).
struct GraspTruth {
  GraspExecutionResult execution;  // rock indices mapped to the initial scene
  std::vector<int> picked;         // rocks put into the bin by this grasp
  double retried_timestep = 0.0;   // s: the step MuJoCo was rerun at after diverging (0: not rerun)
};

class SimulatedRockSite final : public RangeSource, public RockGripper {
 public:
  SimulatedRockSite(TerrainScene scene, const GraspExecutionSettings& settings = {});
  ~SimulatedRockSite() override;

  RangeSensorGeometry geometry() const override;
  RangeImage capture() override;
  ClamshellGripperSpec gripper() const override;
  GraspReport grasp(const Isometry3& T_world_gripper) override;

  // ---- Ground truth, for scoring ----
  const TerrainScene& initialScene() const { return initial_; }
  /// The rocks as they stand now (picked ones at their last pose, in the jaws).
  const std::vector<Isometry3>& rockPoses() const { return poses_; }
  const std::vector<bool>& picked() const { return picked_; }
  /// The last capture's rock ids (mask_value per pixel, 0 sand) and the grasps so far.
  const Image<std::uint16_t>& lastRockIds() const { return last_ids_; }
  const std::vector<GraspTruth>& grasps() const { return grasps_; }
  /// The scene as it stands now, without the picked rocks (their indices in `kept`, if given).
  TerrainScene currentScene(std::vector<int>* kept = nullptr) const;

 private:
  TerrainScene initial_;
  GraspExecutionSettings settings_;
  std::vector<Isometry3> poses_;
  std::vector<bool> picked_;
  std::unique_ptr<RangeSensor> sensor_;
  std::uint64_t frames_ = 0;
  Image<std::uint16_t> last_ids_;
  std::vector<GraspTruth> grasps_;
};

}  // namespace tactex::sim
