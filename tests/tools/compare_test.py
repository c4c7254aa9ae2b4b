#!/usr/bin/env python3
"""End-to-end checks of `regrasp compare SCENE... --out DIR [--methods LIST]` and of `--method`:

* compare over scenes/heptagon-slide.yaml and scenes/square.yaml with both methods: exit 0,
  DIR/compare.csv with the documented columns (docs/batch.md) and one row per scene in order,
  every method's cells present; each cell equal to what `regrasp plan SCENE --method M --json`
  reports for the same file (status, CF transitions and path length when found, steps), and that
  plan's stats.method is M; DIR/compare.md holds a table row per scene and the found counts;
  stdout is compare.md;
* `--methods contact,thesis`: the columns in that order and the same values as the first run
  (everything but the wall times is deterministic); `--methods thesis`: thesis columns only;
* bad input exits 1 with one stderr line and writes nothing: a missing scene, an unknown or
  repeated method, an --out that is a file; `plan --method` and `batch --method` with an unknown
  method likewise.

Whether the two methods plan differently is not assumed.

Usage: compare_test.py REGRASP_BINARY PROJECT_ROOT
"""
import csv
import io
import json
import math
import pathlib
import re
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from tool_test_support import check, check_error, finish, run_program  # noqa: E402

ERROR_LINE = re.compile(r"^regrasp: error: \S.*\n$")
METHOD_COLUMNS = ("status", "cf_transitions", "joint_path_deg", "steps", "wall_time_s")


def columns(methods):
    return ["scene", "file"] + [f"{m}_{c}" for m in methods for c in METHOD_COLUMNS]


def read_csv(path):
    text = pathlib.Path(path).read_text()
    return text.splitlines()[0].split(","), list(csv.DictReader(io.StringIO(text)))


def without_times(rows):
    return [{k: v for k, v in r.items() if not k.endswith("_wall_time_s")} for r in rows]


def main():
    binary, root = pathlib.Path(sys.argv[1]).resolve(), pathlib.Path(sys.argv[2]).resolve()
    scenes = [root / "scenes" / "heptagon-slide.yaml", root / "scenes" / "square.yaml"]
    names = ["heptagon-slide", "square-0-to-1"]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)

        # --- both methods ---------------------------------------------------------------------
        out = tmp / "cmp"
        r = run_program(binary, "compare", *scenes, "--out", out)
        check(r.returncode == 0, f"compare: exit {r.returncode}: {r.stderr.strip()!r}")
        header, rows = read_csv(out / "compare.csv")
        check(header == columns(["thesis", "contact"]), f"compare.csv header {header}")
        check([row["scene"] for row in rows] == names, f"rows {[row['scene'] for row in rows]}, expected {names}")
        check([row["file"] for row in rows] == [str(s) for s in scenes], f"files {[row['file'] for row in rows]}")
        md = (out / "compare.md").read_text() if (out / "compare.md").is_file() else ""
        check(md != "" and r.stdout.startswith(md), "stdout begins with compare.md")
        check(len(r.stderr.strip().splitlines()) == 4, f"one progress line per plan: {r.stderr!r}")
        for row, scene in zip(rows, scenes):
            check(re.search(rf"^\| {re.escape(row['scene'])} \| {row['thesis_status']} \|", md, re.M) is not None,
                  f"compare.md has a row for {row['scene']}")
            for method in ("thesis", "contact"):
                cell = {c: row[f"{method}_{c}"] for c in METHOD_COLUMNS}
                what = f"{row['scene']} {method}"
                check(cell["status"] in ("found", "exhausted", "budget"), f"{what}: status {cell['status']!r}")
                check(float(cell["wall_time_s"]) >= 0, f"{what}: wall_time_s {cell['wall_time_s']!r}")
                direct = run_program(binary, "plan", scene, "--method", method, "--out", tmp / "plans" / what.replace(" ", "-"),
                                     "--json", "--time-limit", "none")
                check(direct.returncode == (0 if cell["status"] == "found" else 3),
                      f"{what}: regrasp plan exit {direct.returncode} for a {cell['status']} cell")
                if direct.returncode not in (0, 3):
                    continue
                summary = json.loads(direct.stdout)
                stats = summary["stats"]
                check(stats["method"] == method, f"{what}: regrasp plan --method {method} reports {stats['method']!r}")
                check(cell["status"] == summary["status"],
                      f"{what}: compare says {cell['status']}, regrasp plan --method says {summary['status']}")
                check(cell["steps"] == str(stats["steps"]), f"{what}: steps {cell['steps']}, plan says {stats['steps']}")
                if summary["status"] == "found":
                    check(cell["cf_transitions"] == str(stats["cf_transitions"]),
                          f"{what}: cf_transitions {cell['cf_transitions']}, plan says {stats['cf_transitions']}")
                    deg = math.degrees(stats["joint_path_rad"])
                    check(cell["joint_path_deg"] != "" and math.isclose(float(cell["joint_path_deg"]), deg, rel_tol=1e-12),
                          f"{what}: joint_path_deg {cell['joint_path_deg']!r}, plan says {deg} deg")
                    plan = json.loads((tmp / "plans" / what.replace(" ", "-") / "plan.json").read_text())
                    q = [s["joints_rad"] for s in plan["trajectory"]]
                    length = sum(math.dist(a, b) for a, b in zip(q, q[1:]))
                    check(math.isclose(stats["joint_path_rad"], length, rel_tol=1e-12),
                          f"{what}: stats.joint_path_rad {stats['joint_path_rad']}, the trajectory's length {length}")
                else:
                    check(cell["cf_transitions"] == "" and cell["joint_path_deg"] == "",
                          f"{what}: a {cell['status']} cell has cf_transitions {cell['cf_transitions']!r}, "
                          f"joint_path_deg {cell['joint_path_deg']!r}")
        found = {m: sum(row[f"{m}_status"] == "found" for row in rows) for m in ("thesis", "contact")}
        check(f"Found: thesis {found['thesis']} of 2, contact {found['contact']} of 2." in md,
              f"compare.md's found counts ({found}): {md[-200:]!r}")
        check(rows and rows[0]["thesis_status"] == "found", "the thesis method finds the heptagon slide")

        # --- the order of --methods; determinism ----------------------------------------------
        r = run_program(binary, "compare", *scenes, "--out", tmp / "cmp2", "--methods", "contact,thesis")
        check(r.returncode == 0, f"compare --methods contact,thesis: exit {r.returncode}: {r.stderr.strip()!r}")
        header2, rows2 = read_csv(tmp / "cmp2" / "compare.csv")
        check(header2 == columns(["contact", "thesis"]), f"--methods contact,thesis: header {header2}")
        check(without_times(rows2) == without_times(rows),
              "a second run (methods in the other order) gives the same cells apart from the wall times")
        r = run_program(binary, "compare", scenes[0], "--out", tmp / "cmp3", "--methods", "thesis")
        header3, rows3 = read_csv(tmp / "cmp3" / "compare.csv") if r.returncode == 0 else ([], [])
        check(r.returncode == 0 and header3 == columns(["thesis"]) and len(rows3) == 1,
              f"--methods thesis: exit {r.returncode}, header {header3}")

        # --- bad input ------------------------------------------------------------------------
        (tmp / "a-file").write_text("mine\n")
        bad = [
            (("compare", scenes[0], tmp / "missing.yaml", "--out", tmp / "x"), r"missing\.yaml: no such file"),
            (("compare", scenes[0], "--out", tmp / "x", "--methods", "thesis,rrt"),
             r"--methods thesis,rrt: unknown method 'rrt' \(expected thesis or contact\)"),
            (("compare", scenes[0], "--out", tmp / "x", "--methods", "contact,contact"), r"listed twice"),
            (("compare", scenes[0], "--out", tmp / "x", "--methods", ""), r"expected a comma-separated list"),
            (("compare", scenes[0], "--out", tmp / "a-file"), r"exists and is not a directory"),
            (("compare", "--out", tmp / "x"), r"SCENE_OR_DIR is required"),
            (("plan", scenes[0], "--out", tmp / "x", "--method", "Thesis"),
             r"--method Thesis: unknown method \(expected thesis or contact\)"),
            (("batch", scenes[0], "--out", tmp / "x", "--method", "rrt"),
             r"--method rrt: unknown method \(expected thesis or contact\)"),
        ]
        for args, pattern in bad:
            check_error(run_program(binary, *args), ERROR_LINE, pattern, " ".join(map(str, args[:1] + args[-2:])))
        check(not (tmp / "x").exists(), "refused commands created no --out")
        check((tmp / "a-file").read_text() == "mine\n", "a refused compare left the file alone")
    return finish("compare")


if __name__ == "__main__":
    sys.exit(main())
