#include "perception_eval.hpp"

#include "capture_job.hpp"

#include <tactex/models/statistics.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/preview.hpp>
#include <tactex/models/scene_generator.hpp>
#include <tactex/models/scene_io.hpp>
#include <tactex/perception/scene_perception.hpp>
#include <tactex/sim/rgbd_sensor.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

namespace tactex {

std::string PerceptionEvalOptions::validate() const {
  if (max_objects < 0 || max_objects > 20) return "--max-objects must be 0..20";
  if (arrangements < 1) return "--arrangements must be >= 1";
  if (frames < 2) return "--frames must be >= 2";
  return "";
}


int evaluatePerception(const PerceptionEvalOptions& options) {
  if (const std::string problem = options.validate(); !problem.empty()) throw InputError(problem);
  const Scene base = parseScene(embeddedDefaultScene(), "tabletop.yaml (embedded)", ".");
  std::mt19937_64 rng(options.seed);
  const Isometry3 T_camera_world = base.camera.T_world_camera.inverse();
  const Eigen::Vector3d n_true = T_camera_world.linear() * Eigen::Vector3d::UnitZ();
  std::printf("objects  scenes  plane angle error (median, max) deg  corner distance error (median, max) mm  "
              "all objects one candidate\n");
  for (int count = 0; count <= options.max_objects; ++count) {
    std::vector<double> angles, distances;
    int good = 0;
    for (int a = 0; a < options.arrangements; ++a) {
      SceneGeneratorSettings arrangement;  // procedural boxes and cylinders, 3 cm apart, within reach
      arrangement.num_objects = count;
      const Scene scene = generateScene(base, arrangement, rng());
      sim::RgbdSensorSettings settings;
      settings.seed = rng();
      sim::RgbdSensor sensor(scene, settings);
      std::vector<RgbdFrame> frames;
      std::vector<const RgbdFrame*> pointers;
      for (int k = 0; k < options.frames; ++k) frames.push_back(sensor.render(static_cast<std::uint64_t>(k)));
      for (const RgbdFrame& f : frames) pointers.push_back(&f);
      const perception::ScenePerception seen = perception::perceiveScene(pointers, scene.camera);
      const perception::PlaneFitResult& plane = seen.plane;
      if (plane.status != perception::PlaneFitStatus::kOk) {
        angles.push_back(90.0);
        distances.push_back(1.0);
        continue;
      }
      angles.push_back(std::acos(std::clamp(std::abs(plane.plane.normal.dot(n_true)), 0.0, 1.0)) * 180.0 / M_PI);
      double worst = 0.0;
      for (double sx : {-0.5, 0.5})
        for (double sy : {-0.5, 0.5})
          worst = std::max(worst, std::abs(plane.plane.signedDistance(
                                      T_camera_world * Vec3(sx * scene.table.size.x(), sy * scene.table.size.y(), 0.0))));
      distances.push_back(worst);
      // Every object (all are reachable and apart) is exactly one candidate, and no candidate is
      // mostly background.
      const perception::CandidateResult& found = seen.candidates;
      std::map<int, int> per_object;
      bool clean = true;
      for (const perception::Candidate& c : found.candidates) {
        std::map<std::uint16_t, size_t> votes;
        for (size_t i : c.pixels) ++votes[frames[0].instance.data[i]];
        const auto best = std::max_element(votes.begin(), votes.end(), [](auto& x, auto& y) { return x.second < y.second; });
        if (best->first == 0) clean = false;
        ++per_object[best->first];
      }
      for (int k = 1; k <= count; ++k) clean = clean && per_object[k] == 1;
      good += clean;
    }
    std::printf("%7d  %6d  %12.3f %8.3f  %26.2f %8.2f  %8.0f %%\n", count, options.arrangements, median(angles),
                *std::max_element(angles.begin(), angles.end()), median(distances) * 1000,
                *std::max_element(distances.begin(), distances.end()) * 1000, 100.0 * good / options.arrangements);
  }
  return 0;
}

}  // namespace tactex
