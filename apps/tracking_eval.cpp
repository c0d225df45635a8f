#include "tracking_eval.hpp"

#include "capture_job.hpp"
#include "scripted_pushes.hpp"
#include "track_job.hpp"

#include <tactex/models/statistics.hpp>
#include <tactex/models/capture.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/scene_io.hpp>
#include <tactex/models/ycb.hpp>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

namespace fs = std::filesystem;

namespace tactex {

std::string TrackingEvalOptions::validate() const {
  if (seeds < 1) return "--seeds must be >= 1";
  if (pushes < 1 || pushes > 50) return "--pushes must be 1..50";
  if (frames < 2) return "--frames must be >= 2";
  if (!default_scene && !(ycb && !data_dir.empty())) return "nothing to evaluate (no default scene, no YCB data folder)";
  if (const std::string p = tracker.validate(); !p.empty()) return p;
  return "";
}

namespace {

/// Pooled figures of one object kind over runs.
struct Tally {
  bool symmetric = false;
  int runs = 0, pushes = 0, tracked = 0, models = 0;
  std::vector<double> translation, rotation;     // per tracked push
  std::vector<double> recall, fpr, iou;          // final state, per run
  std::vector<double> recall_gc, fpr_gc, iou_gc;
  size_t partial_labelled = 0, partial_correct = 0, partial_truth = 0;
  size_t partial_labelled_color = 0, partial_correct_color = 0, partial_truth_color = 0;
};

double ratio(size_t a, size_t b) { return b ? static_cast<double>(a) / static_cast<double>(b) : NAN; }

/// Pushes each movable object of `scene` `pushes` times, one object after the other, and each static
/// one once (it must come out not movable).
NextPush scriptFor(const Scene& scene, int pushes) {
  struct State {
    size_t object = 0;
    int done = 0;
    std::vector<Eigen::Vector2d> previous;
    std::vector<Eigen::Vector2d> excluded;  // pushes of this object that left it where it was
    Isometry3 T_world_before = Isometry3::Identity();  // the object before the last push
  };
  auto state = std::make_shared<State>();
  return [&scene, pushes, state](int, const std::vector<Isometry3>& T_world_objects) -> std::optional<PushAction> {
    while (state->object < scene.objects.size()) {
      const bool fixed = scene.objects[state->object].is_static;
      const Isometry3& T_world_object = T_world_objects.at(state->object);
      // A movable object that did not move (by 1 mm or 0.5 deg) was not pushed (the robot could not
      // reach or was blocked): that push is not counted and its direction not tried again.
      const bool still = (T_world_object.translation() - state->T_world_before.translation()).norm() < 1e-3 &&
                         rotationAngle(T_world_object.linear(), state->T_world_before.linear()) < 0.5 * M_PI / 180.0;
      if (!fixed && state->done > 0 && still) {
        --state->done;
        state->excluded.push_back(state->previous.back());
        state->previous.pop_back();
      }
      if (state->done < (fixed ? 1 : pushes)) {
        const auto push = scriptedPush(scene, T_world_objects, state->object, state->done, state->previous, {},
                                       state->excluded);
        if (push) {
          ++state->done;
          state->previous.push_back(push->direction);
          state->T_world_before = T_world_object;
          return push;
        }
      }
      ++state->object;  // done, or no free direction left
      state->done = 0;
      state->previous.clear();
      state->excluded.clear();
    }
    return std::nullopt;
  };
}

void addRun(std::map<std::string, Tally>& tallies, const Scene& scene, const TrackSummary& plain,
            const TrackSummary* color) {
  for (const SceneObject& o : scene.objects) {
    Tally& t = tallies[o.id];
    t.symmetric = o.symmetric;
    ++t.runs;
  }
  for (const TrackedModelSummary& m : plain.models) {
    if (m.truth.empty()) continue;
    Tally& t = tallies[m.truth];
    ++t.models;
    t.pushes += m.pushes;
    t.tracked += m.tracked;
    for (size_t k = 0; k < m.translation_errors.size(); ++k) {
      t.translation.push_back(m.translation_errors[k]);
      t.rotation.push_back(m.rotation_errors_deg[k]);
    }
    if (m.final_recall >= 0) {
      t.recall.push_back(m.final_recall), t.fpr.push_back(m.final_false_positive_rate), t.iou.push_back(m.final_iou);
    }
    if (m.final_recall_grabcut >= 0) {
      t.recall_gc.push_back(m.final_recall_grabcut), t.fpr_gc.push_back(m.final_false_positive_rate_grabcut);
      t.iou_gc.push_back(m.final_iou_grabcut);
    }
    t.partial_labelled += m.partial_labelled, t.partial_correct += m.partial_correct, t.partial_truth += m.partial_truth;
  }
  if (color)
    for (const TrackedModelSummary& m : color->models) {
      if (m.truth.empty()) continue;
      Tally& t = tallies[m.truth];
      t.partial_labelled_color += m.partial_labelled, t.partial_correct_color += m.partial_correct;
      t.partial_truth_color += m.partial_truth;
    }
}

}  // namespace

Scene loneYcbScene(const Scene& base, const std::string& data_dir, const std::string& name) {
  Scene s = base;
  s.objects.clear();
  s.source = "lone " + name;
  SceneObject o = loadYcbObject((fs::path(data_dir) / "objects/ycb").string(), name, Pose2{0.05, 0.0, 0.3});
  o.mask_value = 1;
  o.color = Rgb8{200, 120, 60};
  s.objects.push_back(std::move(o));
  if (const std::string problem = checkScene(s); !problem.empty()) throw InputError(s.source, problem);
  return s;
}

int evaluateTracking(const TrackingEvalOptions& options) {
  if (const std::string problem = options.validate(); !problem.empty()) throw InputError(problem);
  std::vector<Scene> scenes;
  if (options.default_scene) scenes.push_back(parseScene(embeddedDefaultScene(), "tabletop.yaml (embedded)", "."));
  if (options.ycb && !options.data_dir.empty()) {
    const Scene base = parseScene(embeddedDefaultScene(), "tabletop.yaml (embedded)", ".");
    for (const std::string& name : ycbObjectNames()) scenes.push_back(loneYcbScene(base, options.data_dir, name));
  }
  const bool keep = !options.work.empty();  // --work keeps every run's capture there
  const std::string temp_dir = (fs::temp_directory_path() / ("tactex-eval-tracking-" + std::to_string(getpid()))).string();

  std::map<std::string, Tally> tallies;
  std::vector<double> step_ms;
  int runs = 0, not_movable_ok = 0, not_movable_runs = 0;
  for (const Scene& scene : scenes)
    for (int k = 0; k < options.seeds; ++k) {
      CaptureOptions capture;
      std::string slug = scene.objects.size() == 1 ? scene.objects.front().id : "default";
      const std::string capture_dir =
          keep ? (fs::path(options.work) / (slug + "-seed" + std::to_string(options.seed + static_cast<std::uint64_t>(k)))).string()
               : temp_dir;
      capture.out = capture_dir;
      capture.frames = options.frames;
      capture.seed = options.seed + static_cast<std::uint64_t>(k);
      runCapture(scene, scriptFor(scene, options.pushes), capture);
      TrackOptions track;
      track.capture = capture_dir;
      track.tracker = options.tracker;
      const TrackSummary plain = trackCapture(track, &scene);
      TrackSummary color;
      if (options.color_variant) {
        track.grabcut = false;
        track.tracker.change_sets.use_color = true;
        color = trackCapture(track, &scene);
      }
      addRun(tallies, scene, plain, options.color_variant ? &color : nullptr);
      for (const perception::StepReport& r : plain.steps)
        if (r.outcome == perception::StepOutcome::kMoved) step_ms.push_back(r.seconds_total * 1e3);
      // The push aimed at a static object (capture actions keep their target) must end in "nothing
      // moved" with a model marked not movable.
      const Capture written = readCapture(capture_dir);
      for (const CaptureAction& a : written.actions) {
        const auto target = a.text.find("target");
        const SceneObject* aimed = target == a.text.end() ? nullptr : scene.find(target->second);
        if (!aimed || !aimed->is_static || a.after_state >= static_cast<int>(plain.steps.size())) continue;
        ++not_movable_runs;
        const perception::StepReport& r = plain.steps[static_cast<size_t>(a.after_state)];
        for (const TrackedModelSummary& m : plain.models)
          if (r.outcome == perception::StepOutcome::kNothingMoved && m.id == r.model && !m.movable) ++not_movable_ok;
      }
      ++runs;
      std::printf("  run %d/%zu: %s, seed %llu: %zu model(s), %zu step(s)\n", runs,
                  scenes.size() * static_cast<size_t>(options.seeds), scene.source.c_str(),
                  static_cast<unsigned long long>(capture.seed), plain.models.size(), plain.steps.size());
      std::fflush(stdout);
    }
  std::error_code ec;
  if (!keep) fs::remove_all(temp_dir, ec);

  std::printf("\ntracking evaluation: %d run(s), %d scripted pushes per object, %d frames per state, Kinect noise\n",
              runs, options.pushes, options.frames);
  std::printf("%-18s %5s %6s %7s | %9s %9s %9s %9s | %7s %7s | %6s %6s %6s | %6s %6s | %7s %7s\n", "object", "push", "track",
              "models", "t_med mm", "t_p90 mm", "r_med deg", "r_p90 deg", "p.prec", "p.rec", "recall", "FP", "IoU", "rec+GC",
              "FP+GC", "pc.prec", "pc.rec");
  std::vector<double> all_t, all_r, rec, fp, rec_gc, fp_gc;
  size_t pl = 0, pc = 0, pt = 0, cl = 0, cc = 0, ct = 0;
  for (const auto& [id, t] : tallies) {
    if (t.pushes == 0 && t.models == 0) continue;
    std::printf("%-18s %5d %6d %7.2f | %9.2f %9.2f %9.2f %9.2f | %7.4f %7.3f | %6.3f %6.3f %6.3f | %6.3f %6.3f | %7.4f %7.3f%s\n",
                id.c_str(), t.pushes, t.tracked, static_cast<double>(t.models) / std::max(1, t.runs),
                median(t.translation) * 1e3, percentile(t.translation, 0.9) * 1e3, median(t.rotation),
                percentile(t.rotation, 0.9), ratio(t.partial_correct, t.partial_labelled),
                ratio(t.partial_correct, t.partial_truth), median(t.recall), median(t.fpr), median(t.iou),
                median(t.recall_gc), median(t.fpr_gc), ratio(t.partial_correct_color, t.partial_labelled_color),
                ratio(t.partial_correct_color, t.partial_truth_color), t.symmetric ? "  (symmetric)" : "");
    if (!t.symmetric) all_t.insert(all_t.end(), t.translation.begin(), t.translation.end());
    if (!t.symmetric) all_r.insert(all_r.end(), t.rotation.begin(), t.rotation.end());
    if (id != "mug") {
      rec.insert(rec.end(), t.recall.begin(), t.recall.end()), fp.insert(fp.end(), t.fpr.begin(), t.fpr.end());
      rec_gc.insert(rec_gc.end(), t.recall_gc.begin(), t.recall_gc.end());
      fp_gc.insert(fp_gc.end(), t.fpr_gc.begin(), t.fpr_gc.end());
    }
    pl += t.partial_labelled, pc += t.partial_correct, pt += t.partial_truth;
    cl += t.partial_labelled_color, cc += t.partial_correct_color, ct += t.partial_truth_color;
  }
  std::printf("\npartial masks (change sets alone): precision %.4f, recall %.3f   [target >= 0.98 with >= 0.60]\n",
              ratio(pc, pl), ratio(pc, pt));
  if (options.color_variant)
    std::printf("  with colour changes (use_color): precision %.4f, recall %.3f\n", ratio(cc, cl), ratio(cc, ct));
  std::printf("tracking per push, non-symmetric objects: median %.2f mm, %.3f deg (90%%: %.2f mm, %.3f deg) over %zu "
              "tracked pushes   [target <= 3 mm, <= 1 deg]\n",
              median(all_t) * 1e3, median(all_r), percentile(all_t, 0.9) * 1e3, percentile(all_r, 0.9), all_t.size());
  std::printf("segmentation after the pushes (all but the mug), median over runs: recall %.3f, false positives %.3f; "
              "with GrabCut: recall %.3f, false positives %.3f   [target recall >= 0.95, FP <= 0.05]\n",
              median(rec), median(fp), median(rec_gc), median(fp_gc));
  if (tallies.count("mug"))
    std::printf("  the mug (thesis failure case): recall %.3f, false positives %.3f; with GrabCut %.3f, %.3f\n",
                median(tallies["mug"].recall), median(tallies["mug"].fpr), median(tallies["mug"].recall_gc),
                median(tallies["mug"].fpr_gc));
  if (not_movable_runs > 0)
    std::printf("static objects pushed: %d of %d came out not movable\n", not_movable_ok, not_movable_runs);
  std::printf("one push step (change sets + tracking + model update), this command, all threads: median %.1f ms "
              "(the single-thread figure is tactex_bench_tracking's)\n",
              median(step_ms));
  return 0;
}

}  // namespace tactex
