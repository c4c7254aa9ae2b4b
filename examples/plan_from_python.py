#!/usr/bin/env python3
"""Plans the heptagon's roll from Python and prints what the plan does (docs/python.md).

Run from the repository root after `make build`:  .venv/bin/python examples/plan_from_python.py
"""
import numpy as np

import regrasp

scene = regrasp.load_scene("scenes/heptagon.yaml")       # planner.method: thesis
start = regrasp.inspect(scene)["grasps"]["start"]
print(f"{scene.name}: start grasp {start['grasp']}, CF {start['cf']}")

# The thesis method ends exhausted on this roll; the contact method finds it.
for method in ("thesis", "contact"):
    plan = regrasp.plan(scene, method=method)
    print(f"method {method}: {plan.status} ({plan.message})")

# plan is the contact method's: its trajectory as numpy arrays (radians, scene units).
q_deg = np.degrees(plan.joints_rad)                      # (samples, joints)
x, y, theta = plan.object_pose.T                         # object pose in the world
turned_deg = np.degrees(np.unwrap(theta)[-1] - theta[0])  # theta is wrapped to (-pi, pi]
print(f"{len(plan.t_s)} samples over {plan.t_s[-1]:.1f} s, {plan.stats['cf_transitions']} CF "
      f"transitions; object turned {turned_deg:.1f} deg, "
      f"joints from {np.round(q_deg[0], 1)} to {np.round(q_deg[-1], 1)} deg")

# A bad option is refused with the scene reader's message.
try:
    regrasp.plan(scene, max_nodes=0)
except regrasp.InputError as e:
    print(f"refused: {e}")

# plan.json as `regrasp plan SCENE --method contact --out DIR` would write it.
assert plan.plan_json().startswith('{\n  "format": "regrasp.plan/1"')
