// The batch worker's protocol and the worker itself (batch_worker.h).
#include "regrasp/app/batch_worker.h"

#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "batch_internal.h"
#include "regrasp/app/plan_directory.h"
#include "regrasp/base/check.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/planner/plan.h"
#include "worker_process.h"

namespace regrasp::app {
namespace {

constexpr std::string_view kResultFormat = "regrasp.batch-worker-result/1";
constexpr std::string_view kMethodOption = "--method";

std::string Joined(const std::vector<std::string>& args) {
  std::string text;
  for (const std::string& a : args) text += (text.empty() ? "" : " ") + a;
  return text;
}

BatchStatus StatusOf(planner::PlanStatus status) {
  switch (status) {
    case planner::PlanStatus::kFound:
      return BatchStatus::kFound;
    case planner::PlanStatus::kExhausted:
      return BatchStatus::kExhausted;
    case planner::PlanStatus::kBudget:
      return BatchStatus::kBudget;
    case planner::PlanStatus::kCancelled:
      break;  // a worker's search has no cancel
  }
  REGRASP_DEMAND_MSG(false, "batch worker: a plan ended " + std::string(planner::ToString(status)));
  return BatchStatus::kCrashed;
}

// The record of a plan: its status, message and counts as a summary row holds them.
BatchWorkerResult ResultOf(const planner::Plan& plan) {
  BatchWorkerResult r;
  r.scene = plan.scene;
  r.status = StatusOf(plan.status);
  r.method = plan.stats.method;
  r.message = plan.message;
  if (r.status == BatchStatus::kFound) r.cf_transitions = plan.stats.cf_transitions;
  r.nodes_start_tree = plan.stats.nodes_start_tree;
  r.nodes_goal_tree = plan.stats.nodes_goal_tree;
  r.steps = plan.stats.steps;
  r.wall_time_s = plan.stats.wall_time_s;
  return r;
}

}  // namespace

std::vector<std::string> BatchWorkerArguments(const BatchWorkerRequest& request) {
  std::vector<std::string> args = {std::string(kBatchWorkerCommand), request.scene_file.string(),
                                   request.out_dir.string()};
  if (request.method) {
    args.emplace_back(kMethodOption);
    args.emplace_back(planner::ToString(*request.method));
  }
  for (const formats::PlannerFlag& f : request.planner_flags) {
    args.push_back(f.flag);
    args.push_back(f.value);
  }
  return args;
}

BatchWorkerRequest ParseBatchWorkerArguments(const std::vector<std::string>& args) {
  const std::string usage =
      "batch-worker: expected SCENE PARTIAL [--method thesis|contact] [--spokes N ...], got '" +
      Joined(args) + "'";
  if (args.size() < 2 || args.size() % 2 != 0) throw base::InputError(usage);
  BatchWorkerRequest request;
  request.scene_file = args[0];
  request.out_dir = args[1];
  std::size_t next_flag = 0;  // index in kPlannerFlagNames of the next option allowed
  for (std::size_t i = 2; i < args.size(); i += 2) {
    const std::string& option = args[i];
    const std::string& value = args[i + 1];
    if (option == kMethodOption && !request.method && request.planner_flags.empty()) {
      request.method = formats::ParsePlannerMethod(value);
      if (!request.method) throw base::InputError(usage + ": unknown method '" + value + "'");
      continue;
    }
    // A planner option: each at most once, in the order BatchWorkerArguments writes them.
    std::size_t k = next_flag;
    while (k < std::size(formats::kPlannerFlagNames) &&
           formats::kPlannerFlagNames[k].flag != option)
      ++k;
    if (k == std::size(formats::kPlannerFlagNames)) throw base::InputError(usage);
    next_flag = k + 1;
    const formats::PlannerFlagName* name = &formats::kPlannerFlagNames[k];
    request.planner_flags.push_back({std::string(name->key), option, value});
  }
  return request;
}

std::string BatchWorkerResultJson(const BatchWorkerResult& r) {
  internal::Columns columns = {
      {"scene", r.scene}, {"status", std::string(ToString(r.status))}, {"method", r.method}};
  internal::AddOutcomeColumns(columns, r);
  return internal::JsonRecord(kResultFormat, columns).dump() + "\n";
}

BatchWorkerResult ParseBatchWorkerResult(std::string_view text) {
  const internal::RecordReader reader(text, "worker result", kResultFormat);
  BatchWorkerResult r;
  r.scene = reader.Text("scene");
  r.status = reader.Status("status");
  if (r.status == BatchStatus::kCrashed || r.status == BatchStatus::kTimeout)
    reader.Fail("status: " + std::string(ToString(r.status)) + " is not a worker's status");
  r.method = reader.Method("method");
  static_cast<BatchOutcome&>(r) = reader.Outcome();
  return r;
}

int BatchWorkerExitStatus(BatchStatus status) {
  switch (status) {
    case BatchStatus::kFound:
      return kWorkerExitFound;
    case BatchStatus::kExhausted:
    case BatchStatus::kBudget:
      return kWorkerExitNotFound;
    case BatchStatus::kInvalid:
      return kWorkerExitInvalid;
    case BatchStatus::kCrashed:
    case BatchStatus::kTimeout:
      break;
  }
  REGRASP_DEMAND_MSG(false, "no worker reports " + std::string(ToString(status)));
  return kWorkerExitInvalid;
}

int RunBatchWorker(const BatchWorkerRequest& request, std::ostream& result) {
  BatchWorkerResult r;
  try {
    planner::Scene scene = formats::LoadSceneFile(request.scene_file);
    if (request.method) scene.planner.method = *request.method;
    const PlanRun run = OverridePlanner(scene.planner, request.planner_flags);
    if (const std::string problem = CreateOutputDirectory(request.out_dir); !problem.empty())
      throw base::InputError(request.out_dir.string() + ": " + problem);
    r = ResultOf(PlanIntoDirectory(scene, request.out_dir, "", {}, run).plan);
  } catch (const base::InputError& e) {
    r = BatchWorkerResult{};
    r.status = BatchStatus::kInvalid;
    r.message = worker::FirstLine(e.what());
  }
  result << BatchWorkerResultJson(r) << std::flush;
  return BatchWorkerExitStatus(r.status);
}

}  // namespace regrasp::app
