#include "explore_report.hpp"

#include <tactex/models/statistics.hpp>
#include <tactex/experiments/explore_output.hpp>
#include <tactex/experiments/surface_coverage.hpp>
#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/image_io.hpp>
#include <tactex/models/ply_io.hpp>
#include <tactex/models/pose_error.hpp>
#include <tactex/models/preview.hpp>
#include <tactex/perception/mask_scores.hpp>
#include <tactex/solvers/correspondence.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

namespace tactex::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kDeg = 180.0 / M_PI;
constexpr double kChamferCap = 0.05;             // m: model points farther from the true surface count as this

json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json motionJson(const PlanarMotion& m) { return {{"dx_m", m.dx}, {"dy_m", m.dy}, {"dtheta_deg", m.dtheta * kDeg}}; }

json scoresJson(const perception::MaskScores& s) {
  return {{"recall", s.recall}, {"false_positive_rate", s.false_positive_rate}, {"iou", s.iou}};
}

struct Truth {
  bool masks = false;
  std::vector<Image<std::uint16_t>> instance;      // per state, first frame
  std::map<std::uint16_t, const CaptureObject*> by_mask;
};

/// An 8-bit PNG, 255 on the mask.
void writeMaskPng(const Image<std::uint8_t>& mask, const std::string& path) {
  cv::Mat m(mask.height, mask.width, CV_8U, cv::Scalar(0));
  for (size_t i = 0; i < mask.size(); ++i)
    if (mask.data[i]) m.data[i] = 255;
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", m, png)) throw InputError(path, "cannot encode the mask");
  writeFileAtomically(path, [&](std::ostream& out) { out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size())); });
}

}  // namespace

ExploreScores writeExploreOutputs(const std::string& folder, const ExploreResult& result, const ExploreSettings& settings,
                                  const ExploreRunInfo& info) {
  if (!result.tracker) throw std::invalid_argument("writeExploreOutputs: the result holds no tracker");
  const fs::path dir(folder);
  const perception::SceneTracker& tracker = *result.tracker;
  const int states = static_cast<int>(tracker.observations().size());
  const int last = states - 1;
  const Isometry3& T_wc = result.T_world_camera;

  // Ground truth from the run's capture.
  Truth truth;
  Capture capture;
  const fs::path capture_dir = info.capture.empty() ? dir / "capture" : fs::path(info.capture);
  const bool have_capture = fs::exists(capture_dir / "capture.yaml");
  if (have_capture) {
    capture = readCapture(capture_dir.string());
    for (const CaptureObject& o : capture.objects) truth.by_mask[o.mask_value] = &o;
    for (int s = 0; s < states && s < capture.stateCount(); ++s) {
      const std::vector<size_t> frames = capture.framesOfState(s);
      truth.instance.push_back(frames.empty() ? Image<std::uint16_t>{} : loadFrame(capture, frames.front()).instance);
    }
    truth.masks = static_cast<int>(truth.instance.size()) == states && !truth.by_mask.empty() &&
                  std::all_of(truth.instance.begin(), truth.instance.end(), [](const auto& m) { return !m.empty(); });
  }
  const auto truePose = [&](const std::string& id, int state) -> std::optional<Isometry3> {
    const auto it = capture.ground_truth_poses.find(id);
    if (it == capture.ground_truth_poses.end() || state >= static_cast<int>(it->second.size())) return std::nullopt;
    return fromPoseVector(it->second[static_cast<size_t>(state)]);
  };
  const auto trueObject = [&](const std::string& id) -> const SceneObject* {
    if (!info.true_objects) return nullptr;
    for (const SceneObject& o : *info.true_objects)
      if (o.id == id) return &o;
    return nullptr;
  };
  const auto modelOf = [&](const std::string& id) -> const perception::ObjectModel* {
    for (const perception::ObjectModel& m : tracker.models())
      if (m.id() == id) return &m;
    return nullptr;
  };

  ExploreScores scores;
  json summary;
  summary["scene"] = info.scene;
  summary["seed"] = info.seed;
  summary["status"] = toString(result.status);
  summary["config"] = json::parse(exploreSettingsJson(settings));
  summary["wall_time_s"] = result.wall_seconds;
  summary["time_split_s"] = {{"sensing", result.seconds.sensing}, {"perception", result.seconds.perception},
                             {"planning", result.seconds.planning}, {"physics", result.seconds.physics},
                             {"refinement", result.seconds.refinement}};
  summary["states"] = states;
  {  // the perceived support against the true table plane z = 0
    const Vec3 z = result.T_world_plane.linear().col(2);
    if (tracker.plane().status == perception::PlaneFitStatus::kOk) {
      scores.plane_angle_error_deg = std::acos(std::clamp(z.z(), -1.0, 1.0)) * kDeg;
      const Vec3 o = result.T_world_plane.translation();
      double worst = 0.0;  // plane height at the table's corners (or the world origin)
      const Vec2 half = info.table_size ? Vec2(0.5 * *info.table_size) : Vec2::Zero();
      for (const double sx : {-1.0, 1.0})
        for (const double sy : {-1.0, 1.0}) {
          const Vec2 p(sx * half.x(), sy * half.y());
          const double h = o.z() - (z.x() * (p.x() - o.x()) + z.y() * (p.y() - o.y())) / z.z();
          worst = std::max(worst, std::abs(h));
        }
      scores.plane_distance_error_m = worst;
    }
    summary["table_plane"] = {{"status", perception::toString(tracker.plane().status)},
                              {"angle_error_deg", number(scores.plane_angle_error_deg)},
                              {"distance_error_m", number(scores.plane_distance_error_m)}};
  }
  summary["unreachable_candidates"] = result.unreachable;
  summary["warnings"] = result.warnings;

  std::vector<double> translate_errors, rotate_errors, tracking_t, tracking_r;
  std::vector<std::string> matched_ids;
  summary["objects"] = json::array();
  std::vector<json> step_records(result.steps.size());
  for (const ExploredObject& o : result.objects) {
    ObjectScore score;
    score.id = o.id;
    score.movable = o.movable;
    score.stop_reason = toString(o.stop_reason);
    score.pushes = o.pushes;
    json oj = {{"id", o.id.empty() ? json(nullptr) : json(o.id)}, {"candidate", o.candidate}, {"movable", o.movable},
               {"stop_reason", score.stop_reason}, {"pushes", o.pushes}, {"rotation_deg", o.rotation_deg},
               {"first_state", o.first_state}};
    const perception::ObjectModel* model = o.id.empty() ? nullptr : modelOf(o.id);
    const CaptureObject* matched = nullptr;
    if (model && truth.masks && model->size() > 0 && model->knowsState(o.first_state)) {
      // The true object with the largest overlap where the model was first segmented.
      const Image<std::uint8_t> mask = tracker.projectedMask(*model, o.first_state).mask;
      std::map<std::uint16_t, size_t> votes;
      const Image<std::uint16_t>& gt = truth.instance[static_cast<size_t>(o.first_state)];
      for (size_t i = 0; i < mask.size(); ++i)
        if (mask.data[i] && gt.data[i]) ++votes[gt.data[i]];
      size_t best = 0;
      for (const auto& [value, count] : votes)
        if (count > best && truth.by_mask.count(value)) best = count, matched = truth.by_mask.at(value);
    }
    if (matched) {
      score.true_id = matched->id;
      oj["true_id"] = matched->id;
      matched_ids.push_back(matched->id);
    }
    if (model) {
      score.points = model->size();
      const perception::ProjectedMask final_mask = tracker.projectedMask(*model, last);
      if (matched) {
        const perception::MaskScores s =
            perception::scoreMask(final_mask.mask, truth.instance[static_cast<size_t>(last)], matched->mask_value);
        score.recall = s.recall, score.false_positive_rate = s.false_positive_rate, score.iou = s.iou;
        oj["segmentation"] = scoresJson(s);
        // The thesis's Sec. 5.2.2 suggestion, reported beside: the projected mask refined by GrabCut on
        // the colour image, seeded from it.
        const perception::Observation& view = tracker.observations()[static_cast<size_t>(last)];
        if (!view.frame.color.empty() && final_mask.pixels > 0) {
          const perception::MaskScores g = perception::scoreMask(perception::refineWithGrabCut(final_mask.mask, view.frame.color),
                                                                 truth.instance[static_cast<size_t>(last)], matched->mask_value);
          oj["segmentation_grabcut"] = scoresJson(g);
          score.recall_grabcut = g.recall, score.false_positive_rate_grabcut = g.false_positive_rate;
        }
        size_t labelled = 0, correct = 0;
        for (int s2 = 0; s2 < states; ++s2) {
          const perception::MaskScores p =
              perception::scoreMask(tracker.partialMask(*model, s2), truth.instance[static_cast<size_t>(s2)], matched->mask_value);
          labelled += p.labelled_pixels, correct += p.true_positives;
        }
        oj["partial_segmentation_precision"] = labelled ? json(static_cast<double>(correct) / static_cast<double>(labelled)) : json(nullptr);
      }
      json mj = {{"points", model->size()}, {"segments", model->segments()}};
      const SceneObject* object = matched ? trueObject(matched->id) : nullptr;
      const std::optional<Isometry3> T_true = matched ? truePose(matched->id, last) : std::nullopt;
      if (object && T_true && model->size() > 0) {
        std::vector<Eigen::Vector3f> model_world;
        const Eigen::Isometry3f T = (T_wc * model->T_camera_obj(last)).cast<float>();
        for (const Eigen::Vector3f& p : model->pointsAt(last)) model_world.push_back(T * p);
        const solvers::NearestNeighborTarget surface(surfaceSamples(object->mesh, *T_true, 0.001, false), {},
                                                     static_cast<float>(kChamferCap));
        std::vector<double> d;
        solvers::TargetPoint hit;
        for (const Eigen::Vector3f& p : model_world)
          d.push_back(surface.find(p, static_cast<float>(kChamferCap), hit) ? std::sqrt(static_cast<double>(hit.squared_distance)) : kChamferCap);
        double mean = 0.0;
        for (const double x : d) mean += x;
        score.chamfer_mean_m = mean / static_cast<double>(d.size());
        score.chamfer_p95_m = percentile(d, 0.95);
        const SurfaceCoverage coverage(object->mesh, *T_true);
        score.completeness = coverage.share(model_world);
        // What perfect segmentation and tracking would reach from the run's views (not a bound: a
        // model's points beside the mask can cover more): the completeness, by the same rule, of an
        // oracle model holding every reliable depth point on the object's true mask in every state,
        // placed by the true poses.
        if (truth.masks) {
          std::vector<Eigen::Vector3f> oracle;
          for (int s2 = 0; s2 < states; ++s2) {
            const std::optional<Isometry3> T_s = truePose(matched->id, s2);
            if (!T_s) continue;
            const perception::Observation& view = tracker.observations()[static_cast<size_t>(s2)];
            const Image<std::uint16_t>& ids = truth.instance[static_cast<size_t>(s2)];
            if (!ids.sameSize(view.width(), view.height())) continue;
            const Eigen::Isometry3f T_last_camera = (*T_true * T_s->inverse() * T_wc).cast<float>();  // camera of s2 -> world at `last`
            for (int v = 0; v < view.height(); ++v)
              for (int u = 0; u < view.width(); ++u) {
                const Eigen::Vector3f& q = view.cloud.points[static_cast<size_t>(v) * static_cast<size_t>(view.width()) + static_cast<size_t>(u)];
                if (ids(u, v) == matched->mask_value && q.allFinite()) oracle.push_back(T_last_camera * q);
              }
          }
          if (!oracle.empty() && coverage.samples() > 0) mj["completeness_oracle"] = coverage.share(std::move(oracle));
        }
        mj["chamfer_mean_m"] = score.chamfer_mean_m;
        mj["chamfer_p95_m"] = score.chamfer_p95_m;
        mj["completeness"] = number(score.completeness);
      }
      oj["model"] = mj;
    }
    const Vec3 centroid_object = matched && trueObject(matched->id) ? objectCentroid(*trueObject(matched->id)) : Vec3::Zero();
    // Pose errors of the chain from state 0 (the model's frame), median over the states after the
    // object's first push: as tracked, and refined (the model's chain after refinement).
    if (o.refinement.ran) {
      const ObjectRefinement& r = o.refinement;
      oj["refinement"] = {{"status", perception::toString(r.status)}, {"solver_status", solvers::toString(r.solver_status)},
                          {"views", r.views}, {"view_states", r.view_states}, {"view_points", r.view_points}, {"priors", r.priors}, {"pairs", r.pairs}, {"outer_iterations", r.outer_iterations},
                          {"solver_iterations", r.solver_iterations}, {"initial_cost", r.initial_cost},
                          {"final_cost", r.final_cost}, {"seconds", r.seconds}};
      json turns = json::array();
      for (const perception::LinkTurnSearch& l : r.turn_searches)
        turns.push_back({{"state", l.state}, {"corrected", l.search.corrected}, {"turn_deg", l.search.turn_deg},
                         {"clashes_before", l.search.clashes_before}, {"clashes_after", l.search.clashes_after},
                         {"agreement_before", l.search.agreement_before}, {"agreement_after", l.search.agreement_after}});
      oj["refinement"]["turn_search"] = std::move(turns);
    }
    // The pose chain per state (the model's, refined when refinement ran, and as tracked), and its
    // errors from state 0 where the capture has the truth: per state, and the median over the
    // states after the object's first push ("pose_error").
    if (model && model->size() > 0) {
      const bool refined = o.refinement.ran;
      const std::vector<Isometry3>* sequential = refined ? &o.refinement.T_camera_obj_sequential : nullptr;
      const int last_state = refined ? static_cast<int>(sequential->size()) - 1 : model->lastState();
      const std::optional<Isometry3> T_true_0 = matched ? truePose(matched->id, 0) : std::nullopt;
      const bool at_centroid = matched && trueObject(matched->id);
      const auto error = [&](const Isometry3& T_camera_obj_s, const Isometry3& T_camera_obj_0, const Isometry3& T_true) {
        const Isometry3 T_estimate = T_wc * T_camera_obj_s * T_camera_obj_0.inverse() * T_wc.inverse() * *T_true_0;
        return poseError(T_estimate, T_true, centroid_object, matched->symmetric);
      };
      const auto matrix = [](const Isometry3& T) {
        const auto m = toRowMajor(T);
        return json(std::vector<double>(m.begin(), m.end()));
      };
      std::vector<double> seq_t, seq_r, ref_t, ref_r;
      json poses = json::array();
      for (int s2 = 0; s2 <= last_state; ++s2) {
        json pj = {{"state", s2}, {"T_camera_obj", matrix(model->T_camera_obj(s2))}};
        const Isometry3& T_seq = sequential ? (*sequential)[static_cast<size_t>(s2)] : model->T_camera_obj(s2);
        if (sequential) pj["T_camera_obj_sequential"] = matrix(T_seq);
        const std::optional<Isometry3> T_true = matched ? truePose(matched->id, s2) : std::nullopt;
        if (T_true && T_true_0) {
          const PoseError es = error(T_seq, sequential ? sequential->front() : model->T_camera_obj(0), *T_true);
          pj["error_sequential"] = {{"trans_m", es.translation}, {"rot_deg", es.rotation * kDeg}};
          if (s2 >= std::max(1, o.first_state)) seq_t.push_back(es.translation), seq_r.push_back(es.rotation * kDeg);
          if (refined) {
            const PoseError er = error(model->T_camera_obj(s2), model->T_camera_obj(0), *T_true);
            pj["error_refined"] = {{"trans_m", er.translation}, {"rot_deg", er.rotation * kDeg}};
            if (s2 >= std::max(1, o.first_state)) ref_t.push_back(er.translation), ref_r.push_back(er.rotation * kDeg);
          }
        }
        poses.push_back(pj);
      }
      oj["poses"] = poses;
      if (!seq_t.empty()) {
        score.sequential_trans_m = median(seq_t), score.sequential_rot_deg = median(seq_r);
        json pe = {{"sequential", {{"trans_m", score.sequential_trans_m}, {"rot_deg", score.sequential_rot_deg}}},
                   {"refined", nullptr}, {"states", seq_t.size()},
                   {"measured_at", at_centroid ? "true centroid" : "object frame origin"}};
        if (!ref_t.empty()) {
          score.refined_trans_m = median(ref_t), score.refined_rot_deg = median(ref_r);
          pe["refined"] = {{"trans_m", score.refined_trans_m}, {"rot_deg", score.refined_rot_deg}};
        }
        oj["pose_error"] = pe;
      }
    }
    // Steps, scored against the true motion.
    oj["steps"] = json::array();
    for (const int index : o.steps) {
      const ExploreStep& st = result.steps[static_cast<size_t>(index)];
      // "state": the state the push led to (for a push not executed, the one it would have).
      json sj = {{"state", st.from_state + 1}, {"action", st.kind}, {"status", st.status}};
      if (st.has_plan) sj["planned"] = motionJson(st.planned);
      if (st.tracked && st.moved_model == o.id) sj["perceived"] = motionJson(st.perceived);
      const std::optional<Isometry3> T_old = matched && st.executed ? truePose(matched->id, st.from_state) : std::nullopt;
      const std::optional<Isometry3> T_new = matched && st.executed ? truePose(matched->id, st.from_state + 1) : std::nullopt;
      if (T_old && T_new) {
        const Vec3 c_old = *T_old * centroid_object, c_new = *T_new * centroid_object;
        const PlanarMotion executed{c_new.x() - c_old.x(), c_new.y() - c_old.y(), std::remainder(yawOf(*T_new) - yawOf(*T_old), 2 * M_PI)};
        sj["executed"] = motionJson(executed);
        if (st.has_plan) {
          const double et = std::hypot(executed.dx - st.planned.dx, executed.dy - st.planned.dy);
          const double er = std::abs(std::remainder(executed.dtheta - st.planned.dtheta, 2 * M_PI)) * kDeg;
          sj["push_error"] = {{"trans_m", et}, {"rot_deg", er}};
          if (st.kind == "translate") translate_errors.push_back(et);
          if (st.kind == "rotate") rotate_errors.push_back(er);
        }
        if (st.tracked && st.moved_model == o.id) {
          const Isometry3 T_estimate = T_wc * st.report.tracking.T_motion * T_wc.inverse() * *T_old;
          const PoseError e = poseError(T_estimate, *T_new, centroid_object, matched->symmetric);
          sj["tracking_error"] = {{"trans_m", e.translation}, {"rot_deg", e.rotation * kDeg}};
          tracking_t.push_back(e.translation);
          tracking_r.push_back(e.rotation * kDeg);
        }
      }
      if (matched && truth.masks && st.executed && model && model->knowsState(st.from_state + 1) && model->size() > 0) {
        const Image<std::uint8_t> m = tracker.projectedMask(*model, st.from_state + 1).mask;
        sj["segmentation"] = scoresJson(perception::scoreMask(m, truth.instance[static_cast<size_t>(st.from_state + 1)], matched->mask_value));
      }
      step_records[static_cast<size_t>(index)] = sj;
      oj["steps"].push_back(sj);
    }
    summary["objects"].push_back(oj);
    scores.objects.push_back(score);
  }
  for (const CaptureObject& o : capture.objects)
    if (std::find(matched_ids.begin(), matched_ids.end(), o.id) == matched_ids.end()) scores.unmatched_true_objects.push_back(o.id);
  summary["unmatched_true_objects"] = scores.unmatched_true_objects;
  scores.translate_push_error_median_m = median(translate_errors);
  scores.rotate_push_error_median_deg = median(rotate_errors);
  scores.tracking_error_median_m = median(tracking_t);
  scores.tracking_error_median_deg = median(tracking_r);
  summary["push_error"] = {{"translate_median_m", number(scores.translate_push_error_median_m)},
                           {"rotate_median_deg", number(scores.rotate_push_error_median_deg)}};
  summary["tracking_error"] = {{"median_trans_m", number(scores.tracking_error_median_m)},
                               {"median_rot_deg", number(scores.tracking_error_median_deg)}};

  // Models and masks.
  fs::create_directories(dir / "models");
  fs::create_directories(dir / "masks");
  for (const perception::ObjectModel& m : tracker.models()) {
    writePointsPly((dir / "models" / (m.id() + ".ply")).string(), m.points(), m.normals(), m.colors());
    if (m.size() == 0) continue;
    for (int s = 0; s < states; ++s)
      if (m.knowsState(s)) {
        char name[64];
        std::snprintf(name, sizeof name, "%03d_%s.png", s, m.id().c_str());
        writeMaskPng(tracker.projectedMask(m, s).mask, (dir / "masks" / name).string());
      }
  }

  // The trace: one line per push.
  {
    std::ofstream trace(dir / "trace.jsonl");
    for (size_t k = 0; k < result.steps.size(); ++k) {
      const ExploreStep& st = result.steps[k];
      const ExploredObject& o = result.objects[static_cast<size_t>(st.object)];
      const PushAction& a = st.action;
      json tj = {{"step", k}, {"object", o.id}, {"candidate", o.candidate}, {"from_state", st.from_state}, {"kind", st.kind},
                 {"executed", st.executed}, {"status", st.status}};
      if (st.has_plan) tj["planned"] = motionJson(st.planned);
      if (!st.detail.empty()) tj["detail"] = st.detail;
      if (!st.plan_status.empty()) tj["plan"] = {{"status", st.plan_status}, {"seconds", st.plan_seconds}};
      if (st.has_action) {
        json aj = {{"type", toString(a.type)}, {"height", a.height}, {"contact", {a.contact.x(), a.contact.y()}}};
        if (a.landed) aj["landed"] = true;  // the fingers came down on something
        if (a.type == PushAction::Type::kTranslate) {
          aj["direction"] = {a.direction.x(), a.direction.y()};
          aj["distance"] = a.distance;
          if (st.kind == "translate" && st.fingers > 0) aj["fingers"] = st.fingers;  // 1: a narrow footprint
        } else {
          aj["center"] = {a.center.x(), a.center.y()};
          aj["angle_deg"] = a.angle * kDeg;
          aj["waypoints"] = a.waypoints.size();
          if (st.kind == "rotate")
            aj["turn"] = {{"arc_deg", st.arc * kDeg}, {"gain", st.turn_gain}, {"fingers", st.fingers}};
        }
        tj["action"] = aj;
      }
      if (st.executed) {
        const perception::StepReport& r = st.report;
        tj["change_sets"] = {{"minus", r.minus}, {"plus", r.plus}, {"enlarged_with_state", r.enlarged_with}};
        tj["moved_model"] = st.moved_model;
        tj["tracking"] = {{"status", perception::toString(r.tracking.status)}, {"fitness", r.tracking.fitness},
                          {"inlier_rmse_m", r.tracking.inlier_rmse}, {"iterations", r.tracking.iterations},
                          {"free_space", r.free_space}, {"relocalized", r.relocalized}};
        if (!r.also_moved.empty()) {
          json others = json::array();
          for (const perception::StepReport::OtherMotion& other : r.also_moved)
            others.push_back({{"model", other.model}, {"minus", other.minus}, {"tracked", other.tracked},
                              {"free_space", other.free_space}});
          tj["also_moved"] = others;
        }
        if (r.split_explained[0] >= 0.0)
          tj["split"] = {{"explained_one", r.split_explained[0]}, {"explained_two", r.split_explained[1]}, {"model", r.split_model}};
        if (st.tracked) tj["perceived"] = motionJson(st.perceived);
      }
      if (step_records[k].contains("executed") && step_records[k]["executed"].is_object()) tj["true_motion"] = step_records[k]["executed"];
      tj["seconds"] = {{"planning", st.plan_seconds}, {"physics", st.physics_seconds}, {"sensing", st.sensing_seconds},
                       {"perception", st.perception_seconds}};
      trace << tj.dump() << "\n";
    }
    if (!trace) throw InputError((dir / "trace.jsonl").string(), "cannot write");
  }

  // Overlays: the change sets of each push and the segmentation of each state (thesis Figs. 3.1, 3.4).
  if (info.pictures) {
    fs::create_directories(dir / "overlays");
    const auto picture = [&](int s) { return viewPicture(tracker.observations()[static_cast<size_t>(s)]); };
    for (const ExploreStep& st : result.steps) {
      if (!st.executed) continue;
      Image<Rgb8> before = picture(st.from_state), after = picture(st.from_state + 1);
      const int W = before.width, H = before.height;
      const perception::StepReport& r = st.report;
      tintMask(before, perception::pixelMask(W, H, r.change_sets.minus), Rgb8{30, 60, 255}, 0.8);
      tintMask(after, perception::pixelMask(W, H, r.change_sets.plus), Rgb8{255, 30, 30}, 0.8);
      // The push as planned, projected into the old view.
      const PinholeCamera cam{tracker.observations().front().intrinsics, T_wc};
      const std::vector<GripperWaypoint> path = gripperWaypoints(st.action, 0.0, 0.01);
      for (size_t k = 1; k < path.size(); ++k) {
        const auto px = [&](const GripperWaypoint& w) {
          const Vec3 p = T_wc.inverse() * Vec3(w.x, w.y, st.action.height);
          return Eigen::Vector2d(cam.K.fx * p.x() / p.z() + cam.K.cx, cam.K.fy * p.y() / p.z() + cam.K.cy);
        };
        drawLine(before, px(path[k - 1]), px(path[k]), Rgb8{255, 220, 0}, 2, k + 1 == path.size());
      }
      drawText(before, "state " + std::to_string(st.from_state) + ": " + st.kind + " push, disappearing (C-)", 8, 20);
      drawText(after, "state " + std::to_string(st.from_state + 1) + ": appearing (C+), " + st.status, 8, 20);
      writePngRgb(sideBySide({before, after}), (dir / "overlays" / previewFileName("changes", st.from_state)).string());
    }
    for (int s = 0; s < states; ++s) {
      const Image<std::uint16_t> labels = modelLabels(tracker, s);
      Image<Rgb8> seg = maskOverlay(picture(s), labels, 0.55);
      drawText(seg, "state " + std::to_string(s) + ": models projected", 8, 20);
      writePngRgb(seg, (dir / "overlays" / previewFileName("segmentation", s)).string());
    }
  }
  writeExploreReport((dir / "report.html").string(), result, summary);
  writeFileAtomically((dir / "summary.json").string(), [&](std::ostream& out) { out << summary.dump(2) << "\n"; }, false);
  return scores;
}

}  // namespace tactex::experiments
