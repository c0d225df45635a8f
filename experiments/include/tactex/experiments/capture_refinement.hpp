#pragma once
// Offline refinement of a recorded capture (refinement issue, `tactex refine`): the researcher who
// recorded pushes on a real robot (or imported a capture) gets what an exploration run gives,
// without a simulator or a planner. SceneTracker follows every state of the capture (change sets,
// tracking, model merging; the pushes are the capture's own, for "not movable"), then every
// movable object's poses are refined over all its views and its model rebuilt (refine.enabled).
// The result is an ExploreResult, so writeExploreOutputs writes the same outputs and summary keys.

#include <tactex/experiments/explorer.hpp>
#include <tactex/models/capture.hpp>

namespace tactex::experiments {

/// Objects: one per model the tracker made, in its order; stop reason "capture_end" (movable) or
/// "not_movable". Steps: one per transition in which a model moved or was pushed, with the
/// capture's action when it recorded one (kind: its type, else "unknown"). Uses the settings'
/// filter, perception.plane / candidates, tracking and refine sections. Throws InputError naming
/// the capture or the frame file on bad input, std::invalid_argument for settings that fail
/// validate().
ExploreResult refineCapture(const Capture& capture, const ExploreSettings& settings);

}  // namespace tactex::experiments
