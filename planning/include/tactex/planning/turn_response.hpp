#pragma once
// How far an object turns for each turn of the gripper's arc, learned from its own rotational
// pushes (our addition; the thesis pushes open loop, Sec. 4.3.3). rotationalPush turns the arc
// about the quasi-static centre of rotation for a support pressing along the footprint's rim.
// Where an object bears elsewhere, or one finger's point contact leaves the turn to friction, the
// object turns by a steady multiple of the arc: in MuJoCo the YCB potted meat can turned 2.0-2.3
// times its one-finger arcs. The exploration loop measures that multiple with its tracker (never
// ground truth) and makes the next arc shorter or longer by it.

#include <string>
#include <vector>

namespace tactex::planning {

struct TurnResponseSettings {
  bool enabled = true;        // false: every arc is the planned turn (gain 1)
  double min_arc_deg = 3.0;   // deg: shorter arcs teach nothing (tracking is good to about 0.5 deg)
  double min_gain = 0.5;      // turns outside [min_gain, max_gain] times their arc are taken for
  double max_gain = 2.5;      // tracking failures, not kept (a mug read as turning 12.6 deg for 30.9)
  int min_samples = 1;        // turns kept before the gain departs from 1
  std::string validate() const;  // "" when usable
};

/// The turns one object made under one kind of rotational push (both fingers on a face, or one).
class TurnResponse {
 public:
  /// A rotational push: the gripper's arc and the object's perceived turn about the support's
  /// normal (rad, counter-clockwise positive). Kept when the arc is at least min_arc_deg and
  /// turned / arc lies within [min_gain, max_gain]; true when kept.
  bool add(double arc, double turned, const TurnResponseSettings& settings);
  /// The median of turned / arc over the pushes kept; 1 before min_samples are kept or when the
  /// settings are disabled. The arc for a wanted turn is that turn / gain.
  double gain(const TurnResponseSettings& settings) const;
  size_t samples() const { return ratios_.size(); }

 private:
  std::vector<double> ratios_;  // turned / arc, in the order added
};

}  // namespace tactex::planning
