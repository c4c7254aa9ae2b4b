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

std::string_view ToString(PlannerMethod method) {
  switch (method) {
    case PlannerMethod::kThesis:
      return "thesis";
    case PlannerMethod::kContact:
      return "contact";
  }
  return "?";
}

Plan PlanScene(const Scene& scene, const PlanOptions& options) {
  detail::Search search(scene, options);
  return search.Run();
}

}  // namespace regrasp::planner
