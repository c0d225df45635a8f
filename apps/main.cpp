// tactex — command-line entry point. Each subcommand fills the same settings structs that YAML does.

#include "capture_job.hpp"
#include "explore_job.hpp"
#include "import_job.hpp"
#include "inspect_job.hpp"
#include "plan_job.hpp"
#include "experiment_job.hpp"
#include "refine_job.hpp"
#include "rocks_job.hpp"
#include "sweep_job.hpp"
#include "refine_scans_job.hpp"
#include "noise_test_job.hpp"
#include "push_test_job.hpp"
#include "perception_eval.hpp"
#include "track_job.hpp"
#include "tracking_eval.hpp"
#include "view_bound_job.hpp"

#include <tactex/models/action_io.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/scene_io.hpp>
#include <tactex/models/ycb.hpp>

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

namespace {

void printSummary(const std::string& out, const tactex::CaptureSummary& s) {
  std::cout << "wrote " << s.frames << " frame(s) of " << s.states << " state(s) to " << out << " ("
            << s.seconds_rendering * 1e3 / std::max(1, s.frames) << " ms/frame rendering, " << s.seconds_total
            << " s in all)\n";
  for (size_t k = 0; k < s.statuses.size(); ++k)
    std::cout << "  action " << k << ": " << tactex::toString(s.statuses[k])
              << (s.details[k].empty() ? "" : " (" + s.details[k] + ")") << "\n";
  if (!s.statuses.empty())
    std::cout << "  physics: " << s.seconds_simulated << " s simulated in " << s.seconds_physics << " s ("
              << s.seconds_simulated / std::max(s.seconds_physics, 1e-9) << "x real time)\n";
  std::cout << "  pictures: " << (std::filesystem::path(out) / "preview").string() << "/\n";
}

/// What `explore` and `refine` print: the run, each object's scores, push and tracking errors.
void printExploreSummary(const std::string& what, const tactex::ExploreSummary& s) {
  const tactex::experiments::ExploreResult& r = s.result;
  std::cout << what << ": " << tactex::experiments::toString(r.status) << ", " << r.objects.size() << " object(s), "
            << r.steps.size() << " step(s), " << r.tracker->observations().size() << " state(s) in " << r.wall_seconds
            << " s (sensing " << r.seconds.sensing << ", perception " << r.seconds.perception << ", planning "
            << r.seconds.planning << ", physics " << r.seconds.physics << ", refinement " << r.seconds.refinement << ")\n";
  for (const tactex::experiments::ObjectScore& o : s.scores.objects) {
    std::cout << "  " << (o.id.empty() ? "-" : o.id) << (o.true_id.empty() ? "" : " = " + o.true_id) << ": "
              << (o.movable ? "movable" : "not movable") << ", " << o.pushes << " push(es), stop " << o.stop_reason;
    if (std::isfinite(o.recall))
      std::cout << "; recall " << o.recall << ", false positives " << o.false_positive_rate << ", IoU " << o.iou;
    if (std::isfinite(o.recall_grabcut))
      std::cout << " (GrabCut: " << o.recall_grabcut << ", " << o.false_positive_rate_grabcut << ")";
    if (std::isfinite(o.chamfer_mean_m))
      std::cout << "; Chamfer " << o.chamfer_mean_m * 1e3 << " mm (p95 " << o.chamfer_p95_m * 1e3 << "), completeness " << o.completeness;
    if (std::isfinite(o.sequential_rot_deg))
      std::cout << "; pose error (median) " << o.sequential_rot_deg << " deg / " << o.sequential_trans_m * 1e3 << " mm as tracked"
                << (std::isfinite(o.refined_rot_deg) ? ", " + std::to_string(o.refined_rot_deg) + " deg / " +
                                                           std::to_string(o.refined_trans_m * 1e3) + " mm refined"
                                                     : std::string());
    std::cout << "\n";
  }
  if (!s.scores.unmatched_true_objects.empty()) {
    std::cout << "  not found:";
    for (const std::string& id : s.scores.unmatched_true_objects) std::cout << " " << id;
    std::cout << "\n";
  }
  std::cout << "  push error: translate median " << s.scores.translate_push_error_median_m << " m, rotate median "
            << s.scores.rotate_push_error_median_deg << " deg; tracking median " << s.scores.tracking_error_median_m
            << " m / " << s.scores.tracking_error_median_deg << " deg\n";
  for (const std::string& w : r.warnings) std::cout << "  warning: " << w << "\n";
}

/// --out, --frames and --seed, shared by the subcommands that write captures.
void addCaptureOptions(CLI::App* cmd, tactex::CaptureOptions& options, bool out_required) {
  auto* out = cmd->add_option("--out", options.out, "Output capture folder (replaced when complete)");
  if (out_required) out->required();
  else out->capture_default_str();
  cmd->add_option("--frames", options.frames, "Static frames per state")->capture_default_str();
  cmd->add_option("--seed", options.seed, "Sensor noise seed")->capture_default_str();
}

/// --out and --same-state, shared by the importers; `unit` is what one input holds ("file", "frame").
void addImportOptions(CLI::App* cmd, tactex::ImportOptions& options, const std::string& unit) {
  cmd->add_option("--out", options.out, "Output capture folder (replaced when complete)")->required();
  cmd->add_flag("--same-state", options.same_state,
                "The inputs show one static scene state (default: one state per " + unit + ")");
}

/// The tracker's settings that `track` and `eval-tracking` expose (the same struct YAML would fill).
void addTrackerOptions(CLI::App* cmd, tactex::perception::SceneTrackerSettings& ts) {
  cmd->add_flag("--color-changes", ts.change_sets.use_color, "Equal depth but changed colour also counts (thesis Sec. 3.1)");
  cmd->add_option("--tau-sigmas", ts.change_sets.tau_sigmas, "Depth change threshold in sensor sigmas")->capture_default_str();
  cmd->add_option("--voxel", ts.model.voxel, "Model voxel (m)")->capture_default_str();
  cmd->add_flag("!--no-enlarge", ts.enlarge_change_sets, "Do not enlarge change sets with earlier states' views");
  cmd->add_flag("--from-previous", ts.initial_from_previous, "Start ICP from the previous motion (then identity), not identity only");
  cmd->add_option("--max-tilt", ts.max_tilt_deg, "A motion tilting the support normal more (deg) is inconsistent")->capture_default_str();
  cmd->add_option("--coarse-distances", ts.tracking.coarse_distances, "ICP coarse stages (m, nearest neighbours)")
      ->capture_default_str();
  cmd->add_option("--fine-distances", ts.tracking.fine_distances, "ICP fine stages (m, projective)")->capture_default_str();
  cmd->add_option("--fine-window", ts.tracking.fine_window, "Projective association window half-size (px)")
      ->capture_default_str();
  cmd->add_option("--fine-max-points", ts.tracking.fine_max_points, "Source points in the fine stages at most")
      ->capture_default_str();
  cmd->add_option("--icp-iterations", ts.tracking.icp.max_iterations, "ICP iterations per stage at most")->capture_default_str();
  cmd->add_flag("!--no-average", ts.tracking.average_directions, "Keep the forward motion; do not average it with the check's");
  using Planar = tactex::perception::TrackingSettings::Planar;
  const std::map<std::string, Planar> planar = {{"none", Planar::kNone}, {"coarse", Planar::kCoarse}, {"all", Planar::kAll}};
  cmd->add_option("--planar", ts.tracking.planar,
                  "ICP stages whose motion stays on the support plane (turn about its normal, slide on it): "
                  "none, coarse (default) or all")
      ->transform(CLI::CheckedTransformer(planar, CLI::ignore_case));
  using Along = tactex::perception::TrackingSettings::CheckAlong;
  const std::map<std::string, Along> along = {{"either", Along::kEither}, {"minus", Along::kMinus}};
  cmd->add_option("--check-along", ts.tracking.check_along,
                  "Where the inverse check measures the loop: at C-'s points, or at C+'s when C+ is small (either, "
                  "default), or at C-'s only (minus)")
      ->transform(CLI::CheckedTransformer(along, CLI::ignore_case));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tactex: tactile exploration for segmentation of objects — simulation, perception, planning"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "tactex 0.1.0");

  std::string scene_path, actions_path;
  tactex::CaptureOptions render, simulate, demo;
  auto* render_cmd = app.add_subcommand("render", "Render a scene with the simulated RGB-D sensor into a capture folder");
  render_cmd->add_option("--scene", scene_path, "Scene file (YAML, see notebooks_docs/scene-format.md)")->required();
  addCaptureOptions(render_cmd, render, true);

  auto* simulate_cmd = app.add_subcommand(
      "simulate", "Render a scene, execute scripted pushes (MuJoCo), render after each, write one capture");
  simulate_cmd->add_option("--scene", scene_path, "Scene file (YAML)")->required();
  simulate_cmd->add_option("--actions", actions_path, "Actions file (YAML, see notebooks_docs/actions-format.md)")
      ->required();
  addCaptureOptions(simulate_cmd, simulate, true);

  demo.out = "out/demo";
  demo.frames = 5;
  auto* demo_cmd = app.add_subcommand(
      "demo", "Push the embedded default scene (configs/scenes/tabletop.yaml) with configs/actions/tabletop_demo.yaml");
  addCaptureOptions(demo_cmd, demo, false);

  auto* import_cmd = app.add_subcommand("import", "Turn real recordings into a capture folder");
  import_cmd->require_subcommand(1);
  std::vector<std::string> pcd_files;
  tactex::ImportOptions import_options;
  auto* pcd_cmd = import_cmd->add_subcommand("pcd", "Organized PCL clouds (.pcd, XYZ / XYZRGB(A), camera frame)");
  pcd_cmd->add_option("files", pcd_files, "The .pcd files, in order")->required();
  addImportOptions(pcd_cmd, import_options, "file");

  std::string tiff_folder;
  auto* tiff_cmd = import_cmd->add_subcommand("tiff", "A PCL grabber recording: *_depth.tiff, *_rgb.tiff, *.xml intrinsics");
  tiff_cmd->add_option("folder", tiff_folder, "The recording's folder")->required();
  addImportOptions(tiff_cmd, import_options, "frame");

  tactex::InspectOptions inspect;
  auto* inspect_cmd = app.add_subcommand(
      "inspect", "Scene perception on one state of a capture: reliable pixels, plane, candidates, initial push");
  inspect_cmd->add_option("capture", inspect.capture, "Capture folder")->required();
  inspect_cmd->add_option("--out", inspect.out, "Output folder (replaced when complete)")->required();
  inspect_cmd->add_option("--state", inspect.state, "Scene state to inspect")->capture_default_str();
  inspect_cmd->add_option("--scene", inspect.scene, "Scene file: robot reach and the true table, for scoring");
  std::string inspect_config;
  inspect_cmd->add_option("--config", inspect_config, "Configuration (its filter and perception sections, and seed)");
  inspect_cmd->add_flag("!--no-pictures", inspect.pictures, "Write only inspect.json");

  tactex::PerceptionEvalOptions eval;
  auto* eval_cmd = app.add_subcommand(
      "eval-perception", "Support plane and candidates on random simulated arrangements of 0..N objects (figures)");
  eval_cmd->add_option("--max-objects", eval.max_objects, "Largest object count")->capture_default_str();
  eval_cmd->add_option("--arrangements", eval.arrangements, "Arrangements per object count")->capture_default_str();
  eval_cmd->add_option("--frames", eval.frames, "Frames per scene")->capture_default_str();
  eval_cmd->add_option("--seed", eval.seed, "Seed of arrangements and noise")->capture_default_str();

  tactex::TrackOptions track;
  auto* track_cmd = app.add_subcommand(
      "track", "Change sets, ICP tracking, object models and segmentation over every state of a capture");
  track_cmd->add_option("capture", track.capture, "Capture folder")->required();
  track_cmd->add_option("--out", track.out, "Output folder (replaced when complete)")->required();
  track_cmd->add_option("--scene", track.scene, "Scene file: true centroids for the tracking error");
  track_cmd->add_flag("!--no-grabcut", track.grabcut, "Do not refine the final masks with GrabCut");
  track_cmd->add_flag("!--no-pictures", track.pictures, "Write only track.json and the models");
  addTrackerOptions(track_cmd, track.tracker);

  tactex::TrackingEvalOptions track_eval;
  if (const char* data = std::getenv("TACTEX_DATA_DIR")) track_eval.data_dir = data;
  auto* track_eval_cmd = app.add_subcommand(
      "eval-tracking", "Scripted pushes of the default scene and of YCB objects: change-set, tracking and segmentation figures");
  track_eval_cmd->add_option("--seeds", track_eval.seeds, "Noise seeds per scene")->capture_default_str();
  track_eval_cmd->add_option("--seed", track_eval.seed, "First seed")->capture_default_str();
  track_eval_cmd->add_option("--pushes", track_eval.pushes, "Scripted pushes per object")->capture_default_str();
  track_eval_cmd->add_option("--frames", track_eval.frames, "Frames per state")->capture_default_str();
  track_eval_cmd->add_option("--data-dir", track_eval.data_dir, "Data folder with objects/ycb (default: $TACTEX_DATA_DIR)");
  track_eval_cmd->add_flag("!--no-default-scene", track_eval.default_scene, "Skip the default scene");
  track_eval_cmd->add_flag("!--no-ycb", track_eval.ycb, "Skip the YCB objects");
  track_eval_cmd->add_flag("!--no-color-variant", track_eval.color_variant, "Skip scoring with colour changes");
  addTrackerOptions(track_eval_cmd, track_eval.tracker);
  track_eval_cmd->add_option("--work", track_eval.work, "Keep every run's capture in this folder (default: a temporary one, removed)");

  tactex::PlanOptions plan;
  auto* plan_cmd = app.add_subcommand("plan", "Plan the next pushes of one tracked model: potential, A* and NLopt, push geometry (plan.json, plan.png)");
  plan_cmd->add_option("track", plan.track, "A `tactex track` output folder")->required();
  plan_cmd->add_option("--model", plan.model, "Model id (track.json)")->required();
  plan_cmd->add_option("--out", plan.out, "Output folder (replaced when complete)")->required();
  plan_cmd->add_option("--scene", plan.scene, "Scene file: the robot's base and reach (without it, reach is unlimited)");
  plan_cmd->add_option("--planner", plan.planner.kind, "astar or nlopt: whose plan gives the pushes")->capture_default_str();

  tactex::PushTestOptions push_test;
  std::string push_test_scene;
  auto* push_test_cmd = app.add_subcommand(
      "push-test", "Planned pushes executed in the simulator with oracle models (true mesh surfaces): planned vs executed motion");
  push_test_cmd->add_option("--scene", push_test_scene, "Scene file (YAML; default: the embedded tabletop scene)");
  push_test_cmd->add_option("--out", push_test.out, "Output folder (push_test.json; replaced when complete)")->required();
  push_test_cmd->add_option("--pushes", push_test.pushes, "Planned pushes per movable object (each: translate, then rotate)")
      ->capture_default_str();
  push_test_cmd->add_option("--seed", push_test.seed, "Seed of the oracle models' surface samples")->capture_default_str();
  push_test_cmd->add_option("--planner", push_test.planner.kind, "astar or nlopt (planner.kind)")->capture_default_str();
  push_test_cmd->add_option("--theta-star", push_test.planner.theta_star_deg, "Preferred rotation (deg, planner.theta_star_deg)")
      ->capture_default_str();
  push_test_cmd->add_option("--xi1", push_test.planner.xi1, "Preferred distance factor along o_1 (planner.xi1)")->capture_default_str();
  push_test_cmd->add_option("--xi2", push_test.planner.xi2, "Preferred distance factor along o_2 (planner.xi2)")->capture_default_str();
  bool push_test_ycb = false;
  std::string push_test_data = std::getenv("TACTEX_DATA_DIR") ? std::getenv("TACTEX_DATA_DIR") : "";
  push_test_cmd->add_flag("--ycb", push_test_ycb, "Also push each YCB object alone (boxes, cans, the others) from the data folder");
  push_test_cmd->add_option("--data-dir", push_test_data, "Data folder with objects/ycb (default: $TACTEX_DATA_DIR)");

  tactex::NoiseTestOptions noise_test;
  std::string noise_test_scene, noise_test_config;
  auto* noise_test_cmd = app.add_subcommand(
      "noise-test", "The noisy-pixel filter on a still simulated scene: depth spread histogram, change-set false positives with and without it (thesis Fig. 5.13)");
  noise_test_cmd->add_option("--scene", noise_test_scene, "Scene file (YAML; default: the embedded tabletop scene)");
  noise_test_cmd->add_option("--out", noise_test.out, "Output folder (noise_test.json; replaced when complete)")->required();
  noise_test_cmd->add_option("--config", noise_test_config, "Configuration (its filter and tracking.change_sets sections)");
  noise_test_cmd->add_option("--frames", noise_test.frames, "Frames per state")->capture_default_str();
  noise_test_cmd->add_option("--seed", noise_test.seed, "Seed of the sensor noise")->capture_default_str();

  tactex::ViewBoundOptions view_bound;
  std::string view_bound_scene, view_bound_config, view_bound_ycb;
  std::string view_bound_data = std::getenv("TACTEX_DATA_DIR") ? std::getenv("TACTEX_DATA_DIR") : "";
  auto* view_bound_cmd = app.add_subcommand(
      "view-bound", "The completeness the static camera allows each movable object, whatever the pushes: one view, a full turn, moved across the view (view_bound.json)");
  view_bound_cmd->add_option("--scene", view_bound_scene, "Scene file (YAML; default: the embedded tabletop scene)");
  view_bound_cmd->add_option("--ycb", view_bound_ycb, "One YCB object alone on the scene's table instead (TACTEX_DATA_DIR or --data-dir)");
  view_bound_cmd->add_option("--data-dir", view_bound_data, "Data folder with objects/ycb (default: $TACTEX_DATA_DIR)");
  view_bound_cmd->add_option("--out", view_bound.out, "Output folder (view_bound.json; replaced when complete)")->required();
  view_bound_cmd->add_option("--config", view_bound_config, "Configuration (its filter section)");
  view_bound_cmd->add_option("--step-deg", view_bound.step_deg, "Degrees between the views of the full turn")->capture_default_str();
  view_bound_cmd->add_option("--shift", view_bound.shift, "m either side across the view for the moved views (0: none)")->capture_default_str();
  view_bound_cmd->add_option("--frames", view_bound.frames, "Frames per view")->capture_default_str();
  view_bound_cmd->add_option("--seed", view_bound.seed, "Seed of the sensor noise")->capture_default_str();

  tactex::ExploreOptions explore;
  std::uint64_t explore_seed = 0;
  bool print_config = false;
  auto* explore_cmd = app.add_subcommand(
      "explore", "Autonomous exploration: push every candidate, track, merge, plan, until each object is known (summary.json, report)");
  explore_cmd->add_option("--scene", explore.scene, "Scene file (YAML; default: the embedded tabletop scene)");
  explore_cmd->add_option("--out", explore.out, "Output folder (replaced when complete)");
  explore_cmd->add_option("--config", explore.config, "Configuration (YAML, see configs/explore/default.yaml; unknown keys are errors)");
  auto* seed_option = explore_cmd->add_option("--seed", explore_seed, "Seed of every random choice (overrides the configuration's)");
  explore_cmd->add_option("--planner", explore.planner, "astar or nlopt (overrides planner.kind)");
  explore_cmd->add_option("--replay", explore.replay, "Replay this capture through the sensor interface instead of simulating");
  explore_cmd->add_flag("!--no-pictures", explore.pictures, "Do not write overlays/");
  explore_cmd->add_option("--ycb", explore.ycb, "Explore this YCB object alone on the scene's table (e.g. 003_cracker_box)");
  if (const char* data = std::getenv("TACTEX_DATA_DIR")) explore.data_dir = data;
  explore_cmd->add_option("--data-dir", explore.data_dir, "Data folder with objects/ycb (default: $TACTEX_DATA_DIR)");
  explore_cmd->add_flag("--print-config", print_config, "Print the effective configuration as JSON and exit");

  tactex::RefineOptions refine;
  std::uint64_t refine_seed = 0;
  auto* refine_cmd = app.add_subcommand(
      "refine", "Track, merge and refine every object's poses over a recorded capture, no simulator (explore's outputs)");
  refine_cmd->add_option("capture", refine.capture, "Capture folder (tactex capture / explore / import)")->required();
  refine_cmd->add_option("--out", refine.out, "Output folder (replaced when complete)")->required();
  refine_cmd->add_option("--config", refine.config, "Configuration (YAML as for explore; its filter, perception, tracking and refine sections)");
  auto* refine_seed_option = refine_cmd->add_option("--seed", refine_seed, "Seed of every random choice (overrides the configuration's)");
  refine_cmd->add_option("--scene", refine.scene, "Scene file whose true meshes score the models (Chamfer, completeness)");
  refine_cmd->add_flag("!--no-refine", refine.refine, "Tracking and merging only (refine.enabled off): the sequential poses");
  refine_cmd->add_flag("!--no-pictures", refine.pictures, "Do not write overlays/");

  tactex::RocksOptions rocks;
  std::uint64_t rocks_seed = 0;
  auto* rocks_cmd = app.add_subcommand(
      "rocks", "Rock sampling on a terrain scene: range image, features, selection, contours, superquadrics or deformable surfaces, clam-shell grasps one rock after another (rock paper; notebooks_docs/rocks.md)");
  rocks_cmd->add_option("--scene", rocks.scene, "Terrain scene (tactex-scene/2), e.g. configs/scenes/rocks.yaml")->required();
  rocks_cmd->add_option("--out", rocks.out, "Output folder (replaced when complete)")->required();
  auto* rocks_seed_option = rocks_cmd->add_option("--seed", rocks_seed, "Seed of the sand, the rocks and the sensor noise (overrides the scene's)");
  rocks_cmd->add_option("--stage", rocks.stage, "How far the cycle goes: perception (the first capture only) or cycle (grasp rocks until none is left that the gripper can take)")->capture_default_str();
  rocks_cmd->add_option("--model", rocks.model, "superquadric, or surface: deformable surfaces too (Sec. 4)")->capture_default_str();
  rocks_cmd->add_option("--terrains", rocks.terrains, "Terrains to run, seeds --seed (or the scene's) upwards; scores pooled")->capture_default_str();
  rocks_cmd->add_flag("!--no-pictures", rocks.pictures, "Do not write the pictures");
  rocks_cmd->add_option("--fit-error", rocks.fit_error, "Superquadric error function: paper (Eq. 6), solina-bajcsy or radial")
      ->capture_default_str();
  rocks_cmd->add_option("--footprint-stride", rocks.footprint_stride,
                        "The fit also takes the terrain footprint of every this-th point (0: none)")
      ->capture_default_str();
  rocks_cmd->add_flag("!--no-enclose-points", rocks.enclose_points,
                      "Keep the superquadric fit's own semi-axes (default: raised to the fitted points' extents)");

  auto* sweep_cmd = app.add_subcommand("sweep", "Parameter sweeps: run a sweep file's trials in worker processes, merge them into CSV");
  sweep_cmd->require_subcommand(1);
  tactex::SweepRunOptions sweep_run;
  std::string sweep_shard;
  auto* sweep_run_cmd = sweep_cmd->add_subcommand("run", "Run the trials not yet done (re-runs skip finished ones)");
  sweep_run_cmd->add_option("spec", sweep_run.spec, "Sweep file (YAML, schemas/sweep.schema.json)")->required();
  sweep_run_cmd->add_option("--out", sweep_run.out, "Sweep folder (trials/, sweep.json)")->required();
  sweep_run_cmd->add_option("--jobs", sweep_run.jobs, "Worker processes at once")->capture_default_str();
  sweep_run_cmd->add_option("--shard", sweep_shard, "I/N: run the I-th of N disjoint slices (default: SLURM_ARRAY_TASK_ID/COUNT, else all)");
  sweep_run_cmd->add_option("--timeout", sweep_run.timeout, "Seconds per trial before it is killed and recorded as failed")->capture_default_str();
  std::string sweep_merge_dir;
  auto* sweep_merge_cmd = sweep_cmd->add_subcommand("merge", "Merge a sweep folder's trials into results.csv and steps.csv");
  sweep_merge_cmd->add_option("folder", sweep_merge_dir, "Sweep folder")->required();
  tactex::SweepSubmitOptions sweep_submit;
  auto* sweep_submit_cmd = sweep_cmd->add_subcommand("submit", "Submit a sweep as a Slurm array job (one shard per task; shared --out)");
  sweep_submit_cmd->add_option("spec", sweep_submit.spec, "Sweep file")->required();
  sweep_submit_cmd->add_option("--out", sweep_submit.out, "Sweep folder on a file system the nodes share")->required();
  sweep_submit_cmd->add_option("--tasks", sweep_submit.tasks, "Array tasks (shards)")->capture_default_str();
  sweep_submit_cmd->add_option("--cpus-per-task", sweep_submit.cpus_per_task, "Workers per task")->capture_default_str();
  sweep_submit_cmd->add_option("--partition", sweep_submit.partition, "Slurm partition (default: the cluster's)");
  sweep_submit_cmd->add_option("--time", sweep_submit.time_limit, "Slurm time limit per task (sbatch --time)");
  sweep_submit_cmd->add_flag("--wait", sweep_submit.wait, "Return when the array job has finished (sbatch --wait)");
  std::string sweep_trial_spec, sweep_trial_out, sweep_trial_id;
  auto* sweep_trial_cmd = sweep_cmd->add_subcommand("trial", "One trial in this process (what a worker runs)");
  sweep_trial_cmd->group("");  // internal
  sweep_trial_cmd->add_option("spec", sweep_trial_spec, "Sweep file")->required();
  sweep_trial_cmd->add_option("--out", sweep_trial_out, "Sweep folder")->required();
  sweep_trial_cmd->add_option("--id", sweep_trial_id, "Trial id")->required();

  tactex::ExperimentOptions experiment;
  experiment.presets = TACTEX_PRESETS_DIR;
  bool experiment_list = false;
  auto* experiment_cmd = app.add_subcommand("experiment", "Run one of the thesis's experiments (a preset sweep) and print its table beside the thesis");
  experiment_cmd->add_option("name", experiment.name, "Preset (configs/experiments/NAME.yaml) or a preset file");
  experiment_cmd->add_option("--out", experiment.out, "Experiment folder");
  experiment_cmd->add_flag("--small", experiment.small, "The preset's small sweep (minutes, for a check)");
  experiment_cmd->add_option("--jobs", experiment.jobs, "Worker processes at once")->capture_default_str();
  experiment_cmd->add_option("--presets", experiment.presets, "Folder of presets")->capture_default_str();
  experiment_cmd->add_flag("--list", experiment_list, "List the presets and exit");

  tactex::RefineScansOptions refine_scans;
  auto* refine_scans_cmd = app.add_subcommand(
      "refine-scans", "Register a folder of range scans with no initial guess: FPFH + RANSAC, pairwise ICP, joint Ceres refinement (summary.json, merged.ply)");
  refine_scans_cmd->add_option("folder", refine_scans.folder, "Folder of scans (.ply) with an optional bun.conf (its poses only score)")->required();
  refine_scans_cmd->add_option("--out", refine_scans.out, "Output folder (replaced when complete)")->required();
  refine_scans_cmd->add_option("--seed", refine_scans.registration.seed, "Seed of the RANSAC's random choices")->capture_default_str();
  refine_scans_cmd->add_option("--voxel", refine_scans.registration.voxel, "Downsampling voxel (m)")->capture_default_str();
  refine_scans_cmd->add_option("--min-overlap", refine_scans.registration.min_overlap, "Fitness a pair needs to be an edge")->capture_default_str();
  std::vector<double> refine_scans_sensor;
  refine_scans_cmd->add_option("--sensor", refine_scans_sensor, "Sensor position in every scan's frame (m, x y z; normals turn towards it; default 0 0 1)")
      ->expected(3);
  refine_scans_cmd->add_option("--ransac-iterations", refine_scans.registration.ransac_iterations, "Coarse RANSAC iterations per pair")->capture_default_str();
  refine_scans_cmd->add_option("--feature-voxel", refine_scans.registration.feature_voxel, "Keypoint spacing of the coarse registration (m)")->capture_default_str();
  refine_scans_cmd->add_option("--refine-distance", refine_scans.registration.refinement.max_correspondence_distance, "Joint refinement's correspondence gate (m)")->capture_default_str();
  refine_scans_cmd->add_option("--refine-loss-scale", refine_scans.registration.refinement.loss_scale, "Joint refinement's robust loss scale (m)")->capture_default_str();
  refine_scans_cmd->add_option("--refine-points", refine_scans.registration.refinement.max_points_per_view, "Joint refinement's source points per scan")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    if (*explore_cmd) {
      if (*seed_option) explore.seed = explore_seed;
      if (print_config) {
        tactex::experiments::ExploreSettings settings =
            explore.config.empty() ? tactex::experiments::ExploreSettings{} : tactex::experiments::loadExploreSettings(explore.config);
        if (explore.seed) settings.seed = *explore.seed;
        std::cout << tactex::experiments::exploreSettingsJson(settings) << "\n";
        return 0;
      }
      printExploreSummary("explore", tactex::runExplore(explore));
      std::cout << "  wrote " << explore.out << "/ (summary.json, trace.jsonl, models/, masks/, overlays/, capture/)\n";
    } else if (*sweep_cmd) {
      if (*sweep_run_cmd) {
        if (!sweep_shard.empty()) {
          const size_t slash = sweep_shard.find('/');
          try {
            if (slash == std::string::npos) throw std::invalid_argument("no slash");
            sweep_run.shard_index = std::stoi(sweep_shard.substr(0, slash));
            sweep_run.shard_count = std::stoi(sweep_shard.substr(slash + 1));
          } catch (const std::exception&) {
            throw tactex::InputError("sweep run: --shard " + sweep_shard + ": expected I/N");
          }
        }
        sweep_run.self = std::filesystem::read_symlink("/proc/self/exe").string();
        const tactex::SweepRunSummary s = tactex::runSweep(sweep_run);
        if (s.interrupted) {
          std::cout << "sweep: interrupted after " << s.ok + s.failed << " trial(s); finished ones are kept, a re-run goes on from there\n";
          return 130;
        }
        std::cout << "sweep: " << s.ok << " ok, " << s.failed << " failed, " << s.skipped << " skipped of " << s.trials << " in "
                  << s.seconds << " s; merge with: tactex sweep merge " << sweep_run.out << "\n";
        return s.failed > 0 ? 3 : 0;
      }
      if (*sweep_submit_cmd) {
        sweep_submit.self = std::filesystem::read_symlink("/proc/self/exe").string();
        const std::string job = tactex::submitSweep(sweep_submit);
        std::cout << "sweep submit: job " << job << ", " << sweep_submit.tasks << " array task(s)"
                  << (sweep_submit.wait ? ", finished" : "") << "; logs in " << sweep_submit.out
                  << "/slurm/; merge with: tactex sweep merge " << sweep_submit.out << "\n";
        return 0;
      }
      if (*sweep_merge_cmd) {
        const tactex::SweepMergeSummary s = tactex::mergeSweep(sweep_merge_dir);
        std::cout << "merge: " << s.trials << " trial(s): " << s.ok << " ok, " << s.failed << " failed, " << s.missing << " not run; "
                  << s.result_rows << " result row(s), " << s.step_rows << " step row(s); wrote " << sweep_merge_dir
                  << "/ (results.csv, steps.csv)\n";
        return 0;
      }
      tactex::runSweepTrial(sweep_trial_spec, sweep_trial_out, sweep_trial_id);
    } else if (*experiment_cmd) {
      if (experiment_list) {
        for (const std::string& n : tactex::experimentNames(experiment.presets)) std::cout << n << "\n";
        return 0;
      }
      experiment.self = std::filesystem::read_symlink("/proc/self/exe").string();
      return tactex::runExperiment(experiment);
    } else if (*rocks_cmd) {
      if (*rocks_seed_option) rocks.seed = rocks_seed;
      const tactex::RocksSummary r = tactex::runRocks(rocks);
      std::cout << "rocks: " << (rocks.terrains > 1 ? std::to_string(rocks.terrains) + " terrains, " : std::string()) << r.rocks << " rock(s), " << r.graspable << " graspable; " << r.starts << " start(s), "
                << r.detections << " contour(s), " << r.detections_matched << " matched (IoU >= 0.5)\n"
                << "  detection recall " << r.recall << ", precision " << r.precision << "; contour IoU median "
                << r.contour_iou_median << "; superquadric size error median " << r.size_error_median
                << " (the same fit to the true exposed part, every side seen: " << r.size_error_full_view_median << ")"
                << ", centre error median " << r.center_error_median << " m"
                << (r.surface_distance_median >= 0.0 ? "; deformable surface distance median " + std::to_string(r.surface_distance_median) + " m" : std::string())
                << "\n"
                << (rocks.stage == "cycle"
                        ? "  grasp success " + std::to_string(r.grasp_succeeded) + " of " + std::to_string(r.grasp_graspable) +
                              " graspable rock(s) (" + std::to_string(r.grasp_attempted) + " attempted; " +
                              std::to_string(r.grasps) + " grasp(s), " + std::to_string(r.holding) + " holding, " +
                              std::to_string(r.lifted_rocks) + " rock(s) lifted in all)\n"
                        : std::string())
                << "  perception " << r.perception_s << " s"
                << (rocks.stage == "cycle" ? ", planning " + std::to_string(r.planning_s) + " s, physics " +
                                                 std::to_string(r.physics_wall_s) + " s wall (" + std::to_string(r.physics_sim_s) + " s simulated)"
                                           : std::string())
                << ", wall " << r.wall_time_s << " s\n"
                << "  wrote " << rocks.out << "/ (summary.json"
                << (rocks.terrains > 1 ? ", terrains/seed_K/ with each terrain's range/ and summary.json" : ", range/")
                << (rocks.pictures ? std::string(rocks.terrains > 1 ? "; pictures of the first terrain: " : ", ") +
                                         "features.png, selection.png, contours.png, superquadrics.png" +
                                         (rocks.model == "surface" ? ", surfaces.png" : "") +
                                         (rocks.stage == "cycle" ? ", grasps.png" : "")
                                   : std::string())
                << ")\n";
    } else if (*refine_cmd) {
      if (*refine_seed_option) refine.seed = refine_seed;
      printExploreSummary("refine", tactex::runRefine(refine));
      std::cout << "  wrote " << refine.out << "/ (summary.json, trace.jsonl, models/, masks/, overlays/)\n";
    } else if (*render_cmd) {
      const tactex::Scene scene = tactex::loadScene(scene_path);
      printSummary(render.out, tactex::runCapture(scene, std::vector<tactex::PushAction>{}, render));
    } else if (*simulate_cmd) {
      const tactex::Scene scene = tactex::loadScene(scene_path);
      auto actions = tactex::loadActions(actions_path, scene);  // every action checked before anything runs
      printSummary(simulate.out, tactex::runCapture(scene, std::move(actions), simulate));
    } else if (*demo_cmd) {
      const tactex::Scene scene = tactex::parseScene(tactex::embeddedDefaultScene(), "tabletop.yaml (embedded)", ".");
      const std::string name = "tabletop_demo.yaml (embedded)";
      auto actions = tactex::parseActions(tactex::embeddedDemoActions(), name);
      tactex::checkActions(actions, scene, name);
      printSummary(demo.out, tactex::runCapture(scene, std::move(actions), demo));
    } else if (*pcd_cmd || *tiff_cmd) {
      const tactex::ImportSummary s = *pcd_cmd ? tactex::importPcd(pcd_files, import_options)
                                               : tactex::importTiff(tiff_folder, import_options);
      std::cout << "wrote " << s.frames << " frame(s) of " << s.states << " state(s) to " << import_options.out
                << " (intrinsics: fx " << s.fx << ", fy " << s.fy << ", cx " << s.cx
                << ", cy " << s.cy << ")\n";
    } else if (*eval_cmd) {
      return tactex::evaluatePerception(eval);
    } else if (*track_eval_cmd) {
      return tactex::evaluateTracking(track_eval);
    } else if (*track_cmd) {
      const tactex::TrackSummary s = tactex::trackCapture(track);
      for (const tactex::perception::StepReport& r : s.steps)
        std::cout << "state " << r.from_state << " -> " << r.from_state + 1 << ": " << tactex::perception::toString(r.outcome)
                  << (r.model.empty() ? "" : " " + r.model) << ", C- " << r.minus << ", C+ " << r.plus << ", tracking "
                  << tactex::perception::toString(r.tracking.status) << " (" << r.seconds_total * 1e3 << " ms)\n";
      for (const tactex::TrackedModelSummary& m : s.models) {
        std::cout << "model " << m.id << (m.truth.empty() ? "" : " = " + m.truth) << (m.movable ? "" : " (not movable)")
                  << ": " << m.tracked << "/" << m.pushes << " pushes tracked";
        if (!m.translation_errors.empty())
          std::cout << ", last error " << m.translation_errors.back() * 1e3 << " mm / " << m.rotation_errors_deg.back() << " deg";
        if (m.final_recall >= 0)
          std::cout << ", final recall " << m.final_recall << ", false positives " << m.final_false_positive_rate;
        std::cout << "\n";
      }
      std::cout << "  wrote " << track.out << "/ (track.json, models/, pictures) in " << s.seconds_total << " s\n";
    } else if (*plan_cmd) {
      const tactex::PlanSummary s = tactex::planFromTrack(plan);
      std::cout << "plan " << plan.model << ": A* " << s.astar_status << " (" << s.astar_seconds * 1e3 << " ms), NLopt "
                << s.nlopt_status << " (" << s.nlopt_seconds * 1e3 << " ms); " << s.actions << " push action(s)\n  wrote "
                << plan.out << "/ (plan.json, plan.png)\n";
    } else if (*noise_test_cmd) {
      const tactex::Scene scene = noise_test_scene.empty()
                                      ? tactex::parseScene(tactex::embeddedDefaultScene(), "tabletop.yaml (embedded)", ".")
                                      : tactex::loadScene(noise_test_scene);
      if (!noise_test_config.empty()) {
        const tactex::experiments::ExploreSettings settings = tactex::experiments::loadExploreSettings(noise_test_config);
        noise_test.filter = settings.filter;
        noise_test.change_sets = settings.tracking.change_sets;
      }
      const tactex::NoiseTestSummary s = tactex::runNoiseTest(scene, noise_test);
      std::cout << "noise-test: " << s.frames << " frames per state; " << s.share_above_eps * 100.0 << " % of " << s.measured
                << " measured pixels spread more than " << s.eps_std << " m; change-set false positives between two still states: "
                << s.filtered.minus + s.filtered.plus << " with the filter (" << s.filtered.rate() * 100.0 << " % of compared), "
                << s.unfiltered.minus + s.unfiltered.plus << " without (" << s.unfiltered.rate() * 100.0 << " %); " << s.seconds
                << " s\n  wrote " << noise_test.out << "/noise_test.json\n";
    } else if (*view_bound_cmd) {
      tactex::Scene scene = view_bound_scene.empty()
                                ? tactex::parseScene(tactex::embeddedDefaultScene(), "tabletop.yaml (embedded)", ".")
                                : tactex::loadScene(view_bound_scene);
      if (!view_bound_ycb.empty()) {
        if (view_bound_data.empty()) throw tactex::InputError("view-bound --ycb: no data folder (set TACTEX_DATA_DIR or --data-dir)");
        scene = tactex::loneYcbScene(scene, view_bound_data, view_bound_ycb);
      }
      if (!view_bound_config.empty()) view_bound.filter = tactex::experiments::loadExploreSettings(view_bound_config).filter;
      const tactex::ViewBoundSummary s = tactex::runViewBound(scene, view_bound);
      std::cout << "view-bound: completeness the camera allows (one view / full turn in " << view_bound.step_deg << " deg steps";
      if (view_bound.shift > 0.0) std::cout << " / moved +-" << view_bound.shift << " m / turned and moved";
      std::cout << ")\n";
      const auto fixed3 = [](double x) {
        std::ostringstream o;
        o << std::fixed << std::setprecision(3) << x;
        return o.str();
      };
      for (const tactex::ViewBoundObject& o : s.objects) {
        std::cout << "  " << o.id << ": " << fixed3(o.one_view) << " / " << fixed3(o.turned);
        if (view_bound.shift > 0.0) std::cout << " / " << fixed3(o.moved) << " / " << fixed3(o.turned_and_moved);
        if (o.symmetric) std::cout << "  (symmetric: its turns cannot be tracked, nor are they made)";
        if (o.views_without_points > 0) std::cout << "  (" << o.views_without_points << " views saw none of it)";
        std::cout << "\n";
      }
      std::cout << "  " << s.seconds << " s; wrote " << view_bound.out << "/view_bound.json\n";
    } else if (*push_test_cmd) {
      const tactex::Scene scene = push_test_scene.empty()
                                      ? tactex::parseScene(tactex::embeddedDefaultScene(), "tabletop.yaml (embedded)", ".")
                                      : tactex::loadScene(push_test_scene);
      std::vector<tactex::Scene> scenes{scene};
      if (push_test_ycb) {
        if (push_test_data.empty()) throw tactex::InputError("push-test --ycb: no data folder (set TACTEX_DATA_DIR or --data-dir)");
        for (const std::string& name : tactex::ycbObjectNames()) scenes.push_back(tactex::loneYcbScene(scene, push_test_data, name));
      }
      const tactex::PushTestSummary s = tactex::runPushTest(scenes, push_test);
      std::cout << "push-test (" << push_test.planner.kind << ", oracle models): " << s.executed << " pushes executed of "
                << s.planned << " plans; translate: median error " << s.translate_median_error_m
                << " m, unwanted rotation " << s.translate_median_unwanted_rot_deg << " deg; rotate: median error "
                << s.rotate_median_error_deg << " deg, unwanted translation " << s.rotate_median_unwanted_trans_m
                << " m; collisions with static objects " << s.collisions << ", left out of reach " << s.out_of_reach
                << (s.simulation_failures ? "; the simulation failed (MuJoCo diverged or flung the object) on " + std::to_string(s.simulation_failures) + " push(es)" : "")
                << "\n  planning " << s.seconds_planning << " s, physics " << s.seconds_physics << " s; wrote "
                << push_test.out << "/push_test.json\n";
    } else if (*refine_scans_cmd) {
      if (refine_scans_sensor.size() == 3)
        refine_scans.registration.sensor = Eigen::Vector3d(refine_scans_sensor[0], refine_scans_sensor[1], refine_scans_sensor[2]);
      const tactex::RefineScansSummary s = tactex::refineScans(refine_scans);
      const tactex::perception::ScanRegistrationResult& r = s.result;
      size_t accepted = 0;
      for (const tactex::perception::ScanEdge& e : r.edges) accepted += e.accepted;
      std::cout << "refine-scans: " << tactex::perception::toString(r.status) << ", " << accepted << " of " << r.edges.size()
                << " pairs overlap; refinement " << tactex::solvers::toString(r.refinement.status) << " ("
                << r.refinement.outer_iterations << " outer iterations)\n";
      for (const tactex::ScanScore& sc : s.scans) {
        std::cout << "  " << sc.file << ": " << (sc.registered ? "registered" : "UNREGISTERED");
        if (sc.scored)
          std::cout << "; sequential " << sc.sequential_rot_deg << " deg / " << sc.sequential_trans_m * 1e3 << " mm, refined "
                    << sc.refined_rot_deg << " deg / " << sc.refined_trans_m * 1e3 << " mm";
        std::cout << "\n";
      }
      if (s.consistency.computed)
        std::cout << "  pair residuals over the overlap graph (point-to-plane RMS): sequential " << s.consistency.sequential_rmse * 1e3
                  << " mm, refined " << s.consistency.refined_rmse * 1e3 << " mm, bun.conf's poses " << s.consistency.reference_rmse * 1e3
                  << " mm (" << s.consistency.sequential_correspondences << ", " << s.consistency.refined_correspondences << ", "
                  << s.consistency.reference_correspondences << " correspondences)\n";
      std::cout << "  features " << r.seconds_features << " s, coarse " << r.seconds_coarse << " s, ICP " << r.seconds_icp
                << " s, refinement " << r.seconds_refinement << " s, total " << s.seconds_total << " s; wrote " << refine_scans.out
                << "/ (summary.json, merged.ply)\n";
    } else if (*inspect_cmd) {
      if (!inspect_config.empty()) {
        const tactex::experiments::ExploreSettings settings = tactex::experiments::loadExploreSettings(inspect_config);
        inspect.perception = settings.scenePerceptionSettings();
        inspect.initial_push = settings.perception.initial_push;
      }
      const tactex::InspectSummary s = tactex::inspectCapture(inspect);
      std::cout << "plane: " << s.plane_status << ", " << s.candidates << " candidate(s), initial push: " << s.push_status;
      if (s.plane_angle_error_deg >= 0) std::cout << "; plane error " << s.plane_angle_error_deg << " deg";
      if (s.plane_distance_error >= 0) std::cout << ", " << s.plane_distance_error * 1000 << " mm at the table corners";
      std::cout << "\n  wrote " << inspect.out << "/ (inspect.json and pictures)\n";
    }
  } catch (const tactex::InputError& e) {
    std::cerr << "tactex: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tactex: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
