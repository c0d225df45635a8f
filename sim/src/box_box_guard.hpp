#pragma once
// Internal to tactex::sim: a guard around MuJoCo's box-box collider.

#include <mujoco/mujoco.h>

namespace tactex::sim::mjcf {

/// Of the contacts con[0, n) between boxes g1 and g2, keeps (in order, compacted to the front) those
/// no deeper than the thinnest half-size of either box, and returns how many that is.
///
/// MuJoCo's box-box collider (2.2.2, and still 3.11: google-deepmind/mujoco#3476) returns, beside
/// the right contacts of two boxes resting face to face, "phantom" contacts whose depth is a box's
/// whole width along the normal. On the tabletop scene the cereal box on the table slab got two at
/// 0.55 and 0.81 m among four right ones at 0.03 mm, and the solver flung it at 15 m/s
/// (notebooks_docs/physics.md). No penetration of a box deeper than its own thinnest half-size can
/// be resolved along a contact normal anyway, so none of those is a contact worth keeping.
int dropImpossibleBoxContacts(const mjModel* m, mjContact* con, int n, int g1, int g2);

/// Wraps MuJoCo's box-box entry of mjCOLLISIONFUNC with dropImpossibleBoxContacts (once per
/// process; every later call does nothing). Called before any model is loaded.
void installBoxBoxGuard();

}  // namespace tactex::sim::mjcf
