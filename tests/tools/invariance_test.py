#!/usr/bin/env python3
"""The same physical problem, however it is described, gets the same answer from `regrasp plan`.

For each base problem — every shipped planning scene, and the regular 4..12-gons of circumradius
22 in the thesis hand with the edge pairs 0 -> 1 and 0 -> 2 — the scene is rewritten in ways that
leave the physics unchanged or change it only by round-off:

* rotated vertex generation (`regular` objects only): `rotation_deg` 0, 5 and 17 more than the
  base (after placement the grasp is the same; only the last bits of the vertices differ);
* cyclic relabelling: the vertex list starts 3 vertices later, start and goal edges renumbered
  to match (edge e becomes e - 3 mod n);
* mirrored: x -> -x for the whole scene (palm, finger bases, object, gravity, grasp x), the
  fingers listed in the opposite order, joint-0 limits [lo, hi] -> [180 - hi, 180 - lo], later
  joints' limits and rest angles negated, link outlines mirrored in their own frame, object edge
  e -> n - 2 - e (mod n) since the mirrored outline is listed in reverse to stay counter-clockwise;
* perturbed: every object vertex moved by 1e-9 of the object's circumradius in a seeded random
  direction (seed 11).

Every variant is planned without a wall-clock budget (`time_limit_s` 10^6, so the answer cannot
depend on the machine's load) and must end with the same status and the same number of CF
transitions as its base, whichever planner method the scene names (the default contact method,
and the thesis method where a scene names it); the status is `found` or `exhausted`, or a node
budget (`max_nodes`, as scenes/two-link.yaml sets) reached in every description.
The planning runs through `regrasp batch --jobs 2` (summary.csv), so the test also exercises
the batch runner on generated scenes. Exit 0 and "N passed, 0 failed" when every group agrees.

Usage: invariance_test.py REGRASP_BINARY PROJECT_ROOT [BASE_NAME...]
(with base names, only those groups, e.g. `hexagon-roll-1-to-2 regular7-0-to-1`)
"""
import copy
import csv
import math
import pathlib
import random
import subprocess
import sys
import tempfile

import yaml

SHIFT = 3
ROTATIONS = (5.0, 17.0)
PERTURB = 1e-9
SEED = 11


def regular_vertices(spec):
    n, r, rot = int(spec["sides"]), float(spec["circumradius"]), float(spec.get("rotation_deg", 0.0))
    return [[r * math.cos(math.radians(rot + 360.0 * k / n)), r * math.sin(math.radians(rot + 360.0 * k / n))]
            for k in range(n)]


def vertices(scene):
    obj = scene["object"]
    return [list(map(float, v)) for v in obj["polygon"]] if "polygon" in obj else regular_vertices(obj["regular"])


def with_polygon(scene, verts, name):
    s = copy.deepcopy(scene)
    s["object"] = {"polygon": verts}
    s["name"] = name
    return s


def relabelled(scene, shift):
    verts = vertices(scene)
    n = len(verts)
    s = with_polygon(scene, verts[shift:] + verts[:shift], scene["name"] + "-relabel")
    for key in ("start", "goal"):
        s[key]["palm_edge"] = (int(scene[key]["palm_edge"]) - shift) % n
    return s


def mirror_points(points):
    return [[-float(x), float(y)] for x, y in reversed(points)]


def mirrored(scene):
    verts = vertices(scene)
    n = len(verts)
    s = with_polygon(scene, mirror_points(verts), scene["name"] + "-mirror")
    g = scene.get("gravity", [0.0, -1.0])
    s["gravity"] = [-float(g[0]), float(g[1])]
    hand = s["hand"]
    pose = hand["palm"].get("pose")
    if pose:
        hand["palm"]["pose"] = {"x": -float(pose.get("x", 0)), "y": float(pose.get("y", 0)),
                                "theta_deg": -float(pose.get("theta_deg", 0))}
    hand["palm"]["polygon"] = mirror_points(hand["palm"]["polygon"])
    fingers = []
    for f in reversed(hand["fingers"]):
        f = copy.deepcopy(f)
        f["base"] = [-float(f["base"][0]), float(f["base"][1])]
        lo, hi = map(float, f["limits_deg"])
        f["limits_deg"] = [180.0 - hi, 180.0 - lo]
        for j, link in enumerate(f["links"]):
            # The link frame is mirrored about its own +x axis: (x, y) -> (x, -y), listed in
            # reverse to stay counter-clockwise.
            link["polygon"] = [[float(x), -float(y)] for x, y in reversed(link["polygon"])]
            if j >= 1:
                llo, lhi = map(float, link.get("limits_deg", [-180, 180]))
                link["limits_deg"] = [-lhi, -llo]
                if "rest_deg" in link:
                    link["rest_deg"] = -float(link["rest_deg"])
        fingers.append(f)
    hand["fingers"] = fingers
    for key in ("start", "goal"):
        s[key]["palm_edge"] = (n - 2 - int(scene[key]["palm_edge"])) % n
        s[key]["x"] = -float(scene[key].get("x", 0.0))
    return s


def perturbed(scene, rng):
    verts = vertices(scene)
    radius = max(math.hypot(x, y) for x, y in verts)
    out = []
    for x, y in verts:
        a = rng.uniform(0.0, 2.0 * math.pi)
        out.append([x + PERTURB * radius * math.cos(a), y + PERTURB * radius * math.sin(a)])
    return with_polygon(scene, out, scene["name"] + "-perturbed")


def rotated(scene, extra):
    s = copy.deepcopy(scene)
    s["object"]["regular"]["rotation_deg"] = float(scene["object"]["regular"].get("rotation_deg", 0.0)) + extra
    s["name"] = scene["name"] + f"-rot{extra:g}"
    return s


def regular_scene(template, sides, start, goal):
    s = copy.deepcopy(template)
    s["name"] = f"regular{sides}-{start}-to-{goal}"
    s["description"] = "invariance base"
    s["object"] = {"regular": {"sides": sides, "circumradius": 22, "rotation_deg": 0}}
    s["start"] = {"palm_edge": start, "x": 0}
    s["goal"] = {"palm_edge": goal, "x": 0}
    return s


def groups(root):
    """(base name, [variant scenes]) for every base problem; the base first."""
    rng = random.Random(SEED)
    bases = []
    for path in sorted((root / "scenes").glob("*.yaml")):
        scene = yaml.safe_load(path.read_text())
        if scene.get("format") == "regrasp.scene/1":
            bases.append(scene)
    template = yaml.safe_load((root / "scenes" / "heptagon.yaml").read_text())
    for sides in range(4, 13):
        for step in (1, 2):
            bases.append(regular_scene(template, sides, 0, step))
    out = []
    for base in bases:
        variants = [base]
        if "regular" in base["object"]:
            variants += [rotated(base, r) for r in ROTATIONS]
        variants += [relabelled(base, SHIFT), mirrored(base), perturbed(base, rng)]
        out.append((base["name"], variants))
    return out


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    binary, root, only = argv[1], pathlib.Path(argv[2]), set(argv[3:])
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        scenes = tmp / "scenes"
        scenes.mkdir()
        table = [g for g in groups(root) if not only or g[0] in only]
        if only and len(table) != len(only):
            print(f"unknown base names among {sorted(only)}", file=sys.stderr)
            return 2
        for _, variants in table:
            for v in variants:
                # The answer must not depend on the machine's speed: no wall-clock budget.
                v.setdefault("planner", {})["time_limit_s"] = 1e6
                (scenes / f"{v['name']}.yaml").write_text(yaml.safe_dump(v, sort_keys=False))
        run = subprocess.run([binary, "batch", str(scenes), "--out", str(tmp / "out"), "--jobs", "2", "--time-limit", "none"],
                             capture_output=True, text=True, timeout=3000)
        if run.returncode not in (0, 3):
            print(f"regrasp batch exited {run.returncode}:\n{run.stderr}", file=sys.stderr)
            return 1
        with open(tmp / "out" / "summary.csv", newline="") as f:
            rows = {r["scene"]: r for r in csv.DictReader(f)}
        passed = failed = 0
        for name, variants in table:
            answers, node_budgets = [], True
            for v in variants:
                r = rows.get(v["name"])
                answers.append((v["name"], r["status"] if r else "missing", r["cf_transitions"] if r else "-"))
                node_budgets = node_budgets and r is not None and r["message"].startswith("budget: max_nodes")
            base = answers[0][1:]
            # A node budget (max_nodes, not the clock) is an answer too: the same in every
            # description when the searches are.
            ok = all(a[1:] == base for a in answers) and (base[0] in ("found", "exhausted") or
                                                          (base[0] == "budget" and node_budgets))
            line = ", ".join(f"{n}: {s} {c}" for n, s, c in answers)
            if ok:
                passed += 1
                print(f"ok   {name}: {base[0]} {base[1]} ({len(answers)} descriptions)")
            else:
                failed += 1
                print(f"FAIL {name}: {line}")
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
