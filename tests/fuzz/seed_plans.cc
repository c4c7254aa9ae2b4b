#include "seed_plans.h"

#include <vector>

#include "fuzz_target.h"
#include "regrasp/formats/scene_file.h"
#include "regrasp/planner/inspect.h"

namespace regrasp::fuzz {

const planner::Scene& SeedScene() {
  static const planner::Scene scene =
      formats::ParseScene(SourceFile("scenes/heptagon.yaml"), "scenes/heptagon.yaml");
  return scene;
}

std::vector<planner::Plan> SeedPlans() {
  const planner::InspectReport report = planner::InspectScene(SeedScene());
  planner::Plan found;
  found.scene = SeedScene().name;
  found.status = planner::PlanStatus::kFound;
  found.message = "found: trees met at start node 0, goal node 0";
  found.stats = {1, 1, 0, 12, 0.25, 0.0, "thesis"};
  found.path = {{planner::SceneEnd::kStart, 0, report.start.cf.ToString(), report.start.grasp},
                {planner::SceneEnd::kGoal, 0, report.goal.cf.ToString(), report.goal.grasp}};
  double t = 0.0;
  for (const planner::GraspReport* g : {&report.start, &report.goal}) {
    planner::TrajectorySample s;
    s.t_s = t;
    t += 1.5;
    s.state = g->state;
    s.grasp = g->grasp;
    s.contacts = g->contacts;
    s.forces = g->forces;
    found.trajectory.push_back(s);
  }
  planner::Plan exhausted;
  exhausted.scene = SeedScene().name;
  exhausted.message = "exhausted: neither tree can grow";
  exhausted.stats = {40, 37, 0, 5321, 1.5, 0.0, "contact"};
  planner::Plan budget = exhausted;
  budget.status = planner::PlanStatus::kBudget;
  budget.message = "budget: max_nodes 20000 reached in the start tree";
  return {found, exhausted, budget};
}

}  // namespace regrasp::fuzz
