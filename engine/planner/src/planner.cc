#include "regrasp/planner/planner.h"

#include "search.h"

namespace regrasp::planner {

std::string_view ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kFound:
      return "found";
    case PlanStatus::kExhausted:
      return "exhausted";
    case PlanStatus::kBudget:
      return "budget";
    case PlanStatus::kCancelled:
      return "cancelled";
  }
  return "?";
}

std::optional<PlanStatus> ParsePlanStatus(std::string_view name) {
  for (const PlanStatus status :
       {PlanStatus::kFound, PlanStatus::kExhausted, PlanStatus::kBudget, PlanStatus::kCancelled}) {
    if (ToString(status) == name) return status;
  }
  return std::nullopt;
}

std::string_view ToString(PlannerMethod method) {
  switch (method) {
    case PlannerMethod::kThesis:
      return "thesis";
    case PlannerMethod::kContact:
      return "contact";
  }
  return "?";
}

std::string_view ToString(SceneEnd end) { return end == SceneEnd::kStart ? "start" : "goal"; }

std::optional<SceneEnd> ParseSceneEnd(std::string_view name) {
  for (const SceneEnd end : {SceneEnd::kStart, SceneEnd::kGoal}) {
    if (ToString(end) == name) return end;
  }
  return std::nullopt;
}

const mechanics::GraspDef& GraspAt(const Scene& scene, SceneEnd end) {
  return end == SceneEnd::kStart ? scene.start : scene.goal;
}

Plan PlanScene(const Scene& scene, const PlanOptions& options) {
  detail::Search search(scene, options);
  return search.Run();
}

}  // namespace regrasp::planner
