// tactex — command-line entry point. Each subcommand fills the same settings structs that YAML does.

#include "capture_job.hpp"
#include "import_job.hpp"
#include "inspect_job.hpp"
#include "perception_eval.hpp"

#include <tactex/models/action_io.hpp>
#include <tactex/models/error.hpp>
#include <tactex/models/scene_io.hpp>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>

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

  tactex::PerceptionEvalOptions eval;
  auto* eval_cmd = app.add_subcommand(
      "eval-perception", "Support plane and candidates on random simulated arrangements of 0..N objects (figures)");
  eval_cmd->add_option("--max-objects", eval.max_objects, "Largest object count")->capture_default_str();
  eval_cmd->add_option("--arrangements", eval.arrangements, "Arrangements per object count")->capture_default_str();
  eval_cmd->add_option("--frames", eval.frames, "Frames per scene")->capture_default_str();
  eval_cmd->add_option("--seed", eval.seed, "Seed of arrangements and noise")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    if (*render_cmd) {
      const tactex::Scene scene = tactex::loadScene(scene_path);
      printSummary(render.out, tactex::runCapture(scene, {}, render));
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
    } else if (*inspect_cmd) {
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
