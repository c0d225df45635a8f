#include "import_job.hpp"

#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/pcd_io.hpp>
#include <tactex/models/preview.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

namespace fs = std::filesystem;

namespace tactex {

std::string ImportOptions::validate() const {
  if (out.empty()) return "--out: an output folder is needed";
  if (!(frame_period > 0.0)) return "frame period must be positive";
  return "";
}

ImportSummary importPcd(const std::vector<std::string>& files, const ImportOptions& options) {
  if (const std::string problem = options.validate(); !problem.empty()) throw InputError(problem);
  if (files.empty()) throw InputError("import pcd: no files given");
  // Read and check everything before writing anything.
  std::vector<OrganizedCloud> clouds;
  std::optional<Intrinsics> K;
  for (const std::string& file : files) {
    clouds.push_back(readPcd(file));
    const Intrinsics k = intrinsicsOf(clouds.back(), file);
    if (!K) {
      K = k;
    } else if (k.width != K->width || k.height != K->height || std::abs(k.fx - K->fx) > 0.5 ||
               std::abs(k.fy - K->fy) > 0.5 || std::abs(k.cx - K->cx) > 0.5 || std::abs(k.cy - K->cy) > 0.5) {
      throw InputError(file, "its camera differs from the first file's (" + files.front() + ")");
    }
  }

  CaptureWriter writer(options.out, *K, std::nullopt);
  const fs::path preview = fs::path(writer.stagingFolder()) / "preview";
  fs::create_directories(preview);
  ImportSummary summary;
  for (size_t k = 0; k < clouds.size(); ++k) {
    RgbdFrame frame = frameOf(clouds[k]);
    frame.time = static_cast<double>(k) * options.frame_period;
    const int state = options.same_state ? 0 : static_cast<int>(k);
    writer.addFrame(frame, state);
    if (!options.same_state || k == 0) {
      char name[64];
      std::snprintf(name, sizeof(name), "depth_state%03d.png", state);
      writePngRgb(depthPreview(frame), (preview / name).string());
      if (!frame.color.empty()) {
        std::snprintf(name, sizeof(name), "color_state%03d.png", state);
        writePngRgb(frame.color, (preview / name).string());
      }
    }
    ++summary.frames;
    summary.states = state + 1;
  }
  writer.commit();
  summary.fx = K->fx;
  summary.fy = K->fy;
  summary.cx = K->cx;
  summary.cy = K->cy;
  return summary;
}

}  // namespace tactex
