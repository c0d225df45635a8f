#include "track_job.hpp"

#include <tactex/models/action_io.hpp>
#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/ply_io.hpp>
#include <tactex/models/pose_error.hpp>
#include <tactex/models/preview.hpp>
#include <tactex/models/scene_io.hpp>
#include <tactex/perception/mask_scores.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

namespace fs = std::filesystem;
using nlohmann::json;

namespace tactex {

std::string TrackOptions::validate() const {
  if (capture.empty()) return "a capture folder is needed";
  if (const std::string p = tracker.validate(); !p.empty()) return p;
  return "";
}

namespace {

using perception::Observation;

json matrix(const Isometry3& T) {
  const auto m = toRowMajor(T);
  return json(std::vector<double>(m.begin(), m.end()));
}

json scoresJson(const perception::MaskScores& s) {
  return {{"recall", s.recall}, {"false_positive_rate", s.false_positive_rate}, {"precision", s.precision},
          {"iou", s.iou}, {"truth_pixels", s.truth_pixels}, {"labelled_pixels", s.labelled_pixels}};
}

Image<Rgb8> picture(const Observation& o) { return o.frame.color.empty() ? depthPreview(o.frame) : o.frame.color; }

/// Ground truth of one state, read only to score.
struct Truth {
  Image<std::uint16_t> instance;  // first frame's mask, empty when none
};

}  // namespace

TrackSummary trackCapture(const TrackOptions& options) {
  if (options.scene.empty()) return trackCapture(options, nullptr);
  const Scene scene = loadScene(options.scene);
  return trackCapture(options, &scene);
}

TrackSummary trackCapture(const TrackOptions& options, const Scene* scene) {
  if (const std::string problem = options.validate(); !problem.empty()) throw InputError(problem);
  const auto t0 = std::chrono::steady_clock::now();
  const Capture capture = readCapture(options.capture);
  const int states = capture.stateCount();
  if (states < 1) throw InputError(options.capture, "the capture has no frames");
  const PinholeCamera camera = capture.camera();

  // Observations (perception's view) and, apart, the ground truth.
  std::vector<Observation> views;
  std::vector<Truth> truth(static_cast<size_t>(states));
  for (int s = 0; s < states; ++s)
    views.push_back(perception::observeCaptureState(capture, s, options.tracker.observation, &truth[static_cast<size_t>(s)].instance));
  const std::vector<std::optional<Eigen::Vector3d>> pushed = pushPointsCamera(capture);

  perception::SceneTracker tracker(camera, options.tracker);
  tracker.start(std::move(views.front()));
  TrackSummary summary;
  summary.states = states;
  for (int s = 1; s < states; ++s)
    summary.steps.push_back(tracker.step(std::move(views[static_cast<size_t>(s)]), pushed[static_cast<size_t>(s - 1)]));

  // Scores. A model is the true object its change sets fall on most.
  std::map<std::uint16_t, const CaptureObject*> by_mask;
  for (const CaptureObject& o : capture.objects) by_mask[o.mask_value] = &o;
  const bool have_masks = !truth.front().instance.empty() && !by_mask.empty();
  json j;
  j["capture"] = fs::absolute(options.capture).string();
  j["states"] = states;
  j["plane"] = {{"status", perception::toString(tracker.plane().status)}};
  if (tracker.plane().status == perception::PlaneFitStatus::kOk) {  // n . p + d = 0, camera frame, n towards the camera
    const Eigen::Vector3d& n = tracker.plane().plane.normal;
    j["plane"]["normal"] = {n.x(), n.y(), n.z()};
    j["plane"]["d"] = tracker.plane().plane.d;
  }
  j["models"] = json::array();
  const Isometry3 T_world_camera = capture.T_world_camera.value_or(Isometry3::Identity());
  std::vector<Image<std::uint16_t>> labels(static_cast<size_t>(options.pictures ? states : 0),
                                           Image<std::uint16_t>(camera.K.width, camera.K.height, 0));
  for (size_t model_index = 0; model_index < tracker.models().size(); ++model_index) {
    const perception::ObjectModel& model = tracker.models()[model_index];
    TrackedModelSummary ms;
    ms.id = model.id();
    ms.movable = model.movable;
    const CaptureObject* matched = nullptr;
    if (have_masks) {
      std::map<std::uint16_t, size_t> votes;
      for (const perception::ModelTransition& t : model.transitions()) {
        for (auto i : t.minus_pixels) ++votes[truth[static_cast<size_t>(t.from_state)].instance.data[i]];
        for (auto i : t.plus_pixels) ++votes[truth[static_cast<size_t>(t.from_state + 1)].instance.data[i]];
      }
      votes.erase(0);
      if (!votes.empty()) {
        const auto best = std::max_element(votes.begin(), votes.end(), [](auto& a, auto& b) { return a.second < b.second; });
        if (by_mask.count(best->first)) matched = by_mask[best->first];
      }
    }
    if (matched) ms.truth = matched->id, ms.symmetric = matched->symmetric;
    const std::vector<PoseVector>* poses = nullptr;
    if (matched && capture.ground_truth_poses.count(matched->id) && capture.T_world_camera)
      poses = &capture.ground_truth_poses.at(matched->id);
    Vec3 centroid_object = Vec3::Zero();  // without the scene, errors are measured at the mesh origin
    if (scene && matched)
      for (const SceneObject& o : scene->objects)
        if (o.id == matched->id) centroid_object = objectCentroid(o);

    json mj = {{"id", ms.id}, {"truth", ms.truth.empty() ? json(nullptr) : json(ms.truth)}, {"movable", ms.movable},
               {"points", model.size()}, {"symmetric", ms.symmetric}};
    mj["transitions"] = json::array();
    for (const perception::ModelTransition& t : model.transitions()) {
      ++ms.pushes;
      json tj = {{"from_state", t.from_state}, {"minus", t.minus_pixels.size()}, {"plus", t.plus_pixels.size()},
                 {"tracked", t.tracked}, {"T_motion_camera", matrix(t.T_motion)}};
      if (t.tracked) ++ms.tracked;
      if (poses) {  // untracked estimates are scored too (diagnosis) but stay out of the summary
        const Isometry3 T_world_obj_old = fromPoseVector((*poses)[static_cast<size_t>(t.from_state)]);
        const Isometry3 T_world_obj_new = fromPoseVector((*poses)[static_cast<size_t>(t.from_state + 1)]);
        const Isometry3 T_world_obj_estimate = T_world_camera * t.T_motion * T_world_camera.inverse() * T_world_obj_old;
        const PoseError e = poseError(T_world_obj_estimate, T_world_obj_new, centroid_object, ms.symmetric);
        if (t.tracked) {
          ms.translation_errors.push_back(e.translation);
          ms.rotation_errors_deg.push_back(e.rotation * 180.0 / M_PI);
        }
        tj["error"] = {{"translation_m", e.translation}, {"rotation_deg", e.rotation * 180.0 / M_PI},
                       {"measured_at", scene ? "true centroid" : "object frame origin"}};
      }
      mj["transitions"].push_back(tj);
    }
    mj["states"] = json::array();
    if (model.size() > 0)
      for (int s = 0; s < states; ++s) {
        json sj = {{"state", s}, {"T_camera_obj", matrix(model.T_camera_obj(s))}};
        const perception::ProjectedMask projected = tracker.projectedMask(model, s);
        if (options.pictures) {  // the segmentation picture's labels: model k is k + 1
          Image<std::uint16_t>& label = labels[static_cast<size_t>(s)];
          for (size_t i = 0; i < label.size(); ++i)
            if (projected.mask.data[i]) label.data[i] = static_cast<std::uint16_t>(model_index + 1);
        }
        if (matched && have_masks) {
          const Image<std::uint16_t>& gt = truth[static_cast<size_t>(s)].instance;
          const perception::MaskScores plain = perception::scoreMask(projected.mask, gt, matched->mask_value);
          sj["projected"] = scoresJson(plain);
          const Image<std::uint8_t> partial = tracker.partialMask(model, s);
          const perception::MaskScores part = perception::scoreMask(partial, gt, matched->mask_value);
          if (part.labelled_pixels > 0) {
            sj["partial"] = scoresJson(part);
            ms.partial_labelled += part.labelled_pixels;
            ms.partial_correct += part.true_positives;
            ms.partial_truth += part.truth_pixels;
          }
          if (s == states - 1) {
            ms.final_recall = plain.recall, ms.final_false_positive_rate = plain.false_positive_rate, ms.final_iou = plain.iou;
            if (options.grabcut) {
              const perception::MaskScores g = perception::scoreMask(
                  perception::refineWithGrabCut(projected.mask, tracker.observations()[static_cast<size_t>(s)].frame.color),
                  gt, matched->mask_value);
              sj["grabcut"] = scoresJson(g);
              ms.final_recall_grabcut = g.recall, ms.final_false_positive_rate_grabcut = g.false_positive_rate;
              ms.final_iou_grabcut = g.iou;
            }
          }
        }
        mj["states"].push_back(sj);
      }
    j["models"].push_back(mj);
    summary.models.push_back(std::move(ms));
  }
  j["steps"] = json::array();
  for (const perception::StepReport& r : summary.steps) {
    const perception::TrackingResult& tr = r.tracking;
    j["steps"].push_back(
        {{"from_state", r.from_state}, {"outcome", perception::toString(r.outcome)}, {"model", r.model},
         {"new_model", r.new_model},
         {"change_sets", {{"minus", r.minus}, {"plus", r.plus}, {"enlarged_with_state", r.enlarged_with},
                          {"compared", r.change_sets.compared}, {"color_changes", r.change_sets.color_changes}}},
         {"tracking", {{"status", perception::toString(tr.status)}, {"check", perception::toString(tr.check)},
                       {"T_motion_camera", matrix(tr.T_motion)}, {"fitness", tr.fitness}, {"inlier_rmse_m", tr.inlier_rmse},
                       {"iterations", tr.iterations}, {"inverse_rotation_deg", tr.inverse_rotation_deg},
                       {"inverse_translation_m", tr.inverse_translation}, {"inverse_displacement_m", tr.inverse_displacement},
                       {"inverse_displacement_plus_m", tr.inverse_displacement_plus},
                       {"averaged", tr.averaged}, {"tilt_deg", r.tilt_deg}, {"free_space", r.free_space}}},
         {"seconds", {{"change_sets", r.seconds_change_sets}, {"tracking", r.seconds_tracking}, {"model", r.seconds_model},
                      {"total", r.seconds_total}}}});
    json others = json::array();  // other models the same transition moved, registered apart
    for (const perception::StepReport::OtherMotion& other : r.also_moved)
      others.push_back({{"model", other.model}, {"minus", other.minus}, {"tracked", other.tracked},
                        {"T_motion_camera", matrix(other.T_motion)}, {"free_space", other.free_space}});
    j["steps"].back()["also_moved"] = others;
  }
  summary.seconds_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  j["seconds_total"] = summary.seconds_total;
  if (options.out.empty()) return summary;

  writeFolderAtomically(options.out, "track.json", "track output", [&](const std::string& staging) {
    const fs::path dir(staging);
    fs::create_directories(dir / "models");
    const auto& models = tracker.models();
    const auto& obs = tracker.observations();
    for (const perception::ObjectModel& m : models)
      writePointsPly((dir / "models" / (m.id() + ".ply")).string(), m.points(), m.normals(), m.colors());
    if (options.pictures) {
      for (const perception::StepReport& r : summary.steps) {  // thesis Fig. 3.1 / 3.4
        Image<Rgb8> old_view = picture(obs[static_cast<size_t>(r.from_state)]);
        Image<Rgb8> new_view = picture(obs[static_cast<size_t>(r.from_state + 1)]);
        for (const perception::ObjectModel& m : models)
          for (const perception::ModelTransition& t : m.transitions())
            if (t.from_state == r.from_state) {
              tintMask(old_view, perception::pixelMask(old_view.width, old_view.height, t.minus_pixels), Rgb8{30, 60, 255}, 0.8);
              tintMask(new_view, perception::pixelMask(new_view.width, new_view.height, t.plus_pixels), Rgb8{255, 30, 30}, 0.8);
            }
        drawText(old_view, "state " + std::to_string(r.from_state) + ": disappearing (C-)", 8, 20);
        drawText(new_view, "state " + std::to_string(r.from_state + 1) + ": appearing (C+)", 8, 20);
        writePngRgb(sideBySide({old_view, new_view}), (dir / previewFileName("changes", r.from_state)).string());
      }
      for (int s = 0; s < states; ++s) {
        Image<Rgb8> seg = maskOverlay(picture(obs[static_cast<size_t>(s)]), labels[static_cast<size_t>(s)], 0.55);
        drawText(seg, "state " + std::to_string(s) + ": models projected", 8, 20);
        writePngRgb(seg, (dir / previewFileName("segmentation", s)).string());
      }
    }
    std::ofstream(dir / "track.json") << j.dump(1) << "\n";
  });
  return summary;
}

}  // namespace tactex
