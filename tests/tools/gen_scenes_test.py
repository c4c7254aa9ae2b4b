#!/usr/bin/env python3
"""End-to-end checks of `regrasp gen-scenes` (docs/corpus.md):

* the files are named gen-<seed>-<k:04d>.yaml, are regrasp scene files that `regrasp inspect`
  accepts with both grasps holding the object, and their objects have the stated properties,
  recomputed here independently (vertex count within --sides, convex and counter-clockwise, area
  centroid at the origin, circumradius in [15, 30], start and goal distinct edges);
* determinism: the same seed gives byte-identical files, another seed other objects, and scene k
  is the same file whatever --count is;
* --hand takes the hand, gravity and planner block of a scene file; --max-nodes sets max_nodes;
* existing files are refused (exit 1, nothing changed) unless --force;
* every bad option value gives exit 1 and one line "regrasp: error: ..." naming the option, and
  writes nothing.

Usage: gen_scenes_test.py REGRASP_BINARY PROJECT_ROOT
Prints one line per failure and finally "gen-scenes checks: K failures"; exits 1 on any failure.
"""
import json
import math
import pathlib
import re
import sys
import tempfile

import yaml

from tool_test_support import check, finish, run_program

REGRASP, ROOT = pathlib.Path(sys.argv[1]).resolve(), pathlib.Path(sys.argv[2]).resolve()


def run(*args):
    return run_program(REGRASP, *args)


def gen(out, *args):
    return run("gen-scenes", "--out", out, *args)


def files(directory):
    return {p.name: p.read_bytes() for p in sorted(pathlib.Path(directory).glob("*"))}


def polygon_facts(vertices):
    """(twice the signed area, area centroid, smallest turn cross product, circumradius about the
    origin) by the shoelace formula about the origin."""
    n = len(vertices)
    twice_area = cx = cy = 0.0
    min_turn = math.inf
    for i in range(n):
        (x0, y0), (x1, y1), (x2, y2) = vertices[i], vertices[(i + 1) % n], vertices[(i + 2) % n]
        cross = x0 * y1 - x1 * y0
        twice_area += cross
        cx += (x0 + x1) * cross
        cy += (y0 + y1) * cross
        min_turn = min(min_turn, (x1 - x0) * (y2 - y1) - (y1 - y0) * (x2 - x1))
    radius = max(math.hypot(x, y) for x, y in vertices)
    return twice_area, (cx / (3 * twice_area), cy / (3 * twice_area)), min_turn, radius


def check_corpus(directory, seed, count, sides):
    names = sorted(p.name for p in pathlib.Path(directory).glob("*"))
    check(names == [f"gen-{seed}-{k:04d}.yaml" for k in range(count)], f"seed {seed}: files {names}")
    for k in range(count):
        path = pathlib.Path(directory) / f"gen-{seed}-{k:04d}.yaml"
        if not path.exists():
            continue
        scene = yaml.safe_load(path.read_text())
        tag = path.name
        check(scene["format"] == "regrasp.scene/1" and scene["name"] == path.stem, f"{tag}: format/name")
        check(f"generator version 1): seed {seed}, scene {k}, draw " in scene["description"],
              f"{tag}: description {scene['description']!r}")
        poly = scene["object"]["polygon"]
        check(sides[0] <= len(poly) <= sides[1], f"{tag}: {len(poly)} vertices, --sides {sides}")
        twice_area, centroid, min_turn, radius = polygon_facts(poly)
        check(twice_area > 0 and min_turn > 0, f"{tag}: not convex and counter-clockwise")
        check(math.hypot(*centroid) <= 1e-9 * radius, f"{tag}: centroid {centroid} not at the origin")
        check(15 * (1 - 1e-12) <= radius <= 30 * (1 + 1e-12), f"{tag}: circumradius {radius} outside [15, 30]")
        start, goal = scene["start"]["palm_edge"], scene["goal"]["palm_edge"]
        check(start != goal and 0 <= start < len(poly) and 0 <= goal < len(poly), f"{tag}: edges {start}, {goal}")
        r = run("inspect", path, "--json")
        if check(r.returncode == 0, f"{tag}: inspect exit {r.returncode}: {r.stderr.strip()}"):
            grasps = json.loads(r.stdout)["grasps"]
            check(grasps["start"]["grasp"] != "unstable" and grasps["goal"]["grasp"] != "unstable",
                  f"{tag}: a grasp is unstable")


def check_error(args, pattern, tmp):
    """args are bad: exit 1, one stderr line matching pattern, nothing on stdout, nothing written."""
    out = tmp / "never"
    r = gen(out, *args)
    lines = r.stderr.splitlines()
    check(r.returncode == 1, f"{args}: exit {r.returncode}")
    check(len(lines) == 1 and re.fullmatch(r"regrasp: error: " + pattern, lines[0] if lines else ""),
          f"{args}: stderr {r.stderr!r} does not match {pattern!r}")
    check(r.stdout == "", f"{args}: stdout {r.stdout!r}")
    check(not out.exists(), f"{args}: created {out}")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        # A corpus, and its independent check.
        r = gen(tmp / "a", "--count", 6, "--seed", 3, "--sides", "3-9")
        check(r.returncode == 0, f"gen-scenes exit {r.returncode}: {r.stderr}")
        check(r.stdout.startswith("wrote 6 scenes to "), f"summary {r.stdout!r}")
        check_corpus(tmp / "a", 3, 6, (3, 9))

        # Determinism: same seed -> the same bytes; scene k independent of --count; other seed differs.
        gen(tmp / "b", "--count", 6, "--seed", 3, "--sides", "3-9")
        check(files(tmp / "a") == files(tmp / "b"), "same seed: files differ")
        gen(tmp / "c", "--count", 2, "--seed", 3, "--sides", "3-9")
        a = files(tmp / "a")
        check(files(tmp / "c") == {n: a[n] for n in ("gen-3-0000.yaml", "gen-3-0001.yaml")},
              "--count 2 does not give the first two scenes of --count 6")
        gen(tmp / "d", "--count", 6, "--seed", 4, "--sides", "3-9")
        polys_a = [yaml.safe_load(v)["object"]["polygon"] for v in files(tmp / "a").values()]
        polys_d = [yaml.safe_load(v)["object"]["polygon"] for v in files(tmp / "d").values()]
        check(not any(p in polys_a for p in polys_d), "seed 4 repeats an object of seed 3")

        # --hand and --max-nodes.
        r = gen(tmp / "h", "--count", 2, "--seed", 5, "--sides", "6", "--hand", ROOT / "scenes" / "two-link.yaml",
                "--max-nodes", 77)
        check(r.returncode == 0, f"--hand: exit {r.returncode}: {r.stderr}")
        check_corpus(tmp / "h", 5, 2, (6, 6))
        base = yaml.safe_load((ROOT / "scenes" / "two-link.yaml").read_text())
        for path in sorted((tmp / "h").glob("*.yaml")):
            scene = yaml.safe_load(path.read_text())
            fingers = [(f["name"], f["base"], f["limits_deg"], [l["length"] for l in f["links"]],
                        [l.get("rest_deg", 0) for l in f["links"][1:]]) for f in scene["hand"]["fingers"]]
            want = [(f["name"], f["base"], f["limits_deg"], [l["length"] for l in f["links"]],
                     [l.get("rest_deg", 0) for l in f["links"][1:]]) for f in base["hand"]["fingers"]]
            check(fingers == want, f"{path.name}: hand {fingers} is not two-link's {want}")
            check(scene["planner"]["max_nodes"] == 77, f"{path.name}: max_nodes {scene['planner']['max_nodes']}")
            check("two-link.yaml" in scene["description"], f"{path.name}: description does not name the hand")

        # Existing files: refused unless --force, and then rewritten identically.
        before = files(tmp / "a")
        r = gen(tmp / "a", "--count", 8, "--seed", 3, "--sides", "3-9")
        check(r.returncode == 1 and re.fullmatch(
            r"regrasp: error: --out \S+: \S+gen-3-0000\.yaml exists \(and 5 more of the scenes\); "
            r"pass --force to overwrite\n", r.stderr), f"overwrite refusal: exit {r.returncode}, {r.stderr!r}")
        check(files(tmp / "a") == before, "a refused run changed the directory")
        r = gen(tmp / "a", "--count", 8, "--seed", 3, "--sides", "3-9", "--force")
        after = files(tmp / "a")
        check(r.returncode == 0 and len(after) == 8 and all(after[n] == before[n] for n in before),
              f"--force: exit {r.returncode}, {sorted(after)}")

        # Bad input: one line each, exit 1, nothing written.
        count = r"--count: must be an integer in \[1, 100000\], got '{}'"
        sides = r"--sides: expected A-B with 3 <= A <= B <= 64 \(e\.g\. 3-16, or 7 for 7-7\), got '{}'"
        seed = r"--seed: must be an integer in \[0, 18446744073709551615\], got '{}'"
        for value in ("0", "100001", "-2", "abc", "2.5"):
            check_error(["--seed", 1, "--count", value], count.format(re.escape(value)), tmp)
        for value in ("2-5", "3-65", "9-4", "x", "3-", "-5", "3-7-9"):
            check_error(["--seed", 1, "--count", 1, "--sides", value], sides.format(re.escape(value)), tmp)
        for value in ("-1", "18446744073709551616", "1e3"):
            check_error(["--count", 1, "--seed", value], seed.format(re.escape(value)), tmp)
        check_error(["--count", 1, "--seed", 1, "--max-nodes", "0"],
                    r"--max-nodes: must be an integer in \[1, 10000000\], got '0'", tmp)
        check_error(["--count", 1, "--seed", 1, "--hand", tmp / "missing.yaml"],
                    r"\S+missing\.yaml: cannot read scene file: no such file", tmp)
        check_error(["--seed", 1], r"--count is required \(run 'regrasp gen-scenes --help' for usage\)", tmp)
        (tmp / "file").write_text("x")
        r = gen(tmp / "file", "--count", 1, "--seed", 1)
        check(r.returncode == 1 and r.stderr.endswith(": exists and is not a directory\n"),
              f"--out a file: exit {r.returncode}, {r.stderr!r}")
        r = run("gen-scenes", "--help")
        check(r.returncode == 0 and "--sides" in r.stdout, f"--help: exit {r.returncode}")

    return finish("gen-scenes")


if __name__ == "__main__":
    sys.exit(main())
