#!/usr/bin/env python3
"""End-to-end checks of `regrasp replay SCENE PLAN.json`.

The planner's own plans are not assumed to replay (the expectation is built here, from plans
whose outcome is known without the planner):

* a plan whose trajectory is the start grasp (from `regrasp inspect --json`) two or three times
  replays: exit 0, one line "replays: N samples, ...", and the regrasp.replay/1 JSON says so;
* the same plan with one sample's object x shifted by 1.0 (20 contact epsilons) diverges exactly
  there: exit 3, "diverges at sample K: ...";
* plans from `regrasp plan` (the heptagon; the heptagon with goal = start, found at once):
  whatever replay says of them, its text, JSON and exit status agree; tampered the same way in
  the middle, a found plan diverges there unless the untampered plan already fails at or before
  that sample (then the tampered one fails alike); a plan that is not found has nothing to
  replay (exit 0);
* bad plan files and a plan for another scene exit 1 with one stderr line naming the file and
  the key; bad --subdivisions exit 1.

Usage: replay_test.py REGRASP_BINARY PROJECT_ROOT
"""
import copy
import json
import pathlib
import re
import subprocess
import sys
import tempfile

DIVERGE_DX = 1.0


def run(binary, *args):
    return subprocess.run([binary, *args], capture_output=True, text=True, timeout=600)


def replay(binary, scene, plan_path, *extra):
    """(exit status, text line, JSON object or None) of replaying plan_path in scene."""
    text = run(binary, "replay", str(scene), str(plan_path), *extra)
    js = run(binary, "replay", str(scene), str(plan_path), "--json", *extra)
    try:
        report = json.loads(js.stdout)
    except ValueError:
        report = None
    return text, js, report


def hand_made_plan(scene_name, grasp, copies):
    """A found plan whose trajectory is `grasp` (an inspect grasp) `copies` times."""
    sample = {
        "t": 0.0,
        "joints_rad": grasp["joints_rad"],
        "object": grasp["object"],
        "grasp": grasp["grasp"],
        "contacts": grasp["contacts"],
    }
    return {
        "format": "regrasp.plan/1",
        "scene": scene_name,
        "status": "found",
        "message": "hand-made: the start grasp held still",
        "stats": {"nodes_start_tree": 1, "nodes_goal_tree": 1, "cf_transitions": 0, "steps": 0, "wall_time_s": 0.0},
        "path": [],
        "trajectory": [copy.deepcopy(sample) for _ in range(copies)],
    }


def shifted(plan, k):
    """`plan` with sample k's object moved DIVERGE_DX along x."""
    out = copy.deepcopy(plan)
    out["trajectory"][k]["object"]["x"] += DIVERGE_DX
    return out


def check_consistent(tag, text, js, report, failures):
    """Text line, JSON and exit status say the same thing; returns (status, sample) or None."""
    if text.returncode not in (0, 3) or js.returncode != text.returncode or report is None:
        failures.append(f"{tag}: exit {text.returncode} / {js.returncode}: {text.stderr.strip()} {js.stderr.strip()}")
        return None
    if report.get("format") != "regrasp.replay/1":
        failures.append(f"{tag}: format {report.get('format')}")
    lines = text.stdout.splitlines()
    if len(lines) != 1:
        failures.append(f"{tag}: expected one line, got {text.stdout!r}")
        return None
    line = lines[0]
    status, sample = report["status"], report["sample"]
    if status == "replays":
        ok = text.returncode == 0 and sample is None and (
            line.startswith("replays: ") or line.startswith("nothing to replay"))
    else:
        ok = (text.returncode == 3 and status in ("diverges", "stalls") and isinstance(sample, int)
              and line == f"{status} at sample {sample}: {report['message']}")
    if not ok:
        failures.append(f"{tag}: text {line!r}, exit {text.returncode}, JSON {report}")
    return status, sample


def check_outcome(tag, binary, scene, path, want_status, want_sample, failures):
    text, js, report = replay(binary, scene, path)
    got = check_consistent(tag, text, js, report, failures)
    if got is not None and got != (want_status, want_sample):
        failures.append(f"{tag}: expected {want_status} at sample {want_sample}, got {got}: {text.stdout.strip()}")
    return text, report


def check_planned(tag, binary, scene, plan_path, tmp, failures):
    """A plan from `regrasp plan`: text, JSON and exit status agree, whatever they say; a plan
    that is not found has nothing to replay; a found plan with sample k (the middle one) shifted
    diverges at k, unless the untampered plan already fails at or before k (then alike)."""
    plan = json.loads(plan_path.read_text())
    text, js, report = replay(binary, scene, plan_path)
    got = check_consistent(tag, text, js, report, failures)
    print(f"{tag} ({plan['status']}, {len(plan['trajectory'])} samples): {text.stdout.strip()}")
    if plan["status"] != "found":
        if got != ("replays", None) or not text.stdout.startswith("nothing to replay: the plan is "):
            failures.append(f"{tag} ({plan['status']}): {text.stdout!r}")
    elif got is not None and len(plan["trajectory"]) >= 2:
        k = len(plan["trajectory"]) // 2
        want = got if got[1] is not None and got[1] <= k else ("diverges", k)
        shifted_path = tmp / f"{plan_path.parent.name}-shifted.json"
        shifted_path.write_text(json.dumps(shifted(plan, k), indent=2))
        text, _ = check_outcome(f"{tag}, sample {k} shifted", binary, scene, shifted_path, *want, failures)
        print(f"{tag}, sample {k} shifted: {text.stdout.strip()}")


def main():
    binary, root = sys.argv[1], pathlib.Path(sys.argv[2])
    failures = []
    hept = root / "scenes" / "heptagon.yaml"
    square = root / "scenes" / "square.yaml"
    inspect = json.loads(run(binary, "inspect", str(hept), "--json").stdout)
    name, start = inspect["scene"], inspect["grasps"]["start"]

    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)

        def write(file, plan):
            path = tmp / file
            path.write_text(json.dumps(plan, indent=2) + "\n")
            return path

        # (b) The start grasp held still replays: no motion, no error.
        still2 = hand_made_plan(name, start, 2)
        text, report = check_outcome("still (2 samples)", binary, hept, write("still2.json", still2), "replays", None,
                                     failures)
        if text.stdout != "replays: 2 samples, 1 increment, largest position error 0, angle error 0 deg\n":
            failures.append(f"still (2 samples): {text.stdout!r}")
        if report and (report["samples"] != 2 or report["plan_status"] != "found" or report["message"] != ""
                       or report["max_position_error"] != 0 or report["scene"] != name):
            failures.append(f"still (2 samples): JSON {report}")
        still3 = hand_made_plan(name, start, 3)
        check_outcome("still (3 samples)", binary, hept, write("still3.json", still3), "replays", None, failures)
        r = run(binary, "replay", str(hept), str(tmp / "still3.json"), "--subdivisions", "1000")
        if r.returncode != 0:
            failures.append(f"--subdivisions 1000: exit {r.returncode}: {r.stderr.strip()}")

        # (a) One sample shifted 1.0 along x: diverges exactly there.
        for plan, k in ((still2, 1), (still3, 1), (still3, 2)):
            path = write(f"shift{len(plan['trajectory'])}-{k}.json", shifted(plan, k))
            text, report = check_outcome(f"shifted sample {k} of {len(plan['trajectory'])}", binary, hept, path,
                                         "diverges", k, failures)
            if not text.stdout.startswith(f"diverges at sample {k}: "):
                failures.append(f"shifted sample {k}: {text.stdout!r}")
            if report and abs(report["max_position_error"] - DIVERGE_DX) > 1e-9:
                failures.append(f"shifted sample {k}: max_position_error {report['max_position_error']}")

        # The planner's own plans (the heptagon's, and one whose start and goal are the same
        # grasp): whatever they are, replay's outputs agree; tampered, they diverge there.
        same = tmp / "same.yaml"
        same.write_text(hept.read_text().replace("goal:  {palm_edge: 2, x: 0}", "goal:  {palm_edge: 1, x: 0}"))
        if same.read_text() == hept.read_text():
            failures.append("scenes/heptagon.yaml has no 'goal:  {palm_edge: 2, x: 0}' line to replace")
        for scene in (hept, same):
            out = tmp / f"plan-{scene.stem}"
            planned = run(binary, "plan", str(scene), "--out", str(out), "--time-limit", "none")
            if planned.returncode not in (0, 3):
                failures.append(f"plan {scene.name}: exit {planned.returncode}: {planned.stderr.strip()}")
                continue
            check_planned(f"{scene.stem} plan", binary, scene, out / "plan.json", tmp, failures)

        # (c) Bad files: exit 1, one stderr line naming the file and the key.
        good = json.dumps(still2, indent=2)
        bad = {
            "not-json.json": ("{ not json", r"not-json\.json: not a regrasp plan \(not JSON: parse error"),
            "empty.json": ("", r"empty\.json: not a regrasp plan \(not JSON"),
            "list.json": ("[]", r"list\.json: not a regrasp plan \(expected a JSON object"),
            "format.json": (good.replace('"regrasp.plan/1"', '"regrasp.inspect/1"'),
                            r'format\.json: format: expected "regrasp\.plan/1", got "regrasp\.inspect/1"'),
            "status.json": (good.replace('"found"', '"lost"'),
                            r'status\.json: status: expected found, exhausted, budget or cancelled, got "lost"'),
            "overflow.json": (good.replace('"t": 0.0', '"t": 1e999', 1),
                              r"overflow\.json: not a regrasp plan \(number overflow"),
        }
        missing = copy.deepcopy(still2)
        del missing["trajectory"][1]["object"]["x"]
        bad["missing.json"] = (json.dumps(missing), r"missing\.json: trajectory\[1\]\.object\.x: missing$")
        wrong_type = copy.deepcopy(still2)
        wrong_type["trajectory"][1]["joints_rad"][0] = "1.9"
        bad["type.json"] = (json.dumps(wrong_type),
                            r'type\.json: trajectory\[1\]\.joints_rad\[0\]: expected a finite number, got "1\.9"$')
        joints = copy.deepcopy(still2)
        joints["trajectory"][1]["joints_rad"].append(0.5)
        bad["joints.json"] = (json.dumps(joints),
                              r"joints\.json: trajectory\[1\]\.joints_rad: expected 2 angles \(one per joint of the "
                              r"hand\), got 3: \[")
        kind = copy.deepcopy(still2)
        kind["trajectory"][0]["contacts"][0]["kind"] = "edge_edge"
        bad["kind.json"] = (json.dumps(kind), r'kind\.json: trajectory\[0\]\.contacts\[0\]\.kind: expected '
                                              r'vertex_edge or edge_vertex, got "edge_edge"')
        cases = []
        for file, (content, pattern) in bad.items():
            (tmp / file).write_text(content)
            cases.append(([str(hept), str(tmp / file)], pattern))
        cases += [
            ([str(hept), str(tmp / "absent.json")], r"absent\.json: cannot read plan file: no such file"),
            ([str(hept), str(tmp)], r"cannot read plan file: it is a directory"),
            # (d) A plan for another scene.
            ([str(square), str(tmp / "still2.json")],
             r'still2\.json: scene: expected "square-0-to-1" \(the scene replayed in\), got "heptagon-1-to-2"'),
            ([str(hept), str(tmp / "still2.json"), "--subdivisions", "0"], r"--subdivisions: must be 1\.\.1000, got 0"),
            ([str(hept), str(tmp / "still2.json"), "--subdivisions", "1001"], r"--subdivisions: must be 1\.\.1000"),
            ([str(hept)], r"PLAN is required"),
        ]
        for args, pattern in cases:
            for extra in ([], ["--json"]):
                r = run(binary, "replay", *args, *extra)
                lines = r.stderr.strip().splitlines()
                if (r.returncode != 1 or len(lines) != 1 or not re.search(pattern, lines[0])
                        or r.stdout != ""):
                    failures.append(f"replay {' '.join(args + extra)}: exit {r.returncode}, stderr {r.stderr!r}, "
                                    f"stdout {r.stdout[:80]!r}")
        if "replay" not in run(binary, "--help").stdout:
            failures.append("regrasp --help does not list replay")

    for f in failures:
        print("FAIL:", f)
    print(f"replay: {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
