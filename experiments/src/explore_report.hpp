#pragma once
// report.html of `tactex explore`: one self-contained page (pictures embedded as PNG data URIs) of
// the scene, each object's segmentation over its pushes, its model from three rendered views, and
// the push and tracking errors. Private to experiments: it reads the summary JSON it is given.

#include <tactex/experiments/explorer.hpp>

#include <nlohmann/json.hpp>

#include <string>

namespace tactex::experiments {

/// What a view shows: its colour image, or its depth preview when it has none.
Image<Rgb8> viewPicture(const perception::Observation& view);

/// Per pixel of `state`'s view: k + 1 where model k's projected mask lies (later models on top), 0 elsewhere.
Image<std::uint16_t> modelLabels(const perception::SceneTracker& tracker, int state);

/// Writes `path` atomically from the run and its summary (summary.json's contents).
void writeExploreReport(const std::string& path, const ExploreResult& result, const nlohmann::json& summary);

}  // namespace tactex::experiments
