#include "box_box_guard.hpp"

#include <algorithm>
#include <mutex>

namespace tactex::sim::mjcf {

namespace {

mjfCollision original_box_box = nullptr;

int guardedBoxBox(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin) {
  return dropImpossibleBoxContacts(m, con, original_box_box(m, d, con, g1, g2, margin), g1, g2);
}

}  // namespace

int dropImpossibleBoxContacts(const mjModel* m, mjContact* con, int n, int g1, int g2) {
  const mjtNum* s1 = m->geom_size + 3 * g1;
  const mjtNum* s2 = m->geom_size + 3 * g2;
  const mjtNum thinnest = std::min({s1[0], s1[1], s1[2], s2[0], s2[1], s2[2]});
  int kept = 0;
  for (int i = 0; i < n; ++i) {
    if (con[i].dist < -thinnest) continue;
    if (kept != i) con[kept] = con[i];
    ++kept;
  }
  return kept;
}

void installBoxBoxGuard() {
  static std::once_flag once;
  std::call_once(once, [] {
    original_box_box = mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX];
    if (original_box_box) mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX] = guardedBoxBox;
  });
}

}  // namespace tactex::sim::mjcf
