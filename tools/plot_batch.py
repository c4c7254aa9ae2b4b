#!/usr/bin/env python3
"""regrasp-plot atlas | scaling: figures of many plans at once.

Usage:
  regrasp-plot atlas DIR --out OUT [--format png,svg]
  regrasp-plot scaling BENCH.json --out OUT [--format png,svg]
  regrasp-plot batch DIR_OR_SUMMARY.csv --out OUT [--format png,svg]

atlas: reads DIR/atlas.json (format regrasp.atlas/1, written by `regrasp atlas`: one cell per
(start edge, goal edge) pair of one object, row-major) and draws OUT/atlas.{png,svg}, the
edge-to-edge matrix: rows are the start edge, columns the goal edge, each cell coloured by its
status (found / exhausted / budget / other: invalid, crashed, timeout; the diagonal is "same"),
with the number of CF transitions written in every found cell ("?" where the atlas has none).
The rows and columns are labelled e0, e1, ... (the object's edges, numbered as docs/formats.md
says: edge i joins vertices i and i + 1), and beside the matrix the object itself is drawn at rest
with those edge numbers (and its vertex numbers), from the atlas's own scene files (DIR/scenes/,
else its scene_file), when one can be read.

scaling: reads a Google Benchmark JSON file (regrasp-bench --benchmark_out=..., as `make scaling`
writes out/scaling.json) and draws OUT/scaling.{png,svg} from its BM_PlanRandomObject/<sides>
and BM_PlanRandomObject/<sides>/<method> runs (method 0 or absent: thesis, 1: contact): planning
time per scene (wall clock and CPU) and CF-tree nodes per scene (mean and largest) against the
object's vertex count, both on log axes, one line style per method, and the fraction of the
corpus found / exhausted / out of budget, one bar per method.
Repeated runs of one vertex count (--benchmark_repetitions) are averaged; aggregate rows (mean,
median, stddev) are skipped.

batch: reads a batch's summary.csv (DIR/summary.csv, or a summary CSV itself; docs/formats.md §7)
and draws OUT/batch.{png,svg}: the status of every scene (one dot per object, coloured by status)
at its planning time (wall_time_s, log axis) against the object's vertex count, and the number of
objects of each status per vertex count (stacked bars). The vertex count is read from each row's
scene file (`file`, as the batch found it: tried as given, then from the summary's directory and
its parent); rows whose scene cannot be read are counted as "vertex count unknown".

The numbers behind the figures come from atlas_matrix(), scaling_series() and batch_series(), which
tests/tools/plot_batch_test.py checks against hand-made inputs. A plain-text summary goes to
stdout. Bad input gives one line "regrasp-plot: error: ..." on stderr and exit status 1.
"""
import csv
import json
import math
import pathlib
import re
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from plotting.cli import family_main, family_parser  # noqa: E402
from plotting.errors import PROG, PlotError, one_line  # noqa: E402
from plotting.figures import make_out_dir, parse_formats, plt, save  # noqa: E402
from plotting.logs import load_json  # noqa: E402
from plotting.scene import Scene  # noqa: E402
import yaml  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
import numpy as np  # noqa: E402

ATLAS_FORMAT = "regrasp.atlas/1"
STATUSES = ("found", "exhausted", "budget", "invalid", "crashed", "timeout", "same")
# Colour classes of the atlas, in the order of their colour map index.
CATEGORIES = ("found", "exhausted", "budget", "other", "same")
CATEGORY_COLORS = ("#27ae60", "#d5dbdb", "#f5b041", "#cb4335", "#ffffff")
CATEGORY_LABELS = {"found": "found", "exhausted": "exhausted", "budget": "budget spent",
                   "other": "invalid / crashed / timeout", "same": "same edge"}
SCALING_BENCHMARK = "BM_PlanRandomObject"
SCALING_METHODS = ("thesis", "contact")  # the benchmark's second argument
# BM_PlanRandomObject/<sides>[/<method>][/iterations:N ...]
SCALING_PATTERN = re.compile(re.escape(SCALING_BENCHMARK) + r"/(\d+)(?:/(\d+))?(/.*)?$")
TIME_UNITS_S = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def category(status):
    """The colour class of an atlas cell status."""
    return status if status in ("found", "exhausted", "budget", "same") else "other"


# ---------------------------------------------------------------------------------------------
# atlas


def _is_int(v):
    return isinstance(v, int) and not isinstance(v, bool)


def atlas_matrix(doc, source="atlas.json"):
    """Checks a regrasp.atlas/1 document and returns the numbers the atlas figure shows:
    {"scene": name, "edges": n, "status": n x n list of status strings, "category": n x n list of
    colour classes (CATEGORIES), "cf_transitions": n x n list of ints (None where absent),
    "counts": {category: number of cells}}, indexed [start_edge][goal_edge].
    Raises PlotError naming the first problem (source, cell index, key and value)."""
    if not isinstance(doc, dict):
        raise PlotError(f"{source}: not a regrasp atlas (a JSON object with 'format': '{ATLAS_FORMAT}')")
    if doc.get("format") != ATLAS_FORMAT:
        raise PlotError(f"{source}: format: expected '{ATLAS_FORMAT}', got {json.dumps(doc.get('format'))}")
    n = doc.get("edges")
    if not _is_int(n) or not 2 <= n <= 1024:
        raise PlotError(f"{source}: edges: expected an integer in [2, 1024], got {json.dumps(n)}")
    cells = doc.get("cells")
    if not isinstance(cells, list) or len(cells) != n * n:
        got = f"{len(cells)} cells" if isinstance(cells, list) else json.dumps(cells)[:40]
        raise PlotError(f"{source}: cells: expected a list of edges^2 = {n * n} cells, got {got}")
    status = [[None] * n for _ in range(n)]
    transitions = [[None] * n for _ in range(n)]
    for index, cell in enumerate(cells):
        where = f"{source}: cells[{index}]"
        if not isinstance(cell, dict):
            raise PlotError(f"{where}: expected an object, got {json.dumps(cell)[:40]}")
        i, j = divmod(index, n)
        for key, want in (("start_edge", i), ("goal_edge", j)):
            if cell.get(key) != want or not _is_int(cell.get(key)):
                raise PlotError(f"{where}: {key}: expected {want} (cells in row-major order), "
                                f"got {json.dumps(cell.get(key))}")
        s = cell.get("status")
        if s not in STATUSES:
            raise PlotError(f"{where}: status: expected one of {', '.join(STATUSES)}, got {json.dumps(s)}")
        if (s == "same") != (i == j):
            raise PlotError(f"{where}: status: '{s}' {'on' if i == j else 'off'} the diagonal "
                            f"(the diagonal, and only it, is 'same')")
        k = cell.get("cf_transitions")
        if k is not None and (not _is_int(k) or k < 0):
            raise PlotError(f"{where}: cf_transitions: expected a non-negative integer or null, got {json.dumps(k)}")
        status[i][j] = s
        transitions[i][j] = k
    categories = [[category(s) for s in row] for row in status]
    counts = {c: sum(row.count(c) for row in categories) for c in CATEGORIES}
    return {"scene": str(doc.get("scene", "")), "edges": n, "status": status, "category": categories,
            "cf_transitions": transitions, "counts": counts}


def atlas_outline(directory, doc):
    """The object outline (O frame, an n x 2 array) of an atlas: from the first readable scene of
    DIR/scenes/, else the atlas's scene_file; None when neither can be read."""
    candidates = sorted((pathlib.Path(directory) / "scenes").glob("*.yaml"))[:1]
    if isinstance(doc, dict) and isinstance(doc.get("scene_file"), str):
        candidates.append(pathlib.Path(doc["scene_file"]))
    for path in candidates:
        try:
            return Scene(path).outline
        except PlotError:
            continue
    return None


def edge_labels(n):
    """The edge names of an n-edge object: e0, e1, ..."""
    return [f"e{k}" for k in range(n)]


def draw_object_edges(ax, outline):
    """The object at rest (O frame) on ax with its edge numbers outside each edge's midpoint and
    its vertex numbers just inside each vertex."""
    pts = np.asarray(outline, dtype=float)
    n = len(pts)
    closed = np.vstack([pts, pts[:1]])
    ax.fill(pts[:, 0], pts[:, 1], color="#a9cce3", ec="#1b4f72", lw=1.2)
    radius = float(np.max(np.linalg.norm(pts, axis=1)))
    for k in range(n):
        a, b = closed[k], closed[k + 1]
        d = (b - a) / np.linalg.norm(b - a)
        outward = np.array([d[1], -d[0]])  # counter-clockwise outline: the outside is on the right
        at = (a + b) / 2 + 0.16 * radius * outward
        ax.text(at[0], at[1], f"e{k}", ha="center", va="center", fontsize=9, color="#7d3c98",
                fontstyle="italic", gid=f"edge-label-{k}")
        v = 0.74 * pts[k]
        ax.text(v[0], v[1], f"v{k}", ha="center", va="center", fontsize=7, color="#1b4f72")
    ax.set_aspect("equal")
    lim = 1.35 * radius
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.axis("off")
    ax.set_title("the object: edge eN joins vN and vN+1", fontsize=8)


def atlas_figure(matrix, outline=None):
    """The atlas figure (returned, not saved); outline: the object's vertices (O frame) for the
    inset that names its edges, or None."""
    n = matrix["edges"]
    codes = np.array([[CATEGORIES.index(c) for c in row] for row in matrix["category"]])
    size = min(12.0, 2.5 + 0.55 * n)
    fig, ax = plt.subplots(figsize=(size + 2.6, size))
    ax.imshow(codes, cmap=ListedColormap(CATEGORY_COLORS), vmin=-0.5, vmax=len(CATEGORIES) - 0.5,
              interpolation="nearest")
    font = max(5, min(11, int(130 / n)))
    for i in range(n):
        for j in range(n):
            if matrix["status"][i][j] == "found":
                k = matrix["cf_transitions"][i][j]
                ax.text(j, i, "?" if k is None else str(k), ha="center", va="center", fontsize=font,
                        color="white", fontweight="bold")
            elif matrix["status"][i][j] == "same":
                ax.text(j, i, "–", ha="center", va="center", fontsize=font, color="0.6")
    labels = edge_labels(n)
    tick_font = max(5, min(10, int(160 / n)))
    ax.set_xticks(range(n), labels, fontsize=tick_font)
    ax.set_yticks(range(n), labels, fontsize=tick_font)
    ax.set_xticks(np.arange(-0.5, n, 1), minor=True)
    ax.set_yticks(np.arange(-0.5, n, 1), minor=True)
    ax.grid(which="minor", color="0.35", lw=0.6)
    ax.tick_params(which="minor", length=0)
    ax.set_xlabel("goal edge (on the palm at the end)")
    ax.set_ylabel("start edge (on the palm at the start)")
    ax.xaxis.set_label_position("top")
    ax.xaxis.tick_top()
    pairs = n * (n - 1)
    c = matrix["counts"]
    ax.set_title(f"{matrix['scene']}: {c['found']} of {pairs} edge pairs found "
                 f"(number = CF transitions of the plan)", fontsize=10, pad=28)
    handles = [Patch(facecolor=CATEGORY_COLORS[k], edgecolor="0.35", label=f"{CATEGORY_LABELS[name]} ({c[name]})")
               for k, name in enumerate(CATEGORIES)]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, frameon=False)
    fig.tight_layout()
    if outline is not None and len(outline) == n:
        box = ax.get_position()
        inset = fig.add_axes([box.x1 + 0.02, box.y0, min(0.3, 1 - box.x1 - 0.03), box.height * 0.5])
        draw_object_edges(inset, outline)
    return fig


def plot_atlas(matrix, out_dir, formats, outline=None):
    return save(atlas_figure(matrix, outline), out_dir, "atlas", formats)


def run_atlas(args):
    directory = pathlib.Path(args.input)
    if not directory.is_dir():
        raise PlotError(f"{directory}: not a directory (give the DIR that `regrasp atlas` wrote atlas.json into)")
    path = directory / "atlas.json"
    doc = load_json(path, "an atlas")
    matrix = atlas_matrix(doc, str(path))
    formats = parse_formats(args.format)
    make_out_dir(args.out)
    paths = plot_atlas(matrix, args.out, formats, atlas_outline(directory, doc))
    c = matrix["counts"]
    print(f"{PROG} atlas: {matrix['scene']}, {matrix['edges']} edges: {c['found']} found, {c['exhausted']} exhausted, "
          f"{c['budget']} budget, {c['other']} other; wrote {', '.join(str(p) for p in paths)}")
    return 0


# ---------------------------------------------------------------------------------------------
# scaling


def _number(entry, key, where):
    v = entry.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
        raise PlotError(f"{where}: {key}: expected a finite non-negative number, got {json.dumps(v)}")
    return float(v)


def scaling_methods(doc):
    """The planner methods (SCALING_METHODS names) with BM_PlanRandomObject runs in a Google
    Benchmark JSON document, in SCALING_METHODS order."""
    seen = set()
    for entry in doc.get("benchmarks", []) if isinstance(doc, dict) else []:
        m = SCALING_PATTERN.match(str(entry.get("run_name", entry.get("name", "")))) if isinstance(entry, dict) else None
        if m and int(m.group(2) or 0) < len(SCALING_METHODS):
            seen.add(SCALING_METHODS[int(m.group(2) or 0)])
    return [name for name in SCALING_METHODS if name in seen]


def scaling_series(doc, source="scaling.json", method="thesis"):
    """The BM_PlanRandomObject/<sides>[/<method>] runs of one planner method (a SCALING_METHODS
    name; runs without the method argument are the thesis method's) of a Google Benchmark JSON
    document, sorted by vertex count, repeated runs averaged: {"sides": [...], "plan_s": [...]
    (wall seconds per scene), "cpu_s": [...] (CPU seconds per scene: cpu_time over scenes),
    "nodes": [...], "nodes_max": [...], "steps": [...], "found": [...], "exhausted": [...],
    "budget": [...] (fractions), "scenes": [...], "runs": [...]}, one value per vertex count.
    plan_s is the benchmark's plan_s counter, or its real_time (converted from time_unit) divided
    by the scenes counter where plan_s is absent. Raises PlotError naming the first problem."""
    if not isinstance(doc, dict) or not isinstance(doc.get("benchmarks"), list):
        raise PlotError(f"{source}: not a Google Benchmark JSON file (no 'benchmarks' list)")
    by_sides = {}
    for index, entry in enumerate(doc["benchmarks"]):
        where = f"{source}: benchmarks[{index}]"
        if not isinstance(entry, dict):
            raise PlotError(f"{where}: expected an object")
        name = str(entry.get("run_name", entry.get("name", "")))
        m = SCALING_PATTERN.match(name)
        if not m or entry.get("run_type", "iteration") != "iteration":
            continue
        index_of_method = int(m.group(2) or 0)
        if index_of_method >= len(SCALING_METHODS) or SCALING_METHODS[index_of_method] != method:
            continue
        if entry.get("error_occurred"):
            raise PlotError(f"{where} ({name}): the run failed: {one_line(entry.get('error_message', ''))}")
        sides = int(m.group(1))
        scenes = _number(entry, "scenes", where)
        if scenes < 1:
            raise PlotError(f"{where}: scenes: expected at least 1, got {json.dumps(entry.get('scenes'))}")
        unit = entry.get("time_unit")
        if unit not in TIME_UNITS_S:
            raise PlotError(f"{where}: time_unit: expected one of {', '.join(TIME_UNITS_S)}, got {json.dumps(unit)}")
        if "plan_s" in entry:
            plan_s = _number(entry, "plan_s", where)
        else:
            plan_s = _number(entry, "real_time", where) * TIME_UNITS_S[unit] / scenes
        cpu_s = _number(entry, "cpu_time", where) * TIME_UNITS_S[unit] / scenes
        row = {"plan_s": plan_s, "cpu_s": cpu_s, "scenes": scenes}
        for key in ("nodes", "nodes_max", "steps", "found", "exhausted", "budget"):
            row[key] = _number(entry, key, where)
        for key in ("found", "exhausted", "budget"):
            if row[key] > 1.0:
                raise PlotError(f"{where}: {key}: a fraction must be <= 1, got {row[key]}")
        by_sides.setdefault(sides, []).append(row)
    if not by_sides:
        raise PlotError(f"{source}: no {SCALING_BENCHMARK}/<sides> runs of the {method} method "
                        f"(run regrasp-bench --benchmark_filter={SCALING_BENCHMARK}, or `make scaling`)")
    keys = ("plan_s", "cpu_s", "nodes", "steps", "found", "exhausted", "budget", "scenes")
    series = {"sides": sorted(by_sides)}
    for key in keys:
        series[key] = [sum(r[key] for r in by_sides[s]) / len(by_sides[s]) for s in series["sides"]]
    series["nodes_max"] = [max(r["nodes_max"] for r in by_sides[s]) for s in series["sides"]]
    series["runs"] = [len(by_sides[s]) for s in series["sides"]]
    return series


def plot_scaling(by_method, out_dir, formats, title=""):
    """by_method: {method name: scaling_series(...)}, drawn in SCALING_METHODS order."""
    methods = [m for m in SCALING_METHODS if m in by_method]
    styles = {"thesis": ("o-", "s--"), "contact": ("^-", "v--")}
    colors = {"thesis": ("#2471a3", "#5dade2", "#27ae60", "#1e8449"),
              "contact": ("#922b21", "#e6b0aa", "#7d3c98", "#c39bd3")}
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    all_sides = sorted({s for m in methods for s in by_method[m]["sides"]})
    for m in methods:
        series = by_method[m]
        x = np.array(series["sides"], dtype=float)
        solid, dashed = styles[m]
        c = colors[m]
        axes[0].plot(x, series["plan_s"], solid, color=c[0], label=f"{m}: wall clock")
        axes[0].plot(x, series["cpu_s"], dashed, color=c[1], ms=4, label=f"{m}: CPU")
        axes[1].plot(x, series["nodes"], solid, color=c[2], label=f"{m}: mean")
        axes[1].plot(x, series["nodes_max"], dashed, color=c[3], ms=4, label=f"{m}: largest")
    ax = axes[0]
    ax.set_yscale("log")
    ax.set_ylabel("planning time per scene [s]")
    ax.legend(fontsize=8)
    ax.set_title("time (mean over the corpus)", fontsize=10)
    ax = axes[1]
    ax.set_yscale("log")
    ax.set_ylabel("CF-tree nodes per scene (both trees)")
    ax.set_title("nodes", fontsize=10)
    ax.legend(fontsize=8)
    ax = axes[2]
    width = 0.8 / max(1, len(methods))
    for k, m in enumerate(methods):
        series = by_method[m]
        x = np.array(series["sides"], dtype=float) + (k - (len(methods) - 1) / 2) * width
        bottom = np.zeros(len(x))
        for key, color in (("found", CATEGORY_COLORS[0]), ("exhausted", CATEGORY_COLORS[1]),
                           ("budget", CATEGORY_COLORS[2])):
            values = np.array(series[key])
            ax.bar(x, values, width=width, bottom=bottom, color=color, edgecolor="0.4", lw=0.5,
                   hatch=None if k == 0 else "//", label=key if k == 0 else None)
            bottom += values
    ax.set_ylim(0, 1.15)  # room for the legend above the bars
    ax.set_yticks([0, 0.2, 0.4, 0.6, 0.8, 1.0])
    ax.set_ylabel("fraction of the corpus")
    ax.set_title("outcome" + (" (left: " + ", right (hatched): ".join(methods) + ")" if len(methods) > 1 else ""),
                 fontsize=10)
    ax.legend(fontsize=8, loc="upper center", ncol=3, frameon=False)
    for ax in axes:
        ax.set_xlabel("object vertices")
        ax.set_xticks(all_sides)
        ax.grid(alpha=0.3, which="both")
    scenes = sorted({int(s) for m in methods for s in by_method[m]["scenes"]})
    fig.suptitle(f"Planning random objects against vertex count ({'/'.join(map(str, scenes))} scenes per count)"
                 + (f" — {title}" if title else ""), fontsize=11)
    fig.tight_layout()
    return save(fig, out_dir, "scaling", formats)


def run_scaling(args):
    doc = load_json(args.input, "a Google Benchmark JSON file")
    methods = scaling_methods(doc) or ["thesis"]
    by_method = {m: scaling_series(doc, str(args.input), m) for m in methods}
    formats = parse_formats(args.format)
    make_out_dir(args.out)
    context = doc.get("context", {}) if isinstance(doc.get("context"), dict) else {}
    title = context.get("host_name", "")
    paths = plot_scaling(by_method, args.out, formats, title)
    lines = []
    for m in methods:
        series = by_method[m]
        lines.append(f"{PROG} scaling: {len(series['sides'])} vertex counts ({m} method)")
        for k, s in enumerate(series["sides"]):
            lines.append(f"  {s:3d} vertices: {series['plan_s'][k]:.3f} s ({series['cpu_s'][k]:.3f} s CPU), "
                         f"{series['nodes'][k]:.0f} nodes "
                         f"(largest {series['nodes_max'][k]:.0f}), found {series['found'][k]:.2f}")
    lines.append(f"  wrote {', '.join(str(p) for p in paths)}")
    print("\n".join(lines))
    return 0



# ---------------------------------------------------------------------------------------------
# batch

BATCH_STATUSES = ("found", "exhausted", "budget", "invalid", "crashed", "timeout")
BATCH_COLORS = {"found": "#27ae60", "exhausted": "#7f8c8d", "budget": "#f5b041", "invalid": "#cb4335",
                "crashed": "#6c3483", "timeout": "#2e86c1"}
SUMMARY_COLUMNS = ("index", "scene", "file", "status", "wall_time_s")


def read_summary(path):
    """The rows of a batch summary CSV (a list of dicts, by column name); PlotError for a missing
    or unreadable file, a header without the columns the figure needs, or an unknown status."""
    path = pathlib.Path(path)
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            header = reader.fieldnames or []
            rows = list(reader)
    except FileNotFoundError:
        raise PlotError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise PlotError(f"cannot read {path}: {one_line(getattr(e, 'strerror', None) or e)}") from None
    missing = [c for c in SUMMARY_COLUMNS if c not in header]
    if missing:
        raise PlotError(f"{path}: not a batch summary (no column {', '.join(missing)})")
    for k, row in enumerate(rows):
        if row["status"] not in BATCH_STATUSES:
            raise PlotError(f"{path}: row {k + 1}: status: expected one of {', '.join(BATCH_STATUSES)}, "
                            f"got {json.dumps(row['status'])}")
    return rows


def scene_vertex_count(file, bases):
    """The object's vertex count of the scene file `file` (object.regular.sides or the length of
    object.polygon), tried as given and relative to each of bases; None when none can be read."""
    p = pathlib.Path(file)
    for candidate in [p] + ([pathlib.Path(b) / p for b in bases] if not p.is_absolute() else []):
        try:
            doc = yaml.safe_load(candidate.read_text())
            obj = doc["object"]
            n = int(obj["regular"]["sides"]) if "regular" in obj else len(obj["polygon"])
            if n >= 3:
                return n
        except (OSError, UnicodeDecodeError, yaml.YAMLError, KeyError, TypeError, ValueError):
            continue
    return None


def batch_series(rows, vertex_counts):
    """The numbers of the batch figure: rows (read_summary) and their vertex counts (same order,
    None where unknown) -> {"sides": the vertex counts present, sorted, "counts": {status: [objects
    of that status per vertex count]}, "points": {status: [(sides, wall_time_s)]} (rows with a
    time), "unknown": rows without a vertex count, "total": {status: rows}}."""
    sides = sorted({n for n in vertex_counts if n is not None})
    counts = {st: [0] * len(sides) for st in BATCH_STATUSES}
    points = {st: [] for st in BATCH_STATUSES}
    total = {st: 0 for st in BATCH_STATUSES}
    unknown = 0
    for row, n in zip(rows, vertex_counts):
        st = row["status"]
        total[st] += 1
        if n is None:
            unknown += 1
            continue
        counts[st][sides.index(n)] += 1
        try:
            t = float(row["wall_time_s"])
        except ValueError:
            continue
        if math.isfinite(t) and t >= 0:
            points[st].append((n, t))
    return {"sides": sides, "counts": counts, "points": points, "unknown": unknown, "total": total}


def batch_figure(series, title):
    fig, (ax, bars) = plt.subplots(1, 2, figsize=(13, 4.6))
    present = [st for st in BATCH_STATUSES if series["total"][st]]
    for k, st in enumerate(present):
        pts = series["points"][st]
        if not pts:
            continue
        x = np.array([p[0] for p in pts], dtype=float) + (k - (len(present) - 1) / 2) * 0.08
        y = np.maximum(np.array([p[1] for p in pts], dtype=float), 1e-6)
        ax.scatter(x, y, s=18, color=BATCH_COLORS[st], label=f"{st} ({series['total'][st]})", alpha=0.85,
                   edgecolor="none")
    ax.set_yscale("log")
    ax.set_xlabel("object vertices")
    ax.set_ylabel("planning time wall_time_s [s] (log)")
    ax.set_title("each object: status and planning time", fontsize=10)
    ax.legend(fontsize=8, title="status (objects)", title_fontsize=8)
    ax.grid(alpha=0.3, which="both")
    x = np.arange(len(series["sides"]))
    bottom = np.zeros(len(x))
    for st in [st for st in present if sum(series["counts"][st])]:
        values = np.array(series["counts"][st], dtype=float)
        bars.bar(x, values, bottom=bottom, color=BATCH_COLORS[st], edgecolor="0.4", lw=0.5, label=st)
        bottom += values
    bars.set_xticks(x, [str(s) for s in series["sides"]])
    bars.set_xlabel("object vertices")
    bars.set_ylabel("objects")
    bars.yaxis.get_major_locator().set_params(integer=True)
    bars.set_title("status per vertex count", fontsize=10)
    bars.legend(fontsize=8)
    bars.grid(alpha=0.3, axis="y")
    ax.set_xticks(series["sides"])
    note = (f"; vertex count unknown for {series['unknown']} (scene file not found, not drawn)"
            if series["unknown"] else "")
    fig.suptitle(f"{title}: {sum(series['total'].values())} scenes" + note, fontsize=11)
    fig.tight_layout()
    return fig


def run_batch(args):
    path = pathlib.Path(args.input)
    if path.is_dir():
        path = path / "summary.csv"
    rows = read_summary(path)
    if not rows:
        raise PlotError(f"{path}: no rows")
    bases = [path.parent, path.parent.parent]
    counts = [scene_vertex_count(row["file"], bases) for row in rows]
    series = batch_series(rows, counts)
    formats = parse_formats(args.format)
    make_out_dir(args.out)
    paths = save(batch_figure(series, f"batch {path}"), args.out, "batch", formats)
    parts = ", ".join(f"{series['total'][st]} {st}" for st in BATCH_STATUSES if series["total"][st])
    print(f"{PROG} batch: {len(rows)} scenes ({parts}), vertex counts "
          f"{', '.join(map(str, series['sides'])) or 'none'}"
          + (f", {series['unknown']} unknown" if series["unknown"] else "")
          + f"; wrote {', '.join(str(p) for p in paths)}")
    return 0


# ---------------------------------------------------------------------------------------------


def build_parser(family):
    if family == "atlas":
        return family_parser(family, __doc__, "input", "DIR",
                             "directory holding atlas.json (written by regrasp atlas)", epilog=True)
    if family == "batch":
        return family_parser(family, __doc__, "input", "DIR_OR_SUMMARY.csv",
                             "a batch's output directory (its summary.csv) or a summary CSV", epilog=True)
    return family_parser(family, __doc__, "input", "BENCH.json",
                         "Google Benchmark JSON (regrasp-bench --benchmark_out)", epilog=True)


def main(argv=None):
    """argv starts with the family name: ["atlas", DIR, "--out", OUT], ["scaling", FILE, ...] or
    ["batch", DIR_OR_SUMMARY, ...]."""
    return family_main(argv, {"atlas": run_atlas, "scaling": run_scaling, "batch": run_batch}, build_parser)


if __name__ == "__main__":
    sys.exit(main())
