// The batch worker's protocol and the worker itself (batch_worker.h).
#include "regrasp/app/batch_worker.h"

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
  return args;
}

BatchWorkerRequest ParseBatchWorkerArguments(const std::vector<std::string>& args) {
  const std::string usage =
      "batch-worker: expected SCENE PARTIAL [--method thesis|contact], got '" + Joined(args) + "'";
  if (args.size() != 2 && !(args.size() == 4 && args[2] == kMethodOption))
    throw base::InputError(usage);
  BatchWorkerRequest request;
  request.scene_file = args[0];
  request.out_dir = args[1];
  if (args.size() == 4) {
    request.method = formats::ParsePlannerMethod(args[3]);
    if (!request.method) throw base::InputError(usage + ": unknown method '" + args[3] + "'");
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
    if (const std::string problem = CreateOutputDirectory(request.out_dir); !problem.empty())
      throw base::InputError(request.out_dir.string() + ": " + problem);
    r = ResultOf(PlanIntoDirectory(scene, request.out_dir).plan);
  } catch (const base::InputError& e) {
    r = BatchWorkerResult{};
    r.status = BatchStatus::kInvalid;
    r.message = worker::FirstLine(e.what());
  }
  result << BatchWorkerResultJson(r) << std::flush;
  return BatchWorkerExitStatus(r.status);
}

}  // namespace regrasp::app
