#include "refine_job.hpp"

#include <tactex/experiments/capture_refinement.hpp>
#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/scene_io.hpp>

#include <filesystem>
#include <memory>

namespace tactex {

std::string RefineOptions::validate() const {
  if (capture.empty()) return "a capture folder is needed";
  if (out.empty()) return "--out is required";
  return "";
}

ExploreSummary runRefine(const RefineOptions& options) {
  if (const std::string p = options.validate(); !p.empty()) throw InputError("refine: " + p);
  experiments::ExploreSettings settings =
      options.config.empty() ? experiments::ExploreSettings{} : experiments::loadExploreSettings(options.config);
  if (options.seed) settings.seed = *options.seed;
  if (!options.refine) settings.refine.enabled = false;
  if (const std::string p = settings.validate(); !p.empty()) throw InputError(options.config.empty() ? "refine" : options.config, p);
  // Everything read and checked before anything is written.
  const Capture capture = readCapture(options.capture);
  std::unique_ptr<Scene> scene;
  if (!options.scene.empty()) scene = std::make_unique<Scene>(loadScene(options.scene));

  ExploreSummary summary;
  writeFolderAtomically(options.out, "summary.json", "refine output", [&](const std::string& staging) {
    summary.result = experiments::refineCapture(capture, settings);
    experiments::ExploreRunInfo info;
    info.scene = "capture " + std::filesystem::absolute(options.capture).string() + (scene ? " (scene " + options.scene + ")" : "");
    info.seed = settings.seed;
    info.pictures = options.pictures;
    info.capture = capture.root;
    if (scene) {
      info.true_objects = &scene->objects;
      info.table_size = scene->table.size;
    }
    summary.scores = experiments::writeExploreOutputs(staging, summary.result, settings, info);
  });
  return summary;
}

}  // namespace tactex
