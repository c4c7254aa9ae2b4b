#!/usr/bin/env python3
"""regrasp-plot evolve | study: figures of the reaching experiment (docs/reach.md).

Usage:
  regrasp-plot evolve DIR --out OUT [--format png,svg]
  regrasp-plot study DIR --out OUT [--format png,svg]

evolve: reads a `regrasp evolve` DIR (fitness.csv, best_eval.csv, and run.json for the title when
present) and draws, into OUT:
  fitness   best, mean and worst fitness of the population per epoch against tournaments (the
            paper's Figs. 3, 6 and 8)
  reach     per target of best_eval.csv (the best agent on the first validation targets): the
            distance from each hand to the target, and under it the controller's inputs and its
            neurons' outputs against time (Figs. 4 and 7)
  torque    shoulder against elbow torque of every step, per arm (Fig. 5); the least-squares ratio
            shoulder / elbow through the origin is written on it (a forced synergy shows as the
            line shoulder = K x elbow)
  paths     each hand's path in the torso frame T with the targets and the shoulders

study: reads a `regrasp evolve-study` DIR (study.csv, study_summary.csv, study_tests.csv) and
draws OUT/study: the final fitness on fresh targets (retest_fitness) of every run as points per
experiment, with the mean and the 95 % confidence interval of study_summary.csv, and the
Mann-Whitney p-values of study_tests.csv written on brackets between the compared experiments.

The numbers behind the figures come from fitness_series(), eval_series(), torque_ratio() and
study_series(), which tests/tools/plot_reach_test.py checks against the CSV input. A plain-text
summary goes to stdout. Bad input gives one line "regrasp-plot: error: ..." on stderr and exit
status 1.
"""
import csv
import math
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from plotting.cli import family_main, family_parser  # noqa: E402
from plotting.errors import PlotError, one_line  # noqa: E402
from plotting.figures import make_out_dir, parse_formats, plt, save  # noqa: E402
from plotting.logs import load_json  # noqa: E402
import numpy as np  # noqa: E402

FITNESS_COLUMNS = ("epoch", "tournaments", "evaluations", "best", "mean", "worst")
EVAL_FIXED = ("target", "step", "t_s", "target_x_m", "target_y_m")
STUDY_COLUMNS = ("run", "variant", "method", "seed", "validation_fitness", "retest_fitness")
SUMMARY_COLUMNS = ("run", "measure", "n", "mean", "ci95_lo", "ci95_hi", "median")
TESTS_COLUMNS = ("a", "b", "measure", "p_two_sided")
ARM_COLORS = ("#2471a3", "#cb4335")
LINE_COLORS = ("#1b4f72", "#27ae60", "#cb4335")


# ---------------------------------------------------------------------------------------------
# Reading


def read_csv(path, required, what):
    """The rows of a CSV file as dicts of strings; PlotError for a missing file, no header, a
    missing column or a short row."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise PlotError(f"{path}: no such file ({what})")
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None:
                raise PlotError(f"{path}: empty file ({what})")
            missing = [c for c in required if c not in header]
            if missing:
                raise PlotError(f"{path}: not a {what}: missing column {missing[0]!r}")
            rows = []
            for line_no, cells in enumerate(reader, start=2):
                if not cells:
                    continue
                if len(cells) != len(header):
                    raise PlotError(f"{path}:{line_no}: {len(cells)} cells, the header has {len(header)}")
                rows.append(dict(zip(header, cells)))
            return header, rows
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise PlotError(f"cannot read {path}: {one_line(getattr(e, 'strerror', None) or e)}") from None


def _number(row, key, path, line_no, integer=False):
    text = row[key]
    try:
        v = int(text) if integer else float(text)
    except ValueError:
        raise PlotError(f"{path}:{line_no}: {key}: not a number: {text!r}") from None
    if not integer and not math.isfinite(v):
        raise PlotError(f"{path}:{line_no}: {key}: not finite: {text!r}")
    return v


def fitness_series(path):
    """fitness.csv -> {"epoch", "tournaments", "evaluations", "best", "mean", "worst"}: numpy
    arrays, one value per epoch in file order. At least one epoch."""
    _, rows = read_csv(path, FITNESS_COLUMNS, "fitness.csv of regrasp evolve")
    if not rows:
        raise PlotError(f"{path}: no epochs")
    out = {k: [] for k in FITNESS_COLUMNS}
    for i, row in enumerate(rows, start=2):
        for k in FITNESS_COLUMNS:
            out[k].append(_number(row, k, path, i, integer=k in ("epoch", "tournaments", "evaluations")))
    return {k: np.array(v) for k, v in out.items()}


def eval_layout(header, path):
    """(arms, neurons, inputs) from best_eval.csv's header columns."""
    arms = 0
    while f"hand{arms}_x_m" in header:
        arms += 1
    if arms == 0:
        raise PlotError(f"{path}: not a best_eval.csv: no hand0_x_m column")
    neurons = 0
    while f"output0_{neurons}" in header:
        neurons += 1
    inputs = 0
    while f"input0_{inputs}" in header:
        inputs += 1
    for k in range(arms):
        for c in (f"hand{k}_y_m", f"distance{k}_m", f"shoulder{k}_rad", f"elbow{k}_rad",
                  f"shoulder_torque{k}_nm", f"elbow_torque{k}_nm",
                  *[f"input{k}_{i}" for i in range(inputs)], *[f"output{k}_{i}" for i in range(neurons)]):
            if c not in header:
                raise PlotError(f"{path}: not a best_eval.csv: missing column {c!r}")
    return arms, neurons, inputs


def eval_series(path):
    """best_eval.csv -> (arms, neurons, targets): targets is a list, in order of first
    appearance, of dicts with numpy arrays over that target's steps:
      "target" index, "step", "t_s", "p_T" (2,), "hand" (arms, steps, 2), "distance" (arms, steps),
      "joint" (arms, steps, 2) shoulder/elbow rad, "torque" (arms, steps, 2) shoulder/elbow N m,
      "inputs" (arms, steps, inputs), "outputs" (arms, steps, neurons)."""
    header, rows = read_csv(path, EVAL_FIXED, "best_eval.csv of regrasp evolve")
    arms, neurons, inputs = eval_layout(header, path)
    if not rows:
        raise PlotError(f"{path}: no steps")
    by_target = {}
    for i, row in enumerate(rows, start=2):
        t = _number(row, "target", path, i, integer=True)
        by_target.setdefault(t, []).append((i, row))
    targets = []
    for t, items in by_target.items():
        def col(name, items=items):
            return np.array([_number(r, name, path, i) for i, r in items])
        d = {"target": t, "step": col("step").astype(int), "t_s": col("t_s")}
        tx, ty = col("target_x_m"), col("target_y_m")
        if np.any(tx != tx[0]) or np.any(ty != ty[0]):
            raise PlotError(f"{path}: target {t} moves between its steps")
        d["p_T"] = np.array([tx[0], ty[0]])
        d["hand"] = np.stack([np.stack([col(f"hand{k}_x_m"), col(f"hand{k}_y_m")], axis=1) for k in range(arms)])
        d["distance"] = np.stack([col(f"distance{k}_m") for k in range(arms)])
        d["joint"] = np.stack([np.stack([col(f"shoulder{k}_rad"), col(f"elbow{k}_rad")], axis=1)
                               for k in range(arms)])
        d["torque"] = np.stack([np.stack([col(f"shoulder_torque{k}_nm"), col(f"elbow_torque{k}_nm")], axis=1)
                                for k in range(arms)])
        d["inputs"] = np.stack([np.stack([col(f"input{k}_{i}") for i in range(inputs)], axis=1)
                                for k in range(arms)])
        d["outputs"] = np.stack([np.stack([col(f"output{k}_{i}") for i in range(neurons)], axis=1)
                                 for k in range(arms)])
        targets.append(d)
    return arms, neurons, targets


def torque_ratio(shoulder, elbow):
    """Least-squares slope K of shoulder = K x elbow through the origin, sum(s e) / sum(e^2);
    None when every elbow torque is 0."""
    shoulder, elbow = np.asarray(shoulder, dtype=float), np.asarray(elbow, dtype=float)
    den = float(np.sum(elbow * elbow))
    return None if den == 0.0 else float(np.sum(shoulder * elbow)) / den


def read_run(dir_path):
    """run.json as a dict, or {} when absent or unreadable (it only gives the title)."""
    try:
        doc = load_json(pathlib.Path(dir_path) / "run.json", "run.json of regrasp evolve")
    except PlotError:
        return {}
    return doc if isinstance(doc, dict) else {}


def study_series(dir_path):
    """A study DIR -> {"groups": [{"run", "variant", "method", "seeds", "values" (retest_fitness
    per run, in study.csv order), "n", "mean", "lo", "hi", "median"}], "tests": [{"a", "b", "p"}]}.
    mean/lo/hi/median are study_summary.csv's retest_fitness row (lo/hi None when empty); tests
    come from study_tests.csv (absent file: no tests)."""
    d = pathlib.Path(dir_path)
    if not d.is_dir():
        raise PlotError(f"{d}: not a directory (give the --out DIR of regrasp evolve-study)")
    _, rows = read_csv(d / "study.csv", STUDY_COLUMNS, "study.csv of regrasp evolve-study")
    if not rows:
        raise PlotError(f"{d / 'study.csv'}: no runs")
    groups, order = {}, []
    for i, row in enumerate(rows, start=2):
        name = row["run"]
        if name not in groups:
            groups[name] = {"run": name, "variant": row["variant"], "method": row["method"], "seeds": [],
                            "values": []}
            order.append(name)
        groups[name]["seeds"].append(_number(row, "seed", d / "study.csv", i, integer=True))
        groups[name]["values"].append(_number(row, "retest_fitness", d / "study.csv", i))
    _, summary = read_csv(d / "study_summary.csv", SUMMARY_COLUMNS, "study_summary.csv of regrasp evolve-study")
    for i, row in enumerate(summary, start=2):
        if row["measure"] != "retest_fitness" or row["run"] not in groups:
            continue
        g = groups[row["run"]]
        g["n"] = _number(row, "n", d / "study_summary.csv", i, integer=True)
        g["mean"] = _number(row, "mean", d / "study_summary.csv", i)
        g["median"] = _number(row, "median", d / "study_summary.csv", i)
        g["lo"] = _number(row, "ci95_lo", d / "study_summary.csv", i) if row["ci95_lo"] else None
        g["hi"] = _number(row, "ci95_hi", d / "study_summary.csv", i) if row["ci95_hi"] else None
    for name in order:
        if "mean" not in groups[name]:
            raise PlotError(f"{d / 'study_summary.csv'}: no retest_fitness row for {name!r}")
        if groups[name]["n"] != len(groups[name]["values"]):
            raise PlotError(f"{d / 'study_summary.csv'}: {name!r} has n {groups[name]['n']}, "
                            f"study.csv has {len(groups[name]['values'])} runs (rerun evolve-study)")
    tests = []
    if (d / "study_tests.csv").exists():
        _, trows = read_csv(d / "study_tests.csv", TESTS_COLUMNS, "study_tests.csv of regrasp evolve-study")
        for i, row in enumerate(trows, start=2):
            if row["a"] in groups and row["b"] in groups:
                tests.append({"a": row["a"], "b": row["b"], "measure": row["measure"],
                              "p": _number(row, "p_two_sided", d / "study_tests.csv", i)})
    return {"groups": [groups[n] for n in order], "tests": tests}


# ---------------------------------------------------------------------------------------------
# Drawing


def _title(run, fallback):
    if not run:
        return fallback
    return (f"{run.get('experiment', '?')} ({run.get('variant', '?')}, {run.get('method', '?')}), "
            f"seed {run.get('seed', '?')}")


def plot_fitness(series, title, out_dir, formats):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    x = series["tournaments"]
    ax.fill_between(x, series["worst"], series["best"], color="#d6eaf8", label="worst .. best")
    for key, color, style in (("best", "#1b4f72", "-"), ("mean", "#27ae60", "-"), ("worst", "#cb4335", "--")):
        ax.plot(x, series[key], style, color=color, lw=1.4, label=key)
    ax.set_xlabel("tournaments")
    ax.set_ylabel("fitness (mean - 0.2 std over targets)")
    ax.set_title(f"Fitness during evolution: {title}", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    return save(fig, out_dir, "fitness", formats)


def plot_reach(arms, neurons, targets, title, out_dir, formats):
    cols = len(targets)
    fig, axes = plt.subplots(3, cols, figsize=(3.6 * cols + 1, 8), sharex="col", squeeze=False)
    input_names = ("target - hand x", "target - hand y", "target angle")
    for c, tg in enumerate(targets):
        t = tg["t_s"]
        ax = axes[0][c]
        for k in range(arms):
            ax.plot(t, tg["distance"][k], color=ARM_COLORS[k % 2], lw=1.3, label=f"hand {k}")
        ax.set_ylim(bottom=0)
        ax.set_title(f"target {tg['target']} at ({tg['p_T'][0]:.2f}, {tg['p_T'][1]:.2f}) m", fontsize=9)
        if c == 0:
            ax.set_ylabel("distance to target (m)")
            ax.legend(fontsize=7)
        ax = axes[1][c]
        for k in range(arms):
            for i in range(tg["inputs"].shape[2]):
                ax.plot(t, tg["inputs"][k][:, i], color=LINE_COLORS[i % 3], lw=1,
                        ls="-" if k == 0 else "--", label=f"{input_names[i] if i < 3 else i} (arm {k})")
        if c == 0:
            ax.set_ylabel("controller inputs (m, rad)")
            ax.legend(fontsize=6)
        ax = axes[2][c]
        cmap = plt.get_cmap("viridis")
        for k in range(arms):
            for i in range(neurons):
                ax.plot(t, tg["outputs"][k][:, i], color=cmap(i / max(1, neurons - 1)), lw=0.8,
                        ls="-" if k == 0 else "--")
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("time (s)")
        if c == 0:
            ax.set_ylabel("neuron outputs")
    fig.suptitle(f"The best agent reaching: {title}", fontsize=10)
    fig.tight_layout()
    return save(fig, out_dir, "reach", formats)


def plot_torque(arms, targets, title, out_dir, formats):
    fig, axes = plt.subplots(1, arms, figsize=(5 * arms, 4.6), squeeze=False)
    ratios = []
    for k in range(arms):
        ax = axes[0][k]
        s = np.concatenate([tg["torque"][k][:, 0] for tg in targets])
        e = np.concatenate([tg["torque"][k][:, 1] for tg in targets])
        ax.plot(e, s, ".", ms=1.5, color=ARM_COLORS[k % 2], alpha=0.5)
        ratio = torque_ratio(s, e)
        ratios.append(ratio)
        if ratio is not None:
            lim = float(np.max(np.abs(e))) if len(e) else 1.0
            ax.plot([-lim, lim], [-ratio * lim, ratio * lim], "-", color="0.3", lw=0.8)
            ax.text(0.03, 0.95, f"shoulder / elbow (least squares) = {ratio:.3f}", transform=ax.transAxes,
                    fontsize=8, va="top")
        ax.axhline(0, color="0.7", lw=0.5)
        ax.axvline(0, color="0.7", lw=0.5)
        ax.set_xlabel(f"elbow torque, arm {k} (N m)")
        ax.set_ylabel(f"shoulder torque, arm {k} (N m)")
        ax.grid(alpha=0.3)
    fig.suptitle(f"Shoulder against elbow torque: {title}", fontsize=10)
    fig.tight_layout()
    return save(fig, out_dir, "torque", formats), ratios


def plot_paths(arms, targets, run_title, out_dir, formats, shoulder_x_m=None):
    fig, ax = plt.subplots(figsize=(6.5, 5))
    cmap = plt.get_cmap("tab10")
    for j, tg in enumerate(targets):
        color = cmap(j % 10)
        for k in range(arms):
            h = tg["hand"][k]
            ax.plot(h[:, 0], h[:, 1], color=color, lw=1, ls="-" if k == 0 else "--")
        ax.plot(*tg["p_T"], "*", color=color, ms=11, mec="k", mew=0.5, label=f"target {tg['target']}")
    if shoulder_x_m is not None:
        ax.plot([shoulder_x_m, -shoulder_x_m][:max(1, arms)], [0, 0][:max(1, arms)], "ks", ms=5, label="shoulders")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, torso frame T)")
    ax.set_ylabel("y (m, to the front)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    ax.set_title(f"Hand paths: {run_title}", fontsize=10)
    return save(fig, out_dir, "paths", formats)


def plot_study(series, out_dir, formats, title=""):
    groups, tests = series["groups"], series["tests"]
    fig, ax = plt.subplots(figsize=(max(5, 1.6 * len(groups) + 2), 5))
    rng = np.random.default_rng(0)  # fixed jitter: the same input gives the same figure
    top = -math.inf
    for i, g in enumerate(groups):
        v = np.array(g["values"])
        ax.plot(i + rng.uniform(-0.15, 0.15, len(v)), v, "o", ms=4, color="#5d6d7e", alpha=0.7)
        ax.plot([i - 0.25, i + 0.25], [g["mean"]] * 2, "-", color="#c0392b", lw=2)
        if g["lo"] is not None:
            ax.errorbar(i + 0.3, g["mean"], yerr=[[g["mean"] - g["lo"]], [g["hi"] - g["mean"]]], fmt="none",
                        ecolor="#c0392b", capsize=4, lw=1.5)
        top = max(top, float(v.max()), g["hi"] if g["hi"] is not None else -math.inf)
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels([f"{g['run']}\n(n {g['n']})" for g in groups], fontsize=8)
    span = max(1e-6, top - min(min(g["values"]) for g in groups))
    index = {g["run"]: i for i, g in enumerate(groups)}
    for k, t in enumerate(tests):
        a, b = index[t["a"]], index[t["b"]]
        y = top + span * (0.08 + 0.1 * k)
        ax.plot([a, a, b, b], [y - span * 0.02, y, y, y - span * 0.02], "-", color="0.2", lw=0.8)
        ax.text((a + b) / 2, y + span * 0.01, f"Mann-Whitney p = {t['p']:.3g}", ha="center", va="bottom",
                fontsize=8)
    ax.set_ylabel("final fitness on fresh targets")
    ax.set_title(title or "Final fitness per experiment: runs, mean and 95 % CI", fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    return save(fig, out_dir, "study", formats)


# ---------------------------------------------------------------------------------------------
# Commands


def run_evolve(args):
    d = pathlib.Path(args.dir)
    if not d.is_dir():
        raise PlotError(f"{d}: not a directory (give the --out DIR of regrasp evolve)")
    formats = parse_formats(args.format)
    fitness = fitness_series(d / "fitness.csv")
    arms, neurons, targets = eval_series(d / "best_eval.csv")
    run = read_run(d)
    title = _title(run, d.name)
    shoulder_x = None
    try:
        import yaml
        exp = yaml.safe_load((d / "experiment.yaml").read_text())
        shoulder_x = float(exp.get("body", {}).get("shoulder_x_m", 0.1))
    except Exception:  # the experiment copy only places the shoulders on the paths figure
        shoulder_x = None
    make_out_dir(args.out)
    paths = plot_fitness(fitness, title, args.out, formats)
    paths += plot_reach(arms, neurons, targets, title, args.out, formats)
    torque_paths, ratios = plot_torque(arms, targets, title, args.out, formats)
    paths += torque_paths
    paths += plot_paths(arms, targets, title, args.out, formats, shoulder_x)
    final = {k: fitness[k][-1] for k in ("best", "mean", "worst")}
    print(f"{title}: {len(fitness['epoch'])} epochs, {int(fitness['tournaments'][-1])} tournaments; final "
          f"best {final['best']:.4f} mean {final['mean']:.4f} worst {final['worst']:.4f}")
    for tg in targets:
        closest = ", ".join(f"{float(np.min(tg['distance'][k])):.3f}" for k in range(arms))
        print(f"  target {tg['target']}: {len(tg['step'])} steps, closest approach {closest} m")
    print("  shoulder/elbow torque ratio: " + ", ".join("-" if r is None else f"{r:.3f}" for r in ratios))
    print(f"wrote {len(paths)} files into {args.out}")
    return 0


def run_study(args):
    formats = parse_formats(args.format)
    series = study_series(args.dir)
    make_out_dir(args.out)
    paths = plot_study(series, args.out, formats)
    for g in series["groups"]:
        ci = f" [{g['lo']:.4f}, {g['hi']:.4f}]" if g["lo"] is not None else ""
        print(f"{g['run']}: n {g['n']}, mean {g['mean']:.4f}{ci}, median {g['median']:.4f}")
    for t in series["tests"]:
        print(f"{t['a']} vs {t['b']}: Mann-Whitney p = {t['p']:.4g}")
    print(f"wrote {len(paths)} files into {args.out}")
    return 0


def build_parser(family):
    what = "a regrasp evolve output directory" if family == "evolve" else "a regrasp evolve-study output directory"
    return family_parser(family, __doc__, "dir", "DIR", what)


def main(argv=None):
    """argv starts with the family name: ["evolve", DIR, "--out", OUT] or ["study", DIR, ...]."""
    return family_main(argv, {"evolve": run_evolve, "study": run_study}, build_parser)


if __name__ == "__main__":
    sys.exit(main())
