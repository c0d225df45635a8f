#pragma once
// report.html of `tactex explore`: one self-contained page (pictures embedded as PNG data URIs) of
// the scene, each object's segmentation over its pushes, its model from three rendered views, and
// the push and tracking errors. Private to experiments: it reads the summary JSON it is given.

#include <tactex/experiments/explorer.hpp>

#include <nlohmann/json.hpp>

#include <string>

namespace tactex::experiments {

/// Writes `path` atomically from the run and its summary (summary.json's contents).
void writeExploreReport(const std::string& path, const ExploreResult& result, const nlohmann::json& summary);

}  // namespace tactex::experiments
