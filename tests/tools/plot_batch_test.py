#!/usr/bin/env python3
"""Checks of `regrasp-plot atlas` and `regrasp-plot scaling` (tools/plot_batch.py) on hand-made
inputs:

* atlas_matrix() returns, for a hand-written 4-edge atlas.json, exactly the statuses, colour
  classes, CF-transition numbers and counts written into it (by cell, row = start edge);
* scaling_series() returns the hand-written counters of a benchmark JSON sorted by vertex count,
  skips aggregate rows and other benchmarks, averages repetitions, and falls back to real_time /
  scenes (converted from time_unit) when plan_s is absent;
* the atlas labels its rows and columns e0, e1, ... and, given the object's outline (from the
  atlas's DIR/scenes/ or its scene_file), draws the object with one label per edge, each outside
  its edge's midpoint (matplotlib text artists of the figure);
* batch_series() returns, for a hand-made summary.csv whose rows point at scene files of known
  vertex counts (one missing), the objects per status and vertex count, the (vertex count,
  wall_time_s) points and the unknown rows; `regrasp-plot batch` draws OUT/batch.{png,svg} from a
  batch DIR or the CSV itself, its axes labelled and its legend naming the statuses;
* the figures are written as PNG and SVG (the atlas through build/bin/regrasp-plot, the
  dispatcher), and the same input gives the same SVG bytes;
* bad input (missing file or directory, not JSON, wrong format, wrong cell order, unknown status,
  negative CF transitions, no benchmark runs, a bad counter, bad options) gives exit 1
  and one line "regrasp-plot: error: ..." naming the problem, never a traceback (checked through
  plot_batch.main(argv), which the dispatcher calls, in this process, and once through it).

Usage: plot_batch_test.py PROJECT_ROOT BUILD_DIR
Prints one line per failure and finally "plot_batch checks: K failures"; exits 1 on any failure.
"""
import contextlib
import csv
import io
import json
import pathlib
import re
import sys
import tempfile

from tool_test_support import check, finish, run_program

ROOT, BUILD = (pathlib.Path(a).resolve() for a in sys.argv[1:3])
sys.path.insert(0, str(ROOT / "tools"))
import plot_batch  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.text import Text  # noqa: E402

PLOT = BUILD / "bin" / "regrasp-plot"


def plot(*args):
    return run_program(PLOT, *args, timeout=120)


# A 4-edge atlas. Row i = start edge i; the grid below is what the figure must show.
GRID = [["same", "found:3", "exhausted", "budget"],
        ["found:0", "same", "crashed", "found:12"],
        ["timeout", "invalid", "same", "exhausted"],
        ["exhausted", "found:5", "budget", "same"]]


def atlas_doc():
    cells = []
    for i, row in enumerate(GRID):
        for j, text in enumerate(row):
            status, _, k = text.partition(":")
            found = status == "found"
            cells.append({"start_edge": i, "goal_edge": j, "scene": f"square-{i}-to-{j}", "status": status,
                          "message": "", "cf_transitions": int(k) if found else None,
                          "nodes_start_tree": 10 * i if status not in ("same", "invalid") else None,
                          "nodes_goal_tree": 10 * j if status not in ("same", "invalid") else None,
                          "steps": 100 if status != "same" else None,
                          "wall_time_s": 0.5 if status != "same" else None})
    return {"format": "regrasp.atlas/1", "scene": "square", "scene_file": "scenes/square.yaml", "edges": 4,
            "engine_version": "0.1.0 (test)", "cells": cells}


def bench_doc():
    def run(sides, plan_s, nodes, found, **extra):
        entry = {"name": f"BM_PlanRandomObject/{sides}/iterations:1", "run_name": f"BM_PlanRandomObject/{sides}/iterations:1",
                 "run_type": "iteration", "repetitions": 1, "iterations": 1, "real_time": 99.0, "cpu_time": 98.0,
                 "time_unit": "s", "sides": sides, "scenes": 4, "nodes": nodes, "nodes_max": 2 * nodes,
                 "steps": 100.0 * nodes, "found": found, "exhausted": 1.0 - found, "budget": 0.0, "plan_s": plan_s}
        entry.update(extra)
        return entry
    return {"context": {"host_name": "testhost"}, "benchmarks": [
        run(5, 0.5, 300.0, 0.25),
        run(3, 0.1, 50.0, 0.0),
        {"name": "BM_PlanScene/heptagon", "run_name": "BM_PlanScene/heptagon", "run_type": "iteration",
         "real_time": 800, "time_unit": "ms", "nodes": 627},
        run(4, 0.2, 100.0, 0.5),
        run(4, 0.4, 300.0, 0.0),  # a repetition of 4: averaged with the one above
        dict(run(4, 9.0, 9.0, 1.0), run_type="aggregate", aggregate_name="mean"),  # skipped
    ]}


def two_method_doc():
    doc = bench_doc()
    extra = dict(doc["benchmarks"][1], name="BM_PlanRandomObject/3/1/iterations:1",
                 run_name="BM_PlanRandomObject/3/1/iterations:1", plan_s=7.0)
    doc["benchmarks"].append(extra)
    return doc


def in_process(*args):
    """plot_batch.main as the dispatcher calls it (argv starting with the family), in this
    process (importing matplotlib once keeps the test quick): (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            status = plot_batch.main([str(a) for a in args])
    except SystemExit as e:  # argparse's --help
        status = e.code
    return status, out.getvalue(), err.getvalue()


def expect_error(args, pattern, what):
    status, _, stderr = in_process(*args)
    lines = stderr.splitlines()
    check(status == 1 and len(lines) == 1 and re.fullmatch(r"regrasp-plot: error: " + pattern, lines[0]),
          f"{what}: exit {status}, stderr {stderr!r} does not match {pattern!r}")


def check_images(out, name, what):
    for ext in ("png", "svg"):
        path = out / f"{name}.{ext}"
        if not check(path.is_file(), f"{what}: {path.name} missing"):
            continue
        data = path.read_bytes()
        ok = data[:8] == b"\x89PNG\r\n\x1a\n" if ext == "png" else b"<svg" in data[:2000]
        check(ok and len(data) > 5000, f"{what}: {path.name} is not a {ext} figure ({len(data)} bytes)")


def texts(fig):
    """Every text artist of fig with its axes: [(text, axes or None, (x, y))]."""
    return [(t.get_text(), t.axes, t.get_position()) for t in fig.findobj(Text) if t.get_text()]


def test_atlas_labels(tmp):
    """Tick labels e0..e3 on both axes; with an outline, an inset with one label per edge placed
    outside its edge's midpoint (0.16 R along the outward normal, within 1e-9); the outline is
    found in DIR/scenes/ first, else scene_file."""
    m = plot_batch.atlas_matrix(atlas_doc())
    fig = plot_batch.atlas_figure(m)
    main_ax = fig.axes[0]
    check([t.get_text() for t in main_ax.get_xticklabels()] == ["e0", "e1", "e2", "e3"] and
          [t.get_text() for t in main_ax.get_yticklabels()] == ["e0", "e1", "e2", "e3"],
          f"atlas ticks: {[t.get_text() for t in main_ax.get_xticklabels()]}")
    check(len(fig.axes) == 1, "atlas without an outline has an inset")
    plot_batch.plt.close(fig)
    square = np.array([[10.0, 0.0], [0.0, 10.0], [-10.0, 0.0], [0.0, -10.0]])
    fig = plot_batch.atlas_figure(m, square)
    inset = [a for a in fig.axes if a is not fig.axes[0]]
    if check(len(inset) == 1, f"atlas with an outline: {len(inset)} insets"):
        labels = {t: pos for t, ax, pos in texts(fig) if ax is inset[0] and re.fullmatch(r"e\d+", t)}
        check(sorted(labels) == ["e0", "e1", "e2", "e3"], f"atlas inset edge labels {sorted(labels)}")
        for k in range(4):
            a, b = square[k], square[(k + 1) % 4]
            d = (b - a) / np.linalg.norm(b - a)
            want = (a + b) / 2 + 0.16 * 10.0 * np.array([d[1], -d[0]])
            got = np.array(labels.get(f"e{k}", (np.nan, np.nan)))
            check(np.allclose(got, want, atol=1e-9), f"atlas inset e{k} at {got}, want {want}")
    plot_batch.plt.close(fig)
    d = tmp / "atlas-outline"
    (d / "scenes").mkdir(parents=True)
    (d / "scenes" / "square-e0-to-e1.yaml").write_text((ROOT / "scenes" / "square.yaml").read_text())
    outline = plot_batch.atlas_outline(d, {"scene_file": str(tmp / "missing.yaml")})
    check(outline is not None and len(outline) == 4, "atlas_outline: not read from DIR/scenes/")
    outline = plot_batch.atlas_outline(tmp / "nowhere", {"scene_file": str(ROOT / "scenes" / "heptagon.yaml")})
    check(outline is not None and len(outline) == 7, "atlas_outline: not read from scene_file")
    check(plot_batch.atlas_outline(tmp / "nowhere", {"scene_file": "missing.yaml"}) is None, "atlas_outline: not None")


SUMMARY_HEADER = ("index,scene,file,scene_sha256,status,message,cf_transitions,nodes_start_tree,nodes_goal_tree,"
                  "steps,wall_time_s,method,engine_version")


def test_batch(tmp):
    """batch_series on a hand-made summary (scene files of 4, 4, 7 and 12 vertices and one
    missing) and the figure through the dispatcher; bad summaries are one error line."""
    scenes = tmp / "batch-scenes"
    scenes.mkdir()
    for name, sides in (("a", 4), ("b", 4), ("c", 7)):
        (scenes / f"{name}.yaml").write_text(f"format: regrasp.scene/1\nname: {name}\n"
                                             f"object: {{regular: {{sides: {sides}, circumradius: 20}}}}\n")
    (scenes / "d.yaml").write_text("format: regrasp.scene/1\nname: d\nobject:\n  polygon: " +
                                   json.dumps([[20 * np.cos(k * np.pi / 6), 20 * np.sin(k * np.pi / 6)] for k in range(12)]) + "\n")
    rows = [("a", "found", "0.5"), ("b", "exhausted", "0.25"), ("c", "found", "2"), ("d", "budget", "30"),
            ("e", "invalid", "")]
    batch_dir = tmp / "batch"
    batch_dir.mkdir()
    with open(batch_dir / "summary.csv", "w", newline="") as f:
        f.write(SUMMARY_HEADER + "\n")
        w = csv.writer(f, lineterminator="\n")
        for k, (name, status, t) in enumerate(rows):
            w.writerow([k, name, f"batch-scenes/{name}.yaml", "", status, "m", "", "", "", "", t, "contact", "0"])
    read = plot_batch.read_summary(batch_dir / "summary.csv")
    counts = [plot_batch.scene_vertex_count(r["file"], [batch_dir, tmp]) for r in read]
    check(counts == [4, 4, 7, 12, None], f"batch vertex counts {counts}")
    s = plot_batch.batch_series(read, counts)
    check(s["sides"] == [4, 7, 12], f"batch sides {s['sides']}")
    check(s["counts"]["found"] == [1, 1, 0] and s["counts"]["exhausted"] == [1, 0, 0] and
          s["counts"]["budget"] == [0, 0, 1] and s["counts"]["invalid"] == [0, 0, 0], f"batch counts {s['counts']}")
    check(s["points"]["found"] == [(4, 0.5), (7, 2.0)] and s["points"]["budget"] == [(12, 30.0)],
          f"batch points {s['points']}")
    check(s["unknown"] == 1 and s["total"]["invalid"] == 1, f"batch unknown {s['unknown']}, totals {s['total']}")
    fig = plot_batch.batch_figure(s, "t")
    labels = {t for t, _, _ in texts(fig)}
    for want in ("object vertices", "planning time wall_time_s [s] (log)", "objects", "found (2)", "exhausted (1)",
                 "budget (1)", "status per vertex count"):
        check(want in labels, f"batch figure lacks the text {want!r}")
    plot_batch.plt.close(fig)
    for source in (batch_dir, batch_dir / "summary.csv"):
        out = tmp / f"batch-figs-{source.name}"
        r = plot("batch", source, "--out", out)
        check(r.returncode == 0 and "5 scenes (2 found, 1 exhausted, 1 budget, 1 invalid)" in r.stdout
              and "vertex counts 4, 7, 12, 1 unknown" in r.stdout, f"batch {source.name}: {r.returncode} {r.stdout!r} {r.stderr!r}")
        check_images(out, "batch", f"batch {source.name}")
    bad = tmp / "bad-summary.csv"
    bad.write_text("index,scene\n0,a\n")
    expect_error(["batch", bad, "--out", tmp / "never"], r"\S+bad-summary\.csv: not a batch summary \(no column file, "
                 r"status, wall_time_s\)", "batch: not a summary")
    (tmp / "odd.csv").write_text(SUMMARY_HEADER + "\n0,a,a.yaml,,lost,m,,,,,1,contact,0\n")
    expect_error(["batch", tmp / "odd.csv", "--out", tmp / "never"], r"\S+odd\.csv: row 1: status: expected one of found, .*"
                 r"got \"lost\"", "batch: unknown status")
    expect_error(["batch", tmp / "none.csv", "--out", tmp / "never"], r"\S+none\.csv: no such file", "batch: missing")


def main():
    # --- numbers behind the atlas ------------------------------------------------------------
    m = plot_batch.atlas_matrix(atlas_doc())
    check(m["edges"] == 4 and m["scene"] == "square", f"atlas: edges {m['edges']}, scene {m['scene']}")
    for i, row in enumerate(GRID):
        for j, text in enumerate(row):
            status, _, k = text.partition(":")
            cls = status if status in ("found", "exhausted", "budget", "same") else "other"
            check(m["status"][i][j] == status, f"atlas [{i}][{j}]: status {m['status'][i][j]}, wrote {status}")
            check(m["category"][i][j] == cls, f"atlas [{i}][{j}]: class {m['category'][i][j]}, expected {cls}")
            check(m["cf_transitions"][i][j] == (int(k) if k else None),
                  f"atlas [{i}][{j}]: cf_transitions {m['cf_transitions'][i][j]}, wrote {k or None}")
    check(m["counts"] == {"found": 4, "exhausted": 3, "budget": 2, "other": 3, "same": 4}, f"atlas counts {m['counts']}")
    # A found cell without its number of transitions is kept (drawn as "?"), not refused.
    doc = atlas_doc()
    doc["cells"][1]["cf_transitions"] = None
    check(plot_batch.atlas_matrix(doc)["cf_transitions"][0][1] is None, "atlas: found cell with null transitions")

    # --- numbers behind the scaling figure ---------------------------------------------------
    s = plot_batch.scaling_series(bench_doc())
    check(s["sides"] == [3, 4, 5], f"scaling sides {s['sides']}")
    check(s["plan_s"] == [0.1, (0.2 + 0.4) / 2, 0.5], f"scaling plan_s {s['plan_s']}")
    check(s["cpu_s"] == [98.0 / 4] * 3, f"scaling cpu_s (cpu_time 98 s over 4 scenes) {s['cpu_s']}")
    check(s["nodes"] == [50.0, 200.0, 300.0], f"scaling nodes {s['nodes']}")
    check(s["nodes_max"] == [100.0, 600.0, 600.0], f"scaling nodes_max (largest of the repetitions) {s['nodes_max']}")
    check(s["found"] == [0.0, 0.25, 0.25] and s["exhausted"] == [1.0, 0.75, 0.75], f"scaling fractions {s}")
    check(s["runs"] == [1, 2, 1], f"scaling runs {s['runs']}")
    # Two methods: runs /<sides>/0 (and those without the argument) are the thesis method's,
    # /<sides>/1 the contact method's; each series holds only its own.
    doc = bench_doc()
    for e in list(doc["benchmarks"]):
        if e["name"].startswith("BM_PlanRandomObject/3/"):
            c = dict(e, name="BM_PlanRandomObject/3/1/iterations:1", run_name="BM_PlanRandomObject/3/1/iterations:1",
                     plan_s=7.0, found=1.0, exhausted=0.0)
            doc["benchmarks"].append(c)
            e["name"] = e["run_name"] = "BM_PlanRandomObject/3/0/iterations:1"
    check(plot_batch.scaling_methods(doc) == ["thesis", "contact"], f"scaling methods {plot_batch.scaling_methods(doc)}")
    t, c = plot_batch.scaling_series(doc), plot_batch.scaling_series(doc, method="contact")
    check(t["sides"] == [3, 4, 5] and t["plan_s"][0] == 0.1 and c["sides"] == [3] and c["plan_s"] == [7.0] and
          c["found"] == [1.0], f"scaling by method: thesis {t['sides']} {t['plan_s']}, contact {c['sides']} {c['plan_s']}")
    check(plot_batch.scaling_methods(bench_doc()) == ["thesis"], "scaling: runs without a method are the thesis method's")

    # Without plan_s: real_time in ms over 4 scenes.
    doc = bench_doc()
    for e in doc["benchmarks"]:
        if "plan_s" in e:
            del e["plan_s"]
            e["real_time"], e["cpu_time"], e["time_unit"] = 2000.0, 1000.0, "ms"
    fallback = plot_batch.scaling_series(doc)
    check(fallback["plan_s"] == [0.5, 0.5, 0.5] and fallback["cpu_s"] == [0.25, 0.25, 0.25],
          f"scaling: real_time fallback and ms conversion {fallback['plan_s']} {fallback['cpu_s']}")

    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        test_atlas_labels(tmp)
        test_batch(tmp)
        # --- the figures through the dispatcher -------------------------------------------------
        (tmp / "atlas").mkdir()
        (tmp / "atlas" / "atlas.json").write_text(json.dumps(atlas_doc()))
        r = plot("atlas", tmp / "atlas", "--out", tmp / "figs")
        check(r.returncode == 0 and "4 found, 3 exhausted, 2 budget, 3 other" in r.stdout,
              f"atlas: exit {r.returncode}, {r.stdout!r} {r.stderr!r}")
        check_images(tmp / "figs", "atlas", "atlas")
        svg = (tmp / "figs" / "atlas.svg").read_bytes()
        in_process("atlas", tmp / "atlas", "--out", tmp / "figs2")
        check((tmp / "figs2" / "atlas.svg").read_bytes() == svg, "atlas: the SVG differs between two runs")
        (tmp / "bench.json").write_text(json.dumps(bench_doc()))
        status, stdout, stderr = in_process("scaling", tmp / "bench.json", "--out", tmp / "figs")
        check(status == 0 and "3 vertex counts" in stdout, f"scaling: exit {status}, {stderr!r}")
        check_images(tmp / "figs", "scaling", "scaling")
        (tmp / "bench2.json").write_text(json.dumps(two_method_doc()))
        status, stdout, stderr = in_process("scaling", tmp / "bench2.json", "--out", tmp / "figs3")
        check(status == 0 and "3 vertex counts (thesis method)" in stdout and "1 vertex counts (contact method)" in stdout,
              f"scaling, two methods: exit {status}, {stdout!r} {stderr!r}")
        check_images(tmp / "figs3", "scaling", "scaling (two methods)")
        # The dispatcher passes errors through unchanged: one line, exit 1.
        r = plot("scaling", tmp / "missing.json", "--out", tmp / "never")
        check(r.returncode == 1 and re.fullmatch(r"regrasp-plot: error: \S+missing\.json: no such file\n", r.stderr),
              f"dispatcher error: exit {r.returncode}, {r.stderr!r}")

        # --- bad input ---------------------------------------------------------------------------
        def atlas_with(change, name):
            d = tmp / name
            d.mkdir()
            doc = atlas_doc()
            change(doc)
            (d / "atlas.json").write_text(json.dumps(doc))
            return d

        out = tmp / "never"
        expect_error(["atlas", tmp / "nope", "--out", out], r"\S+nope: not a directory .*", "atlas: missing DIR")
        expect_error(["atlas", tmp / "figs", "--out", out], r"\S+atlas\.json: no such file", "atlas: no atlas.json")
        bad = tmp / "badjson"
        bad.mkdir()
        (bad / "atlas.json").write_text("{not json")
        expect_error(["atlas", bad, "--out", out], r"\S+atlas\.json: not JSON: .* line 1 column 2", "atlas: not JSON")
        expect_error(["atlas", atlas_with(lambda d: d.update(format="regrasp.plan/1"), "fmt"), "--out", out],
                     r"\S+atlas\.json: format: expected 'regrasp\.atlas/1', got \"regrasp\.plan/1\"", "atlas: format")
        expect_error(["atlas", atlas_with(lambda d: d["cells"].pop(), "short"), "--out", out],
                     r"\S+: cells: expected a list of edges\^2 = 16 cells, got 15 cells", "atlas: missing cell")

        def swap(d):
            d["cells"][1], d["cells"][4] = d["cells"][4], d["cells"][1]
        expect_error(["atlas", atlas_with(swap, "order"), "--out", out],
                     r"\S+: cells\[1\]: start_edge: expected 0 \(cells in row-major order\), got 1", "atlas: order")
        expect_error(["atlas", atlas_with(lambda d: d["cells"][2].update(status="lost"), "status"), "--out", out],
                     r"\S+: cells\[2\]: status: expected one of found, .*, got \"lost\"", "atlas: unknown status")
        expect_error(["atlas", atlas_with(lambda d: d["cells"][1].update(cf_transitions=-1), "negk"), "--out", out],
                     r"\S+: cells\[1\]: cf_transitions: expected a non-negative integer or null, got -1",
                     "atlas: negative transitions")
        expect_error(["atlas", atlas_with(lambda d: d["cells"][0].update(status="found", cf_transitions=1), "diag"),
                      "--out", out], r"\S+: cells\[0\]: status: 'found' on the diagonal .*", "atlas: diagonal")

        def bench_with(change, name):
            doc = bench_doc()
            change(doc)
            (tmp / name).write_text(json.dumps(doc))
            return tmp / name
        expect_error(["scaling", tmp / "missing.json", "--out", out], r"\S+missing\.json: no such file", "scaling: missing")
        expect_error(["scaling", bench_with(lambda d: d.pop("benchmarks"), "b1.json"), "--out", out],
                     r"\S+b1\.json: not a Google Benchmark JSON file \(no 'benchmarks' list\)", "scaling: not benchmark")
        expect_error(["scaling", bench_with(lambda d: d.update(benchmarks=d["benchmarks"][2:3]), "b2.json"), "--out", out],
                     r"\S+b2\.json: no BM_PlanRandomObject/<sides> runs .*", "scaling: no runs")
        expect_error(["scaling", bench_with(lambda d: d["benchmarks"][0].update(nodes="many"), "b3.json"), "--out", out],
                     r"\S+b3\.json: benchmarks\[0\]: nodes: expected a finite non-negative number, got \"many\"",
                     "scaling: bad counter")
        expect_error(["scaling", bench_with(lambda d: d["benchmarks"][1].update(found=1.5), "b4.json"), "--out", out],
                     r"\S+b4\.json: benchmarks\[1\]: found: a fraction must be <= 1, got 1\.5", "scaling: bad fraction")
        expect_error(["scaling", tmp / "bench.json", "--out", out, "--format", "gif"],
                     r"--format 'gif': choose from png,svg \(comma-separated\)", "scaling: --format")
        expect_error(["scaling", tmp / "bench.json"], r".*--out.* \(see --help\)", "scaling: no --out")
        check(not out.exists(), "a failed run created its output directory")

    return finish("plot_batch")


if __name__ == "__main__":
    sys.exit(main())
