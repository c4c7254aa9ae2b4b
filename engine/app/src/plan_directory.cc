// One scene planned into an output directory (plan_directory.h): `regrasp plan` and the batch
// worker.
#include "regrasp/app/plan_directory.h"

#include <cstdlib>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/bus/lcm_codec.h"
#include "regrasp/bus/plan_messages.h"
#include "regrasp/bus/tee_publisher.h"
#include "regrasp/formats/plan_file.h"
#include "regrasp/formats/scene_writer.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/plan_request_t.hpp"
#include "regrasp/planner/planner.h"

namespace regrasp::app {

namespace fs = std::filesystem;

std::string CreateOutputDirectory(const fs::path& dir) { return base::MakeOutputDirectory(dir); }

PlannedScene PlanIntoDirectory(const planner::Scene& scene, const fs::path& dir,
                               const std::string& lcm_url, const bus::Channels& channels,
                               const PlanRun& run) {
  base::RemoveStaleTemporaries(dir);  // what a killed writer left in DIR
  // Refused before the planning, not after it: the files' writers refuse them too.
  for (const char* name : {"plan.json", "trajectory.csv"}) {
    std::error_code ec;
    if (fs::is_symlink(fs::symlink_status(dir / name, ec)))
      throw base::InputError((dir / name).string() +
                             ": is a symbolic link; refusing to write through it");
  }
  // The broadcast: DIR/plan.lcmlog always, the LCM bus too when asked for. The log starts with
  // the request a client would have sent for this plan, the scene as planned (the scene writer's
  // text: --method applied), so that the log alone says what was planned (regrasp-plot draws
  // it without --scene). It goes into the log only: published live, it would ask every daemon
  // listening there to plan the scene again.
  std::unique_ptr<bus::MessagePublisher> log = bus::OpenLogFileBus(dir / "plan.lcmlog");
  {
    ::regrasp::plan_request_t request{};
    request.utime = bus::NowUtime();
    request.request_id = scene.name;
    request.scene_yaml = formats::SceneYaml(scene);
    request.max_nodes = 0;
    request.time_limit_s = 0;
    log->Publish(channels.PlanRequest(), bus::EncodeLcm(request), request.utime);
  }
  bus::TeePublisher tee;
  tee.Add(std::move(log));
  if (!lcm_url.empty()) tee.Add(bus::OpenLcmBus(lcm_url));
  bus::PlanPublisher publisher(tee, channels, scene.name);
  planner::PlanOptions options;
  options.use_time_limit = run.use_time_limit;
  options.on_node = [&publisher](int tree, const planner::CfNode& node) {
    publisher.Node(tree, node);
  };
  PlannedScene out;
  out.plan = planner::PlanScene(scene, options);
  out.plan.stats.overrides = run.overrides;
  publisher.Finish(out.plan);
  formats::WritePlanFiles(out.plan, dir, JointCount(scene));
  out.nodes_published = publisher.nodes_published();
  return out;
}

PlanRun OverridePlanner(planner::PlannerOptions& options,
                        std::span<const formats::PlannerFlag> flags) {
  PlanRun run;
  std::vector<formats::PlannerFlag> checked;
  for (const formats::PlannerFlag& f : flags) {
    if (f.key == "time_limit_s" && f.value == "none") {
      run.use_time_limit = false;
    } else {
      checked.push_back(f);
    }
  }
  options = formats::OverridePlannerOptions(options, checked);
  // Recorded in the order of the keys, whatever the order given: the settings that shape the
  // search. Not the wall-clock budget: like wall_time_s it belongs to the machine, and a search
  // that ends on it says so in its message ("budget: time_limit_s 5 s ran out").
  for (const formats::PlannerFlagName& name : formats::kPlannerFlagNames) {
    for (const formats::PlannerFlag& f : flags) {
      if (f.key != name.key || f.key == "time_limit_s") continue;
      // The reader accepted the text as a decimal number (strtod reads every form it accepts).
      run.overrides.push_back({f.key, std::strtod(f.value.c_str(), nullptr)});
    }
  }
  return run;
}

std::size_t JointCount(const planner::Scene& scene) {
  return static_cast<std::size_t>(geometry::Hand(scene.hand).num_joints());
}

}  // namespace regrasp::app
