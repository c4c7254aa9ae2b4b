// `regrasp inspect`: the start and goal grasps of a scene with their contacts, contact formation
// and grasp condition (formats.md §2).
#pragma once

#include <string>
#include <vector>

#include "regrasp/contact/contact.h"
#include "regrasp/contact/contact_formation.h"
#include "regrasp/mechanics/grasp.h"
#include "regrasp/planner/scene.h"

namespace regrasp::planner {

/// One configuration as reported to a user.
struct GraspReport {
  mechanics::HandObjectState state;
  std::vector<contact::Contact> contacts;
  /// Force magnitude per contact (same order), units of |g_ext|: the minimum-norm non-negative
  /// balance of g_ext (mechanics/contact_forces.h); all zero when no balance exists.
  std::vector<double> forces;
  contact::ContactFormation cf;
  /// "form_closure", "force_closure" or "unstable" (mechanics/grasp_condition.h).
  std::string grasp = "unstable";
  /// Deepest hand/object overlap, >= 0 (scene length unit).
  double max_penetration = 0.0;
};

struct InspectReport {
  std::string scene;
  GraspReport start;
  GraspReport goal;
};

/// Builds both grasps. Throws InputError (naming `start` or `goal`) when a grasp cannot be
/// built, e.g. a finger cannot reach the object.
InspectReport InspectScene(const Scene& scene);

}  // namespace regrasp::planner
