#include "import_job.hpp"

#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/pcd_io.hpp>
#include <tactex/models/preview.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;

namespace tactex {

std::string ImportOptions::validate() const {
  if (out.empty()) return "--out: an output folder is needed";
  if (!(frame_period > 0.0)) return "frame period must be positive";
  return "";
}

namespace {

/// Writes frames (already read and checked) as a capture with depth / colour previews per state.
ImportSummary writeImport(const std::vector<RgbdFrame>& frames, const Intrinsics& K, double depth_scale,
                          const ImportOptions& options) {
  CaptureWriter writer(options.out, K, std::nullopt, depth_scale);
  const fs::path preview = fs::path(writer.stagingFolder()) / "preview";
  fs::create_directories(preview);
  ImportSummary summary;
  for (size_t k = 0; k < frames.size(); ++k) {
    RgbdFrame frame = frames[k];
    frame.time = static_cast<double>(k) * options.frame_period;
    const int state = options.same_state ? 0 : static_cast<int>(k);
    writer.addFrame(frame, state);
    if (!options.same_state || k == 0) {
      writePngRgb(depthPreview(frame), (preview / previewFileName("depth", state)).string());
      if (!frame.color.empty()) writePngRgb(frame.color, (preview / previewFileName("color", state)).string());
    }
    ++summary.frames;
    summary.states = state + 1;
  }
  writer.commit();
  summary.fx = K.fx;
  summary.fy = K.fy;
  summary.cx = K.cx;
  summary.cy = K.cy;
  return summary;
}

bool sameCamera(const Intrinsics& a, const Intrinsics& b) {
  return a.width == b.width && a.height == b.height && std::abs(a.fx - b.fx) <= 0.5 && std::abs(a.fy - b.fy) <= 0.5 &&
         std::abs(a.cx - b.cx) <= 0.5 && std::abs(a.cy - b.cy) <= 0.5;
}

/// A number inside <tag>...</tag> within the <section> of a grabber XML file.
double xmlNumber(const std::string& xml, const std::string& section, const std::string& tag, const std::string& file) {
  std::smatch s;
  if (!std::regex_search(xml, s, std::regex("<" + section + ">([\\s\\S]*?)</" + section + ">")))
    throw InputError(file, "no <" + section + "> section");
  const std::string body = s[1].str();
  std::smatch m;
  if (!std::regex_search(body, m, std::regex("<" + tag + ">\\s*([-+0-9.eE]+)\\s*</" + tag + ">")))
    throw InputError(file, "no <" + tag + "> number in <" + section + ">");
  return std::stod(m[1].str());
}

}  // namespace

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

  std::vector<RgbdFrame> frames;
  for (const OrganizedCloud& cloud : clouds) frames.push_back(frameOf(cloud));
  return writeImport(frames, *K, 0.001, options);
}

ImportSummary importTiff(const std::string& folder, const ImportOptions& options) {
  if (const std::string problem = options.validate(); !problem.empty()) throw InputError(problem);
  if (!fs::is_directory(folder)) throw InputError(folder, "not a folder");
  std::vector<std::string> stems;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    const std::string suffix = "_depth.tiff";
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      stems.push_back((fs::path(folder) / name.substr(0, name.size() - suffix.size())).string());
  }
  std::sort(stems.begin(), stems.end());
  if (stems.empty()) throw InputError(folder, "no *_depth.tiff files");

  std::vector<RgbdFrame> frames;
  std::optional<Intrinsics> K;
  double scale = 0.0;
  for (const std::string& stem : stems) {
    const std::string xml_file = stem + ".xml";
    std::ifstream in(xml_file);
    if (!in) throw InputError(xml_file, "file not found (the intrinsics of " + stem + "_depth.tiff)");
    std::ostringstream text;
    text << in.rdbuf();
    const Image<std::uint16_t> raw = readImage16(stem + "_depth.tiff");
    Intrinsics k;
    k.width = raw.width;
    k.height = raw.height;
    k.fx = xmlNumber(text.str(), "depth", "focal_length_x", xml_file);
    k.fy = xmlNumber(text.str(), "depth", "focal_length_y", xml_file);
    k.cx = xmlNumber(text.str(), "depth", "principal_point_x", xml_file);
    k.cy = xmlNumber(text.str(), "depth", "principal_point_y", xml_file);
    const double z_factor = xmlNumber(text.str(), "depth", "z_multiplication_factor", xml_file);
    if (const std::string problem = k.validate(); !problem.empty()) throw InputError(xml_file, problem);
    if (!(z_factor > 0.0)) throw InputError(xml_file, "z_multiplication_factor must be positive");
    if (!K) {
      K = k;
      scale = z_factor;
    } else if (!sameCamera(k, *K) || std::abs(z_factor - scale) > 1e-12) {
      throw InputError(xml_file, "its camera differs from the first frame's (" + stems.front() + ".xml)");
    }
    RgbdFrame frame;
    frame.depth = Image<float>(raw.width, raw.height, 0.0f);
    frame.status = Image<DepthStatus>(raw.width, raw.height, DepthStatus::kNoMeasurement);
    for (size_t i = 0; i < raw.size(); ++i)
      if (raw.data[i] > 0) {
        frame.depth.data[i] = static_cast<float>(raw.data[i] * z_factor);
        frame.status.data[i] = DepthStatus::kValid;
      }
    const std::string rgb = stem + "_rgb.tiff";
    if (fs::exists(rgb)) {
      frame.color = readImageRgb(rgb);
      if (!frame.color.sameSize(raw.width, raw.height)) throw InputError(rgb, "its size differs from the depth image's");
    }
    frames.push_back(std::move(frame));
  }
  return writeImport(frames, *K, scale, options);
}

}  // namespace tactex
