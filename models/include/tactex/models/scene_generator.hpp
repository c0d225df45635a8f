#pragma once
// Random table-top scenes for sweeps and evaluations (experiment-runner issue): k objects, drawn from
// procedural boxes and cylinders and/or the meshes of a YCB folder (with their collision pieces),
// placed at random non-overlapping spots within the robot's reach and the camera's table, at random
// yaw, resting on the table. Seeded: the same settings and seed give the same scene.

#include <tactex/models/scene.hpp>

#include <cstdint>
#include <string>

namespace tactex {

struct SceneGeneratorSettings {
  int num_objects = 4;
  bool procedural = true;       // boxes and cylinders of random size join the pool
  std::string ycb_folder;       // "" none; else every object of this folder (models/ycb.hpp) joins it
  double min_size = 0.04;       // m: procedural footprint side / diameter ...
  double max_size = 0.12;       // m ...
  double min_height = 0.04;     // m: procedural height ...
  double max_height = 0.20;     // m ...
  double half_x = 0.5;          // m: spots are drawn in [-half_x, half_x] x [-half_y, half_y] on the table
  double half_y = 0.3;          // m (clipped to the table)
  double min_gap = 0.03;        // m between two objects' footprints
  double reach_margin = 0.06;   // m inside the robot's reach annulus
  int attempts = 300;           // spots tried per object before the scene starts again ...
  int restarts = 100;           // ... at most this often
  std::string validate() const; // "" when usable
};

/// `base` with its objects replaced by `settings.num_objects` random ones (ids o0, o1, ... for
/// procedural objects, the YCB name with a suffix for meshes), mask values 1..k. Throws InputError
/// when the objects cannot be placed apart, or naming the YCB file that cannot be read;
/// std::invalid_argument for settings that fail validate().
Scene generateScene(const Scene& base, const SceneGeneratorSettings& settings, std::uint64_t seed);

}  // namespace tactex
