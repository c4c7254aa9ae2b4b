#!/usr/bin/env python3
"""End-to-end checks of `regrasp inspect` on every shipped scene, against an independent
Python re-implementation of the scene geometry (kinematics from docs/formats.md §1, not the
engine's):

* every contact's two features are within contact_epsilon, its point is the contacting vertex,
  its normal is the unit inward normal (docs/formats.md §2);
* nothing penetrates (separating-axis test) deeper than 1e-9, fingers touch, joint limits hold;
* the palm carries the chosen resting edge;
* the output is byte-for-byte the same on a second run;
* bad input exits 1 with one line on stderr; --help exits 0.

Usage: cli_test.py REGRASP_BINARY PROJECT_ROOT
"""
import json
import math
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
import yaml

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "tools"))
from geometry_model import hand_polygons_world, object_vertices, outward, separation, seg_dist, transform  # noqa: E402

TOUCH_TOL = 1e-9


def check_grasp(scene, which, g, failures, fingers_touch=True):
    eps = scene.get("planner", {}).get("contact_epsilon", 0.05)
    joints = g["joints_rad"]
    obj = transform(g["object"]["x"], g["object"]["y"], g["object"]["theta_rad"], object_vertices(scene["object"]))
    hand = hand_polygons_world(scene["hand"], joints)
    tag = f"{scene['name']} {which}"
    # Joint limits (joint 0 from the finger, later joints from the link, default +-180).
    k = 0
    for finger in scene["hand"]["fingers"]:
        for j, link in enumerate(finger["links"]):
            lo, hi = finger["limits_deg"] if j == 0 else link.get("limits_deg", [-180, 180])
            if not (math.radians(lo) - 1e-12 <= joints[k] <= math.radians(hi) + 1e-12):
                failures.append(f"{tag}: joint {k} = {joints[k]} outside [{lo}, {hi}] deg")
            k += 1
    touched = set()
    for c in g["contacts"]:
        h = hand[c["hand_polygon"]]
        point, normal = np.array(c["point"]), np.array(c["normal"])
        if c["kind"] == "vertex_edge":
            v = obj[c["object_feature"]]
            a, b = h[c["hand_feature"]], h[(c["hand_feature"] + 1) % len(h)]
            want_normal = outward(h, c["hand_feature"])
        else:
            v = h[c["hand_feature"]]
            a, b = obj[c["object_feature"]], obj[(c["object_feature"] + 1) % len(obj)]
            want_normal = -outward(obj, c["object_feature"])
        d = seg_dist(v, a, b)
        if not d < eps:
            failures.append(f"{tag}: contact {c} features {d} apart (epsilon {eps})")
        if np.linalg.norm(point - v) > 1e-9:
            failures.append(f"{tag}: contact point {point} is not the contacting vertex {v}")
        if abs(np.linalg.norm(normal) - 1) > 1e-12 or np.linalg.norm(normal - want_normal) > 1e-9:
            failures.append(f"{tag}: normal {normal} is not the unit inward normal {want_normal}")
        if c["force"] < 0:
            failures.append(f"{tag}: negative force {c['force']}")
        touched.add(c["hand_polygon"])
    for i, h in enumerate(hand):
        pen = -separation(obj, h)
        if pen > TOUCH_TOL:
            failures.append(f"{tag}: hand polygon {i} penetrates the object by {pen}")
    # Every finger touches the object with at least one of its links.
    first = 1
    for finger in scene["hand"]["fingers"] if fingers_touch else []:
        links = range(first, first + len(finger["links"]))
        if not touched.intersection(links):
            failures.append(f"{tag}: finger {finger['name']} has no contact")
        if min(separation(obj, hand[i]) for i in links) > TOUCH_TOL:
            failures.append(f"{tag}: finger {finger['name']} does not touch the object")
        first += len(finger["links"])
    # Forces balance g_ext (docs/formats.md §2): sum f n + g = 0 and zero moment about the centre.
    if g["grasp"] not in ("form_closure", "force_closure", "unstable"):
        failures.append(f"{tag}: grasp {g['grasp']!r}")
    gx, gy = scene.get("gravity", [0.0, -1.0])
    if g["grasp"] != "unstable":
        fx, fy, m = gx, gy, 0.0
        cg = np.array([g["object"]["x"], g["object"]["y"]])
        for c in g["contacts"]:
            f = c["force"] * np.array(c["normal"])
            r = np.array(c["point"]) - cg
            fx, fy, m = fx + f[0], fy + f[1], m + r[0] * f[1] - r[1] * f[0]
        if max(abs(fx), abs(fy), abs(m) / 100.0) > 1e-9:
            failures.append(f"{tag}: forces do not balance g_ext: residual {fx}, {fy}, {m}")
    edge = scene[which]["palm_edge"]
    if not g["cf"].startswith(f"P0:ee(e{edge})"):
        failures.append(f"{tag}: palm does not carry edge {edge}: cf {g['cf']}")


def run(binary, *args):
    return subprocess.run([binary, *args], capture_output=True, text=True, timeout=120)


def main():
    binary, root = sys.argv[1], pathlib.Path(sys.argv[2])
    failures = []
    scenes = sorted((root / "scenes").glob("*.yaml"))
    assert len(scenes) >= 6, scenes
    checked = 0
    for path in scenes:
        scene = yaml.safe_load(path.read_text())
        if scene.get("format") != "regrasp.scene/1":
            continue
        first = run(binary, "inspect", str(path), "--json")
        if first.returncode != 0:
            failures.append(f"{path.name}: exit {first.returncode}: {first.stderr.strip()}")
            continue
        report = json.loads(first.stdout)
        if report["format"] != "regrasp.inspect/1" or report["scene"] != scene["name"]:
            failures.append(f"{path.name}: wrong header {report['format']} {report['scene']}")
        for which in ("start", "goal"):
            check_grasp(scene, which, report["grasps"][which], failures)
        if run(binary, "inspect", str(path), "--json").stdout != first.stdout:
            failures.append(f"{path.name}: second run differs")
        text = run(binary, "inspect", str(path))
        if text.returncode != 0 or "start grasp" not in text.stdout:
            failures.append(f"{path.name}: text report failed")
        checked += 1

    # regrasp step: reached, stopped and refused motions.
    hept = root / "scenes" / "heptagon.yaml"
    hscene = yaml.safe_load(hept.read_text())
    start = json.loads(run(binary, "inspect", str(hept), "--json").stdout)["grasps"]["start"]
    q_left = math.degrees(start["joints_rad"][1])
    opened = run(binary, "step", str(hept), "--joints-deg", "100", f"{q_left:.12f}", "--json")
    if opened.returncode != 0:
        failures.append(f"step (open right finger): exit {opened.returncode}: {opened.stderr.strip()}")
    else:
        rep = json.loads(opened.stdout)
        if rep["format"] != "regrasp.step/1" or rep["outcome"] != "reached":
            failures.append(f"step (open right finger): {rep['outcome']} {rep['message']}")
        final = rep["final"]
        if abs(final["joints_rad"][0] - math.radians(100)) > 1e-12:
            failures.append(f"step: final joint {final['joints_rad'][0]} is not the target")
        # The palm and the unmoved left finger hold the object where it was.
        for key in ("x", "y", "theta_rad"):
            if abs(final["object"][key] - start["object"][key]) > 1e-9:
                failures.append(f"step: object {key} moved from {start['object'][key]} to {final['object'][key]}")
        check_grasp(hscene, "start", final, failures, fingers_touch=False)
        if any(c["hand_polygon"] == 1 for c in final["contacts"]):
            failures.append("step: the opened right finger still touches the object")
    squeezed = run(binary, "step", str(hept), "--joints-deg", "116", "63", "--json")
    rep = json.loads(squeezed.stdout) if squeezed.stdout else {}
    if squeezed.returncode != 3 or rep.get("outcome") != "inadmissible" or rep["final"]["joints_rad"] != start["joints_rad"]:
        failures.append(f"step (squeeze): exit {squeezed.returncode}, {rep.get('outcome')}")

    # regrasp plan: a plan whose start and goal are the same grasp is found at once and passes the
    # independent check of docs/formats.md §3; a tiny node budget ends with exit 3 and status
    # budget.
    from plan_check import check_plan
    with tempfile.TemporaryDirectory() as tmp:
        same = pathlib.Path(tmp) / "same.yaml"
        same.write_text(hept.read_text().replace("goal:  {palm_edge: 2, x: 0}", "goal:  {palm_edge: 1, x: 0}"))
        out = pathlib.Path(tmp) / "out" / "same"
        r = run(binary, "plan", str(same), "--out", str(out), "--json", "--time-limit", "none")
        if r.returncode != 0:
            failures.append(f"plan (same grasp): exit {r.returncode}: {r.stderr.strip()}")
        else:
            summary = json.loads(r.stdout)
            plan = json.loads((out / "plan.json").read_text())
            inspect = json.loads(run(binary, "inspect", str(same), "--json").stdout)
            problems = check_plan(yaml.safe_load(same.read_text()), plan, inspect)
            failures += [f"plan (same grasp): {p}" for p in problems]
            if summary["status"] != "found" or not (out / "trajectory.csv").exists():
                failures.append(f"plan (same grasp): summary {summary}")
        tiny = pathlib.Path(tmp) / "tiny.yaml"
        tiny.write_text(hept.read_text().replace("max_nodes: 20000", "max_nodes: 3"))
        r = run(binary, "plan", str(tiny), "--out", str(pathlib.Path(tmp) / "tiny"))
        plan = json.loads((pathlib.Path(tmp) / "tiny" / "plan.json").read_text()) if r.returncode == 3 else {}
        if r.returncode != 3 or plan.get("status") != "budget" or plan.get("trajectory") != []:
            failures.append(f"plan (budget): exit {r.returncode}, status {plan.get('status')}: {r.stderr.strip()}")
        blocker = pathlib.Path(tmp) / "file"
        blocker.write_text("mine")
        r = run(binary, "plan", str(hept), "--out", str(blocker))
        if r.returncode != 1 or len(r.stderr.strip().splitlines()) != 1 or blocker.read_text() != "mine":
            failures.append(f"plan --out onto a file: exit {r.returncode}, {r.stderr!r}")

    # Bad input: exit 1 and exactly one line on stderr, naming the problem.
    with tempfile.TemporaryDirectory() as tmp:
        bad = pathlib.Path(tmp) / "bad.yaml"
        bad.write_text((root / "scenes" / "heptagon.yaml").read_text().replace("spokes: 12", "spokess: 12"))
        cases = [
            (["inspect", str(bad)], "spokess"),
            (["inspect", str(pathlib.Path(tmp) / "missing.yaml")], "missing.yaml"),
            (["inspect"], "SCENE"),
            (["frobnicate"], "frobnicate"),
            (["step", str(root / "scenes" / "heptagon.yaml"), "--joints-deg", "100"], "expected 2 angles"),
            (["step", str(root / "scenes" / "heptagon.yaml"), "--joints-deg", "100", "300"], "outside its limits"),
            (["step", str(root / "scenes" / "heptagon.yaml"), "--grasp", "middle", "--joints-deg", "1", "2"], "--grasp"),
            (["step", str(root / "scenes" / "heptagon.yaml"), "--increment-deg", "0", "--joints-deg", "100", "60"],
             "--increment-deg: must be > 0 and <= 10, got 0"),
            (["step", str(root / "scenes" / "heptagon.yaml"), "--increment-deg", "11", "--joints-deg", "100", "60"],
             "--increment-deg: must be > 0 and <= 10, got 11"),
            ([], "subcommand"),
        ]
        for args, needle in cases:
            r = run(binary, *args)
            lines = r.stderr.strip().splitlines()
            if r.returncode != 1 or len(lines) != 1 or needle not in r.stderr:
                failures.append(f"regrasp {' '.join(args)}: exit {r.returncode}, stderr {r.stderr!r}")
            if "terminate called" in r.stderr or "Traceback" in r.stderr:
                failures.append(f"regrasp {' '.join(args)}: crashed: {r.stderr!r}")
    for args, needle in ((["--help"], "inspect"), (["inspect", "--help"], "SCENE"), (["step", "--help"], "--joints-deg")):
        r = run(binary, *args)
        if r.returncode != 0 or needle not in r.stdout:
            failures.append(f"regrasp {' '.join(args)}: exit {r.returncode}")

    for f in failures:
        print("FAIL:", f)
    print(f"checked {checked} scenes: {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
