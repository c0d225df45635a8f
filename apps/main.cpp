// tactex — command-line entry point. Each subcommand fills the same settings structs that YAML does.

#include "render_job.hpp"

#include <tactex/models/error.hpp>
#include <tactex/models/scene_io.hpp>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>

namespace {

void printSummary(const std::string& out, const tactex::RenderSummary& s) {
  std::cout << "wrote " << s.frames << " frame(s) of " << s.states << " state(s) to " << out << " ("
            << s.seconds_rendering * 1e3 / std::max(1, s.frames) << " ms/frame rendering, "
            << s.seconds_total << " s in all)\n"
            << "  pictures: " << (std::filesystem::path(out) / "preview").string() << "/\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tactex: tactile exploration for segmentation of objects — simulation, perception, planning"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "tactex 0.1.0");

  std::string scene_path;
  tactex::RenderOptions render;
  auto* render_cmd = app.add_subcommand("render", "Render a scene with the simulated RGB-D sensor into a capture folder");
  render_cmd->add_option("--scene", scene_path, "Scene file (YAML, see notebooks_docs/scene-format.md)")->required();
  render_cmd->add_option("--out", render.out, "Output capture folder (replaced when complete)")->required();
  render_cmd->add_option("--frames", render.frames, "Static frames per state")->capture_default_str();
  render_cmd->add_option("--seed", render.seed, "Sensor noise seed")->capture_default_str();

  tactex::RenderOptions demo;
  demo.out = "out/demo";
  demo.frames = 5;
  auto* demo_cmd = app.add_subcommand("demo", "Render the embedded default scene (configs/scenes/tabletop.yaml) into out/demo");
  demo_cmd->add_option("--out", demo.out, "Output capture folder")->capture_default_str();
  demo_cmd->add_option("--frames", demo.frames, "Static frames per state")->capture_default_str();
  demo_cmd->add_option("--seed", demo.seed, "Sensor noise seed")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    if (*render_cmd) {
      const tactex::Scene scene = tactex::loadScene(scene_path);
      printSummary(render.out, tactex::renderCapture(scene, render));
    } else if (*demo_cmd) {
      const tactex::Scene scene =
          tactex::parseScene(tactex::embeddedDefaultScene(), "tabletop.yaml (embedded)", ".");
      printSummary(demo.out, tactex::renderCapture(scene, demo));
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
