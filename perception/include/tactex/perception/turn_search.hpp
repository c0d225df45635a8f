#pragma once
// A global search over the turn about the support's normal at one weak link of an object's pose
// chain (refinement issue). A link is weak when its motion came from relocalization (the whole model
// registered to a view that could not tell the hypotheses apart, SceneTracker::relocalize) or was not
// tracked: a mug whose handle was hidden there is taken 60-70 deg the wrong way, and every later pose
// of the chain carries that turn. The multi-view refinement cannot undo it: about its axis a mug's
// body fits at any turn, and the handles, far apart, share no correspondence within its gate.
//
// The views on each side of the link, in the model frame obj_0, are two point sets A (before) and
// B (after). Every turn of B about `axis` through B's centroid, every step_deg, is registered to A
// by ICP restricted to the support's three degrees of freedom (turn about the axis, slide across it)
// on a fifth of B's points, and scored by its clashes: of the points (both ways) that either lie on
// the other set's surface (within the gate) or clash with it (at least `clash` off it along its
// normal, in front of or behind a surface the other views saw), the share that clash. Points beside
// the other set's surface, or only a little off it (noise), count neither way, so how much two
// partial views share is no evidence. The few turns with the fewest clashes are registered again on
// all points. A turn whose clash share is at most max_ratio of the link's as it is (registered the
// same way), and min_drop below it, while more points agree (min_agreement_ratio: not a turn that
// clashes less only by overlapping less), is the correction: the chain after the link turns with it.

#include <tactex/models/pose.hpp>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace tactex::perception {

struct TurnSearchSettings {
  bool enabled = true;       // at relocalized and untracked links, before the multi-view solve
  bool every_link = false;   // ... and at tracked links too (one search per push)
  double step_deg = 10.0;    // deg: turns tried, 0 .. 360 - step
  int window = 4;            // views taken on each side of the link
  int max_points = 1500;     // points per side, taken evenly
  double gate = 0.003;       // m: a point agrees when the other set has a point this near
  double clash = 0.01;       // m: ... and clashes when its nearest point (within reach), as near sideways,
                             // is this far or farther along its normal
  double reach = 0.03;       // m: each turn is registered from this correspondence distance down (the
                             // turn is about B's centroid, a few cm off the object's axis)
  int candidates = 3;        // best coarse turns (besides the link as it is) registered on all points
  double max_ratio = 0.5;    // a turn corrects the link when its clash share is at most this of the
  double min_drop = 0.01;    // link's as it is, and at least this (0-1) below it, ...
  double min_agreement_ratio = 1.5;  // ... while the points that agree grow by this factor at least (tabletop:
                                     // 1.74 and 2.0 where a mug had been taken 50-65 deg the wrong way round;
                                     // YCB: 1.31 for a flat box's last view turned by 96 deg, a wrong
                                     // correction, and 0.95 for a can's)
  std::string validate() const;  // "" when usable
};

/// The outcome at one link.
struct TurnSearchResult {
  bool corrected = false;
  Isometry3 T_correction = Isometry3::Identity();  // obj_0 frame: B's points (and the poses T_obj0_view
                                                   // after the link) are to be moved by it
  double turn_deg = 0.0;           // the correction's turn about the axis (signed, -180 .. 180]
  double clashes_before = 1.0;  // clashing / (agreeing + clashing), at the link as it is (after the same ICP;
                                // 1 when too few points count)
  double clashes_after = 1.0;   // ... at the correction (= before when not corrected)
  double agreement_before = 0.0;  // agreeing points / all points of both sets, at the link as it is
  double agreement_after = 0.0;   // ... at the correction
  int hypotheses = 0;              // turns scored
};

/// The search itself (see the file comment). `a_*` and `b_*` are points and unit normals (NaN
/// allowed) in one frame; `axis` is the support's normal in that frame. Sets smaller than 50 points
/// are not searched (not corrected). Throws std::invalid_argument on settings that fail validate(),
/// normals of another size or a zero axis.
TurnSearchResult searchTurn(const std::vector<Eigen::Vector3f>& a_points, const std::vector<Eigen::Vector3f>& a_normals,
                            const std::vector<Eigen::Vector3f>& b_points, const std::vector<Eigen::Vector3f>& b_normals,
                            const Eigen::Vector3d& axis, const TurnSearchSettings& settings = {});

}  // namespace tactex::perception
