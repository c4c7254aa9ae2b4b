#!/usr/bin/env python3
"""End-to-end checks of `regrasp plan`:

* every shipped scene ends cleanly (exit 0 found, 3 exhausted/budget) and its plan.json, apart
  from wall_time_s, matches the golden hash in tests/testdata/golden/plans.sha256 (the searches
  end on their own, before any time limit, so the bytes are the same on every machine);
* the default scene scenes/heptagon.yaml finds a plan (the thesis' demonstration: the
  seven-sided object from edge 1 to edge 2), twice with the same bytes (plan.json and
  trajectory.csv), and every found plan passes the independent re-check of formats.md §3
  (plan_check.py);
* reversibility: the heptagon trajectory reversed is a valid plan from the goal grasp to the
  start grasp.

Usage: plan_test.py REGRASP_BINARY PROJECT_ROOT [--update-golden]
"""
import hashlib
import json
import pathlib
import re
import subprocess
import sys
import tempfile

import yaml

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "tools"))
from plan_check import check_plan  # noqa: E402


def run(binary, *args):
    return subprocess.run([binary, *args], capture_output=True, text=True, timeout=600)


def without_wall_time(text):
    return re.sub(r'"wall_time_s": [^,\n}]*', '"wall_time_s": 0', text)


def main():
    binary, root = sys.argv[1], pathlib.Path(sys.argv[2])
    update = "--update-golden" in sys.argv[3:]
    golden_path = root / "tests" / "testdata" / "golden" / "plans.sha256"
    golden = {}
    if golden_path.exists():
        for line in golden_path.read_text().splitlines():
            digest, name = line.split()
            golden[name] = digest
    failures, digests = [], {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        for scene_path in sorted((root / "scenes").glob("*.yaml")):
            scene = yaml.safe_load(scene_path.read_text())
            out = tmp / scene_path.stem
            r = run(binary, "plan", str(scene_path), "--out", str(out), "--json")
            if r.returncode not in (0, 3):
                failures.append(f"{scene_path.name}: exit {r.returncode}: {r.stderr.strip()}")
                continue
            text = without_wall_time((out / "plan.json").read_text())
            plan = json.loads(text)
            if (r.returncode == 0) != (plan["status"] == "found"):
                failures.append(f"{scene_path.name}: exit {r.returncode} but status {plan['status']}")
            digest = hashlib.sha256(text.encode()).hexdigest()
            digests[scene_path.name] = digest
            if not update and golden.get(scene_path.name) != digest:
                failures.append(f"{scene_path.name}: plan.json hash {digest} is not the golden "
                                f"{golden.get(scene_path.name)} (if intended: plan_test.py ... --update-golden)")
            inspect = json.loads(run(binary, "inspect", str(scene_path), "--json").stdout)
            failures += [f"{scene_path.name}: {p}" for p in check_plan(scene, plan, inspect)]
            print(f"{scene_path.name}: {plan['status']}, {plan['stats']['cf_transitions']} CF transitions, "
                  f"nodes {plan['stats']['nodes_start_tree']}+{plan['stats']['nodes_goal_tree']}")

        scene_path = root / "scenes" / "heptagon.yaml"
        scene = yaml.safe_load(scene_path.read_text())
        again = tmp / "heptagon-again"
        run(binary, "plan", str(scene_path), "--out", str(again))
        first = tmp / "heptagon"
        if without_wall_time((again / "plan.json").read_text()) != without_wall_time((first / "plan.json").read_text()):
            failures.append("heptagon: two runs give different plan.json")
        if (again / "trajectory.csv").read_text() != (first / "trajectory.csv").read_text():
            failures.append("heptagon: two runs give different trajectory.csv")
        plan = json.loads((first / "plan.json").read_text())
        if plan["status"] != "found":
            failures.append(f"heptagon: no plan ({plan['status']}: {plan['message']})")
        else:
            # Reversed: from the goal grasp to the start grasp, with the trees' roles swapped.
            rev_scene = dict(scene, start=scene["goal"], goal=scene["start"])
            rev_path = tmp / "reversed.yaml"
            rev_path.write_text(yaml.safe_dump(rev_scene))
            rev_inspect = json.loads(run(binary, "inspect", str(rev_path), "--json").stdout)
            samples = list(reversed(plan["trajectory"]))
            speed = scene.get("planner", {}).get("joint_speed_deg_s", 10.0) * 3.141592653589793 / 180.0
            t, rebuilt = 0.0, []
            for i, s in enumerate(samples):
                if i:
                    t += max(abs(a - b) for a, b in zip(s["joints_rad"], samples[i - 1]["joints_rad"])) / speed
                rebuilt.append(dict(s, t=t))
            swap = {"start": "goal", "goal": "start"}
            rev_plan = dict(plan, trajectory=rebuilt,
                            path=[dict(p, tree=swap[p["tree"]]) for p in reversed(plan["path"])])
            failures += [f"reversed heptagon plan: {p}" for p in check_plan(rev_scene, rev_plan, rev_inspect)]
    if update:
        golden_path.parent.mkdir(parents=True, exist_ok=True)
        golden_path.write_text("".join(f"{d}  {n}\n" for n, d in sorted(digests.items())))
        print(f"wrote {golden_path}")
    for f in failures:
        print("FAIL:", f)
    print(f"plan checks on {len(digests)} scenes: {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
