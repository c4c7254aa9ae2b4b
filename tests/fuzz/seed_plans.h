// Seeds shared by the plan.json and message targets: a real scene and plans made of its grasps.
#pragma once

#include <vector>

#include "regrasp/planner/plan.h"
#include "regrasp/planner/scene.h"

namespace regrasp::fuzz {

/// scenes/heptagon.yaml, parsed once: the scene a plan.json is read for.
const planner::Scene& SeedScene();

/// Plans for SeedScene(): one found (its start and goal grasps as the trajectory, with their
/// contacts and forces, as `regrasp inspect` builds them), one exhausted, one budget.
std::vector<planner::Plan> SeedPlans();

}  // namespace regrasp::fuzz
