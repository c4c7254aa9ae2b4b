// regrasp show SCENE --out DIR: pictures of the scene's start and goal grasps before any
// planning (docs/formats.md §2, "regrasp show"). DIR/start.svg and DIR/goal.svg
// (formats/grasp_svg.h) and DIR/show.json, the regrasp.inspect/1 report they draw; each written
// atomically, never through a symbolic link (base/files.h).
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/formats/grasp_svg.h"
#include "regrasp/formats/report.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/mechanics/grasp_condition.h"
#include "regrasp/planner/inspect.h"

namespace regrasp::cli {

namespace {

int RunShow(const std::string& scene_path, const std::string& out_dir) {
  // The scene and its grasps first, as `inspect` reports them: the same one-line errors.
  const planner::Scene scene = formats::LoadSceneFile(scene_path);
  planner::InspectReport report;
  try {
    report = planner::InspectScene(scene);
  } catch (const base::InputError& e) {
    throw base::InputError(scene_path + ": " + e.what());
  }
  if (const std::string problem = base::MakeOutputDirectory(out_dir); !problem.empty())
    throw base::InputError("--out " + out_dir + ": " + problem);
  base::RemoveStaleTemporaries(out_dir);
  base::OutputDirectory dir(out_dir);
  const double force_scale = formats::ForceArrowScale(scene, report);
  dir.WriteAtomically("start.svg", formats::GraspSvg(scene, report.start, "start", force_scale));
  dir.WriteAtomically("goal.svg", formats::GraspSvg(scene, report.goal, "goal", force_scale));
  dir.WriteAtomically("show.json", formats::InspectJson(report));
  std::cout << "scene " << scene.name << ": start " << mechanics::ToString(report.start.grasp)
            << " (" << report.start.cf.ToString() << "), goal "
            << mechanics::ToString(report.goal.grasp) << " (" << report.goal.cf.ToString()
            << ")\nwrote " << out_dir << "/start.svg, " << out_dir << "/goal.svg and " << out_dir
            << "/show.json\n";
  return kExitOk;
}

}  // namespace

void AddShowCommand(CLI::App& app, Commands& out) {
  struct Options {
    std::string scene;
    std::string out;
  };
  auto options = std::make_shared<Options>();
  CLI::App* show = app.add_subcommand(
      "show",
      "Draw the start and goal grasps into DIR/start.svg and goal.svg (hand, object with vertex "
      "and edge numbers, contacts, force arrows, CF and grasp condition) and DIR/show.json; "
      "no planning");
  show->add_option("SCENE", options->scene, "Scene file (YAML, format regrasp.scene/1)")
      ->required();
  show->add_option("--out", options->out, "Output directory (created if missing)")->required();
  out.push_back({show, [options] { return RunShow(options->scene, options->out); }});
}

}  // namespace regrasp::cli
