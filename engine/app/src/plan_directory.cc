// One scene planned into an output directory (plan_directory.h): `regrasp plan` and the batch
// worker.
#include "regrasp/app/plan_directory.h"

#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/base/files.h"
#include "regrasp/bus/plan_messages.h"
#include "regrasp/bus/tee_publisher.h"
#include "regrasp/formats/plan_file.h"
#include "regrasp/planner/planner.h"

namespace regrasp::app {

namespace fs = std::filesystem;

std::string CreateOutputDirectory(const fs::path& dir) { return base::MakeOutputDirectory(dir); }

PlannedScene PlanIntoDirectory(const planner::Scene& scene, const fs::path& dir,
                               const std::string& lcm_url, const bus::Channels& channels) {
  base::RemoveStaleTemporaries(dir);  // what a killed writer left in DIR
  // Refused before the planning, not after it: the files' writers refuse them too.
  for (const char* name : {"plan.json", "trajectory.csv"}) {
    std::error_code ec;
    if (fs::is_symlink(fs::symlink_status(dir / name, ec)))
      throw base::InputError((dir / name).string() +
                             ": is a symbolic link; refusing to write through it");
  }
  // The broadcast: DIR/plan.lcmlog always, the LCM bus too when asked for.
  bus::TeePublisher tee;
  tee.Add(bus::OpenLogFileBus(dir / "plan.lcmlog"));
  if (!lcm_url.empty()) tee.Add(bus::OpenLcmBus(lcm_url));
  bus::PlanPublisher publisher(tee, channels, scene.name);
  planner::PlanOptions options;
  options.on_node = [&publisher](int tree, const planner::CfNode& node) {
    publisher.Node(tree, node);
  };
  PlannedScene out;
  out.plan = planner::PlanScene(scene, options);
  publisher.Finish(out.plan);
  formats::WritePlanFiles(out.plan, dir);
  out.nodes_published = publisher.nodes_published();
  return out;
}

}  // namespace regrasp::app
