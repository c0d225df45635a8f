#pragma once
// tactex eval-perception: the scene perception issue's "must reach" figures on simulated scenes.

#include <cstdint>
#include <string>

namespace tactex {

struct PerceptionEvalOptions {
  int max_objects = 10;   // scenes with 0..max_objects objects
  int arrangements = 10;  // random arrangements per object count
  int frames = 5;         // static frames per scene for the noisy-pixel filter
  std::uint64_t seed = 0; // arrangements and sensor noise
  std::string validate() const;
};

/// Prints, per object count: median plane angle and distance error (at the table corners) and
/// the share of scenes where every reachable object is exactly one candidate. Returns 0.
int evaluatePerception(const PerceptionEvalOptions& options);

}  // namespace tactex
