#include "explore_report.hpp"

#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/preview.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace tactex::experiments {

namespace {

using nlohmann::json;

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t a = bytes[i], b = i + 1 < bytes.size() ? bytes[i + 1] : 0, c = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t n = (a << 16) | (b << 8) | c;
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? table[n & 63] : '=';
  }
  return out;
}

cv::Mat toMat(const Image<Rgb8>& image) {
  cv::Mat m(image.height, image.width, CV_8UC3);
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) {
      const Rgb8& p = image(u, v);
      m.at<cv::Vec3b>(v, u) = cv::Vec3b(p.b, p.g, p.r);
    }
  return m;
}

std::string img(const cv::Mat& m, const std::string& alt, int width = 0) {
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", m, png)) throw std::runtime_error("report: cannot encode a picture");
  return "<img alt=\"" + alt + "\" src=\"data:image/png;base64," + base64(png) + "\"" +
         (width > 0 ? " width=\"" + std::to_string(width) + "\"" : "") + ">";
}

std::string esc(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

std::string num(const json& j, double scale = 1.0, int digits = 3) {
  if (!j.is_number()) return "&ndash;";
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  o << j.get<double>() * scale;
  return o.str();
}

const json& at(const json& j, const char* a, const char* b = nullptr) {
  static const json none;
  if (!j.is_object() || !j.contains(a)) return none;
  if (!b) return j.at(a);
  const json& k = j.at(a);
  return k.is_object() && k.contains(b) ? k.at(b) : none;
}

/// The observation of `state` with `model`'s projected mask tinted, cropped around the mask (or
/// the whole image), at most 220 px wide.
cv::Mat maskThumbnail(const perception::SceneTracker& tracker, const perception::ObjectModel& model, int state) {
  Image<Rgb8> picture = viewPicture(tracker.observations()[static_cast<size_t>(state)]);
  const Image<std::uint8_t> mask = tracker.projectedMask(model, state).mask;
  int u0 = picture.width, v0 = picture.height, u1 = -1, v1 = -1;
  for (int v = 0; v < mask.height; ++v)
    for (int u = 0; u < mask.width; ++u) {
      if (!mask(u, v)) continue;
      Rgb8& p = picture(u, v);
      p = Rgb8{static_cast<std::uint8_t>((p.r + 2 * 40) / 3), static_cast<std::uint8_t>((p.g + 2 * 220) / 3),
               static_cast<std::uint8_t>((p.b + 2 * 60) / 3)};
      u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
    }
  cv::Mat m = toMat(picture);
  if (u1 >= u0) {  // a square crop around the mask with a margin
    const int side = std::max({u1 - u0, v1 - v0, 40}) + 40;
    const int cu = (u0 + u1) / 2, cv_ = (v0 + v1) / 2;
    cv::Rect r(cu - side / 2, cv_ - side / 2, side, side);
    r &= cv::Rect(0, 0, m.cols, m.rows);
    m = m(r).clone();
  }
  cv::Mat out;
  const double scale = 160.0 / std::max(m.cols, m.rows);
  cv::resize(m, out, cv::Size(), scale, scale, cv::INTER_AREA);
  return out;
}

/// The model's points (world frame at its last state) drawn orthographically along three
/// directions: from above, from the front (-y), from the side (+x); z-buffered squares, shaded by
/// the normal's facing when known.
cv::Mat modelViews(const perception::ObjectModel& model, const Isometry3& T_world_camera, int state) {
  const Eigen::Isometry3f T = (T_world_camera * model.T_camera_obj(state)).cast<float>();
  const std::vector<Eigen::Vector3f>& points = model.pointsAt(state);
  const bool current = &points == &model.points();
  std::vector<Eigen::Vector3f> world;
  for (const Eigen::Vector3f& p : points) world.push_back(T * p);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
  for (const Eigen::Vector3f& p : world) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const int size = 180;
  const float extent = std::max(1e-3f, (hi - lo).maxCoeff()) * 1.15f;
  const Eigen::Vector3f mid = 0.5f * (lo + hi);
  // view: image right, image up, towards the viewer
  const std::array<std::array<Eigen::Vector3f, 3>, 3> views{{{Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), Eigen::Vector3f::UnitZ()},
                                                             {Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitZ(), -Eigen::Vector3f::UnitY()},
                                                             {Eigen::Vector3f::UnitY(), Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitX()}}};
  std::vector<cv::Mat> panels;
  for (const auto& [right, up, toward] : views) {
    cv::Mat panel(size, size, CV_8UC3, cv::Scalar(250, 250, 250));
    std::vector<float> zbuf(static_cast<size_t>(size * size), -std::numeric_limits<float>::infinity());
    for (size_t k = 0; k < world.size(); ++k) {
      const Eigen::Vector3f q = world[k] - mid;
      const int u = static_cast<int>(std::lround((q.dot(right) / extent + 0.5f) * (size - 1)));
      const int v = static_cast<int>(std::lround((0.5f - q.dot(up) / extent) * (size - 1)));
      const float z = q.dot(toward);
      Rgb8 c{120, 120, 120};
      if (current && k < model.colors().size()) c = model.colors()[k];
      float shade = 1.0f;
      if (current && k < model.normals().size() && model.normals()[k].allFinite())
        shade = 0.45f + 0.55f * std::abs((T.linear() * model.normals()[k]).dot(toward));
      const cv::Vec3b bgr(static_cast<std::uint8_t>(c.b * shade), static_cast<std::uint8_t>(c.g * shade), static_cast<std::uint8_t>(c.r * shade));
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= size || vv >= size) continue;
          float& zb = zbuf[static_cast<size_t>(vv * size + uu)];
          if (z > zb) zb = z, panel.at<cv::Vec3b>(vv, uu) = bgr;
        }
    }
    panels.push_back(panel);
  }
  cv::Mat out;
  cv::hconcat(panels, out);
  return out;
}

}  // namespace

Image<Rgb8> viewPicture(const perception::Observation& view) {
  return view.frame.color.empty() ? depthPreview(view.frame) : view.frame.color;
}

Image<std::uint16_t> modelLabels(const perception::SceneTracker& tracker, int state) {
  const perception::Observation& view = tracker.observations().at(static_cast<size_t>(state));
  Image<std::uint16_t> labels(view.width(), view.height(), 0);
  for (size_t k = 0; k < tracker.models().size(); ++k) {
    const perception::ObjectModel& m = tracker.models()[k];
    if (m.size() == 0 || !m.knowsState(state)) continue;
    const Image<std::uint8_t> mask = tracker.projectedMask(m, state).mask;
    for (size_t i = 0; i < labels.size(); ++i)
      if (mask.data[i]) labels.data[i] = static_cast<std::uint16_t>(k + 1);
  }
  return labels;
}

void writeExploreReport(const std::string& path, const ExploreResult& result, const json& summary) {
  if (!result.tracker) throw std::invalid_argument("writeExploreReport: the result holds no tracker");
  const perception::SceneTracker& tracker = *result.tracker;
  const int last = static_cast<int>(tracker.observations().size()) - 1;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>tactex explore: " << esc(summary.value("scene", ""))
    << "</title>\n<style>body{font-family:sans-serif;margin:1.5em;max-width:1200px}table{border-collapse:collapse;margin:.5em 0}"
       "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right;font-size:90%}th{background:#eee}"
       ".strip{display:flex;flex-wrap:wrap;gap:4px}.strip figure{margin:0;font-size:75%;text-align:center}"
       "h2{border-top:1px solid #aaa;padding-top:.5em}</style></head><body>\n";
  h << "<h1>tactex explore</h1>\n<p>Scene <b>" << esc(summary.value("scene", "")) << "</b>, seed " << summary.value("seed", 0)
    << ", status " << esc(summary.value("status", "")) << ", " << summary.value("states", 0) << " states, "
    << num(summary["wall_time_s"], 1.0, 1) << " s wall time (sensing " << num(at(summary, "time_split_s", "sensing"), 1.0, 1)
    << ", perception " << num(at(summary, "time_split_s", "perception"), 1.0, 1) << ", planning "
    << num(at(summary, "time_split_s", "planning"), 1.0, 1) << ", physics " << num(at(summary, "time_split_s", "physics"), 1.0, 1)
    << "). Support plane error " << num(at(summary, "table_plane", "angle_error_deg"), 1.0, 2) << " deg, "
    << num(at(summary, "table_plane", "distance_error_m"), 1e3, 1) << " mm.</p>\n";
  {  // the scene: first and last state, models projected into the last
    const auto picture = [&](int s) { return viewPicture(tracker.observations()[static_cast<size_t>(s)]); };
    const Image<std::uint16_t> labels = modelLabels(tracker, last);
    h << "<div class=\"strip\"><figure>" << img(toMat(picture(0)), "the first state", 480) << "<figcaption>state 0</figcaption></figure>"
      << "<figure>" << img(toMat(maskOverlay(picture(last), labels, 0.55)), "models projected into the last state", 480)
      << "<figcaption>state " << last << ": every model projected</figcaption></figure></div>\n";
  }
  h << "<table><tr><th>object</th><th>true</th><th>movable</th><th>stop</th><th>pushes</th><th>recall</th><th>false pos.</th>"
       "<th>IoU</th><th>points</th><th>Chamfer mm</th><th>p95 mm</th><th>complete</th></tr>\n";
  for (const json& o : summary["objects"])
    h << "<tr><td>" << esc(o["id"].is_string() ? o["id"].get<std::string>() : "-") << "</td><td>" << esc(o.value("true_id", "-"))
      << "</td><td>" << (o.value("movable", false) ? "yes" : "no") << "</td><td>" << esc(o.value("stop_reason", "")) << "</td><td>"
      << o.value("pushes", 0) << "</td><td>" << num(at(o, "segmentation", "recall")) << "</td><td>"
      << num(at(o, "segmentation", "false_positive_rate")) << "</td><td>" << num(at(o, "segmentation", "iou")) << "</td><td>"
      << num(at(o, "model", "points"), 1.0, 0) << "</td><td>" << num(at(o, "model", "chamfer_mean_m"), 1e3, 2) << "</td><td>"
      << num(at(o, "model", "chamfer_p95_m"), 1e3, 2) << "</td><td>" << num(at(o, "model", "completeness"), 1.0, 2) << "</td></tr>\n";
  h << "</table>\n<p>Push error medians: translation " << num(at(summary, "push_error", "translate_median_m"), 1e3, 1)
    << " mm, rotation " << num(at(summary, "push_error", "rotate_median_deg"), 1.0, 1) << " deg; tracking "
    << num(at(summary, "tracking_error", "median_trans_m"), 1e3, 2) << " mm / " << num(at(summary, "tracking_error", "median_rot_deg"), 1.0, 2)
    << " deg. Not found: " << esc(at(summary, "unmatched_true_objects").dump()) << ".</p>\n";

  for (size_t index = 0; index < result.objects.size() && index < summary["objects"].size(); ++index) {
    const ExploredObject& eo = result.objects[index];
    const json& o = summary["objects"][index];
    h << "<h2>" << esc(eo.id.empty() ? "candidate " + eo.candidate : eo.id) << (o.contains("true_id") ? " = " + esc(o["true_id"]) : "")
      << "</h2>\n<p>" << (eo.movable ? "movable" : "not movable") << ", " << eo.pushes << " push(es), stopped by "
      << esc(toString(eo.stop_reason)) << ", perceived rotation " << num(json(eo.rotation_deg), 1.0, 0) << " deg.</p>\n";
    const perception::ObjectModel* model = nullptr;
    for (const perception::ObjectModel& m : tracker.models())
      if (m.id() == eo.id) model = &m;
    if (model && model->size() > 0) {
      h << "<div class=\"strip\">";
      std::vector<int> states{eo.first_state};
      for (const int k : eo.steps)
        if (result.steps[static_cast<size_t>(k)].executed) states.push_back(result.steps[static_cast<size_t>(k)].from_state + 1);
      std::sort(states.begin(), states.end());
      states.erase(std::unique(states.begin(), states.end()), states.end());
      for (const int s : states)
        if (model->knowsState(s))
          h << "<figure>" << img(maskThumbnail(tracker, *model, s), "mask in state " + std::to_string(s)) << "<figcaption>state "
            << s << "</figcaption></figure>";
      h << "</div>\n<p>The model (" << model->size() << " points) from above, the front and the side:</p>"
        << img(modelViews(*model, result.T_world_camera, last), "model views") << "\n";
    }
    h << "<table><tr><th>state</th><th>push</th><th>status</th><th>planned dx, dy mm / deg</th><th>executed</th>"
         "<th>push error mm / deg</th><th>tracking error mm / deg</th><th>recall</th><th>false pos.</th></tr>\n";
    for (const json& st : o["steps"]) {
      const auto motion = [&](const json& m) {
        if (!m.is_object()) return std::string("&ndash;");
        return num(m["dx_m"], 1e3, 1) + ", " + num(m["dy_m"], 1e3, 1) + " / " + num(m["dtheta_deg"], 1.0, 1);
      };
      const auto error = [&](const json& e) {
        if (!e.is_object()) return std::string("&ndash;");
        return num(e["trans_m"], 1e3, 1) + " / " + num(e["rot_deg"], 1.0, 1);
      };
      h << "<tr><td>" << st.value("state", 0) << "</td><td>" << esc(st.value("action", "")) << "</td><td style=\"text-align:left\">"
        << esc(st.value("status", "")) << "</td><td>" << motion(at(st, "planned")) << "</td><td>" << motion(at(st, "executed"))
        << "</td><td>" << error(at(st, "push_error")) << "</td><td>" << error(at(st, "tracking_error")) << "</td><td>"
        << num(at(st, "segmentation", "recall")) << "</td><td>" << num(at(st, "segmentation", "false_positive_rate")) << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  if (!result.warnings.empty()) {
    h << "<h2>Warnings</h2><ul>";
    for (const std::string& w : result.warnings) h << "<li>" << esc(w) << "</li>";
    h << "</ul>\n";
  }
  h << "<p style=\"color:#777\">Written by tactex explore; the numbers are those of summary.json.</p></body></html>\n";
  const std::string text = h.str();
  writeFileAtomically(path, [&](std::ostream& out) { out << text; }, false);
}

}  // namespace tactex::experiments
