#!/usr/bin/env python3
"""The command line's conveniences, end to end (docs/formats.md §3, §6):

* planner options on `plan` (`--max-nodes`, `--spokes`, `--step-deg`, `--min-step-deg`,
  `--joint-speed`, `--time-limit`): each replaces its scene key for the run and is recorded in
  plan.json's stats.overrides (in the keys' order); with none, plan.json has no overrides key;
  `--time-limit none` plans without a wall-clock budget and writes the same plan.json (apart from
  wall_time_s) as a run without it; a bad value is exit 1, one line naming the option and the
  value, with the scene key's own wording;
* `batch` and `atlas` with planner options: every row planned with them (each scene folder's
  plan.json records them), and a rerun with other options on the same DIR refused (exit 1);
* a usage error names the command's help: "(run 'regrasp plan --help' for usage)", one line;
* the state is said once: a budget plan's text report and a batch's progress lines never hold
  "budget: budget:";
* trajectory.csv has the joint columns whatever the status (an unfound plan: the header
  t,q0_rad,q1_rad,x,y,theta_rad);
* `step --joints-deg 105,63` is `--joints-deg 105 63`;
* `--version` on regrasp, regrasp-logger and regrasp-plot: the project version of CMakeLists.txt;
* `regrasp completion bash`: valid bash (`bash -n`), listing every visible command; sourced in
  bash, its function completes a command ("pl" -> plan) and an option ("plan --max" ->
  --max-nodes).

Usage: cli_flags_test.py BIN_DIR PROJECT_ROOT  (BIN_DIR holds regrasp, regrasp-logger, regrasp-plot)
"""
import json
import pathlib
import re
import subprocess
import sys
import tempfile

from tool_test_support import check, check_error, finish, run_program

ERROR_LINE = re.compile(r"regrasp: error: [^\n]*\n\Z")


def plan_json_without_time(path):
    data = json.loads(pathlib.Path(path).read_text())
    data["stats"]["wall_time_s"] = 0
    return data


def main():
    bin_dir = pathlib.Path(sys.argv[1])
    root = pathlib.Path(sys.argv[2])
    regrasp = bin_dir / "regrasp"
    triangle = root / "scenes" / "triangle.yaml"
    slide = root / "scenes" / "heptagon-slide.yaml"
    hept = root / "scenes" / "heptagon.yaml"

    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = pathlib.Path(tmp_name)

        # Planner options replace the scene's settings and are recorded.
        r = run_program(regrasp, "plan", slide, "--out", tmp / "budget", "--max-nodes", "2", "--spokes", "8",
                        "--step-deg", "1.5", "--joint-speed", "20")
        check(r.returncode == 3, f"plan --max-nodes 2: exit {r.returncode} ({r.stderr.strip()!r})")
        plan = json.loads((tmp / "budget" / "plan.json").read_text())
        check(plan["status"] == "budget" and "max_nodes 2" in plan["message"], f"--max-nodes 2: {plan['message']!r}")
        check(list(plan["stats"]) == ["nodes_start_tree", "nodes_goal_tree", "cf_transitions", "steps", "wall_time_s",
                                      "joint_path_rad", "method", "overrides"], f"stats keys: {list(plan['stats'])}")
        check(plan["stats"]["overrides"] == {"spokes": 8, "step_deg": 1.5, "max_nodes": 2, "joint_speed_deg_s": 20},
              f"recorded overrides: {plan['stats'].get('overrides')}")
        check(list(plan["stats"]["overrides"]) == ["spokes", "step_deg", "max_nodes", "joint_speed_deg_s"],
              "overrides in the order of the scene keys")
        # The state said once in the text report.
        check("budget: budget" not in r.stdout and "scene heptagon-slide: budget: max_nodes 2" in r.stdout,
              f"plan text report: {r.stdout!r}")
        # An unfound plan's trajectory.csv has the joint columns too.
        header = (tmp / "budget" / "trajectory.csv").read_text()
        check(header == "t,q0_rad,q1_rad,x,y,theta_rad\n", f"unfound trajectory.csv: {header!r}")
        # The replay reads a plan with overrides back.
        r = run_program(regrasp, "replay", slide, tmp / "budget" / "plan.json")
        check(r.returncode == 0 and "nothing to replay" in r.stdout, f"replay of a budget plan: {r.returncode} {r.stdout!r}")

        # Without options: no overrides key. --time-limit none: the same plan.json and trajectory.
        r = run_program(regrasp, "plan", slide, "--out", tmp / "plain")
        check(r.returncode == 0, f"plan: exit {r.returncode}")
        r = run_program(regrasp, "plan", slide, "--out", tmp / "untimed", "--time-limit", "none")
        check(r.returncode == 0, f"plan --time-limit none: exit {r.returncode} ({r.stderr.strip()!r})")
        plain = plan_json_without_time(tmp / "plain" / "plan.json")
        check("overrides" not in plain["stats"], "no options: no overrides key")
        check(plan_json_without_time(tmp / "untimed" / "plan.json") == plain, "--time-limit none changes plan.json")
        check((tmp / "untimed" / "trajectory.csv").read_bytes() == (tmp / "plain" / "trajectory.csv").read_bytes(),
              "--time-limit none changes trajectory.csv")
        r = run_program(regrasp, "plan", slide, "--out", tmp / "timed", "--time-limit", "120")
        check(r.returncode == 0 and plan_json_without_time(tmp / "timed" / "plan.json") == plain,
              "--time-limit 120 changes plan.json")

        # Bad values: one line naming the option and the value, the scene key's wording.
        bad = [
            (["--max-nodes", "0"], r"--max-nodes: must be an integer in \[1, 10000000\], got 0"),
            (["--spokes", "361"], r"--spokes: must be an integer in \[1, 360\], got 361"),
            (["--spokes", "1.5"], r"--spokes: must be an integer, got 1\.5"),
            (["--step-deg", "0"], r"--step-deg: must be > 0, got 0"),
            (["--step-deg", "50"], r"--step-deg: must be <= 45, got 50"),
            (["--min-step-deg", "3", "--step-deg", "2"],
             r"--min-step-deg: reversed range: min_step_deg 3 must be <= step_deg 2"),
            (["--min-step-deg", "2"], r"--min-step-deg: reversed range: min_step_deg 2 must be <= step_deg the scene's 1\.5"),
            (["--time-limit", "never"], r"--time-limit: expected a number, got 'never'"),
            (["--time-limit", "0"], r"--time-limit: must be > 0, got 0"),
            (["--joint-speed", "1e7"], r"--joint-speed: absurdly large number \(\|value\| must be <= 1e6\), got 1e7"),
            (["--method", "rrt"], r"--method rrt: unknown method"),
        ]
        for args, pattern in bad:
            r = run_program(regrasp, "plan", triangle, "--out", tmp / "bad", *args)
            check_error(r, ERROR_LINE, pattern, f"plan {' '.join(args)}")
        check(not (tmp / "bad").exists(), "a bad option leaves no --out behind")

        # Usage errors point to the command's help, in one line.
        for args, command in ((["plan", triangle, "--out", tmp / "x", "--bogus"], "plan"),
                              (["plan", triangle], "plan"),
                              (["batch", triangle, "--out", tmp / "x", "--jobs", "two"], "batch"),
                              (["step", triangle], "step"),
                              (["completion"], "completion")):
            r = run_program(regrasp, *args)
            check_error(r, ERROR_LINE, re.escape(f"(run 'regrasp {command} --help' for usage)"),
                        f"regrasp {' '.join(map(str, args))}")
        r = run_program(regrasp)
        check_error(r, ERROR_LINE, re.escape("(run 'regrasp --help' for usage)"), "regrasp without a command")

        # step --joints-deg A,B is A B.
        a = run_program(regrasp, "step", hept, "--joints-deg", "105", "63", "--json")
        b = run_program(regrasp, "step", hept, "--joints-deg", "105,63", "--json")
        check(a.returncode == b.returncode and a.stdout == b.stdout and a.stdout,
              f"--joints-deg 105,63: exit {b.returncode}, {b.stderr.strip()!r}")
        r = run_program(regrasp, "step", hept, "--joints-deg", "105,63,1")
        check_error(r, ERROR_LINE, r"--joints-deg: expected 2 angles", "--joints-deg 105,63,1")

        # batch and atlas take the planner options, pass them to every worker and record them.
        corpus = tmp / "corpus"
        corpus.mkdir()
        for name in ("triangle.yaml", "heptagon-slide.yaml"):
            (corpus / name).write_text((root / "scenes" / name).read_text())
        r = run_program(regrasp, "batch", corpus, "--out", tmp / "b", "--jobs", "2", "--max-nodes", "3",
                        "--time-limit", "none")
        check(r.returncode == 0, f"batch with options: exit {r.returncode} ({r.stderr.strip()!r})")
        check("budget: budget" not in r.stderr and "exhausted: exhausted" not in r.stderr,
              f"batch progress repeats a state: {r.stderr!r}")
        check("every scene planned with max_nodes 3" in r.stderr and
              "every scene planned without a wall-clock budget" in r.stderr, f"batch preamble: {r.stderr!r}")
        for name in ("triangle-0-to-1", "heptagon-slide"):
            p = json.loads((tmp / "b" / name / "plan.json").read_text())
            check(p["stats"].get("overrides") == {"max_nodes": 3}, f"batch {name}: overrides {p['stats'].get('overrides')}")
            check(p["stats"]["nodes_start_tree"] <= 3, f"batch {name}: {p['stats']['nodes_start_tree']} nodes")
        with open(tmp / "b" / "summary.csv") as f:
            rows = f.read()
        check(",budget," in rows, f"batch summary: {rows!r}")
        # The same options resume (every row skipped); other ones are refused; --force replans.
        r = run_program(regrasp, "batch", corpus, "--out", tmp / "b", "--max-nodes", "3")
        check(r.returncode == 0 and "0 planned now, 2 skipped" in r.stdout, f"batch resume: {r.returncode} {r.stdout!r}")
        r = run_program(regrasp, "batch", corpus, "--out", tmp / "b")
        check_error(r, ERROR_LINE, r"planned with planner options max_nodes 3, this run plans with none",
                    "batch rerun without the options")
        r = run_program(regrasp, "batch", corpus, "--out", tmp / "b", "--max-nodes", "4")
        check_error(r, ERROR_LINE, r"max_nodes 3, this run plans with max_nodes 4", "batch rerun with other options")
        r = run_program(regrasp, "batch", corpus, "--out", tmp / "b", "--force")
        check(r.returncode == 0, f"batch --force: exit {r.returncode}")
        check("overrides" not in json.loads((tmp / "b" / "triangle-0-to-1" / "plan.json").read_text())["stats"],
              "batch --force without options: overrides remain")
        r = run_program(regrasp, "batch", corpus, "--out", tmp / "bad-batch", "--spokes", "0")
        check_error(r, ERROR_LINE, r"--spokes: must be an integer in \[1, 360\], got 0", "batch --spokes 0")
        r = run_program(regrasp, "atlas", triangle, "--out", tmp / "atlas", "--max-nodes", "2", "--time-limit", "none",
                        "--jobs", "2")
        check(r.returncode == 0, f"atlas with options: exit {r.returncode} ({r.stderr.strip()!r})")
        cells = sorted((tmp / "atlas" / "runs").glob("*/plan.json"))
        check(len(cells) == 6, f"atlas cells: {len(cells)}")
        for cell in cells:
            check(json.loads(cell.read_text())["stats"].get("overrides") == {"max_nodes": 2}, f"atlas cell {cell}")

        # --version on every tool.
        version = re.search(r"^project\(regrasp VERSION ([0-9.]+)", (root / "CMakeLists.txt").read_text(), re.M).group(1)
        for tool in ("regrasp", "regrasp-logger", "regrasp-plot"):
            r = run_program(bin_dir / tool, "--version")
            check(r.returncode == 0 and re.fullmatch(rf"{tool} {re.escape(version)}(\+\S+)?\n", r.stdout),
                  f"{tool} --version: exit {r.returncode}, {r.stdout!r} {r.stderr!r}")

        # Shell completion, made from the command line itself.
        r = run_program(regrasp, "completion", "bash")
        check(r.returncode == 0, f"completion bash: exit {r.returncode} ({r.stderr.strip()!r})")
        script = tmp / "regrasp.bash"
        script.write_text(r.stdout)
        syntax = subprocess.run(["bash", "-n", str(script)], capture_output=True, text=True)
        check(syntax.returncode == 0, f"bash -n: {syntax.stderr!r}")
        help_text = run_program(regrasp, "--help").stdout
        for command in ("inspect", "step", "plan", "replay", "serve", "request", "batch", "batch-merge", "atlas",
                        "compare", "gen-scenes", "evolve", "eval-agent", "evolve-study", "completion"):
            check(re.search(rf"\b{re.escape(command)}\b", help_text) is not None, f"--help lacks {command}")
            check(f" {command}) " in r.stdout, f"completion lacks the command {command}")
        check("batch-worker" not in r.stdout, "completion lists the hidden batch-worker")

        def complete(*words):
            line = " ".join(["regrasp", *words])
            probe = (f"source {script}\n"
                     f"COMP_WORDS=(regrasp {' '.join(words)}); COMP_CWORD={len(words)}; COMP_LINE='{line}'; "
                     f"COMP_POINT={len(line)}\n_regrasp\nprintf '%s\\n' \"${{COMPREPLY[@]}}\"\n")
            p = subprocess.run(["bash", "--norc", "--noprofile"], input=probe, capture_output=True, text=True)
            return p.stdout.split()

        check(complete("pl") == ["plan"], f"complete 'pl': {complete('pl')}")
        check(complete("plan", "--max") == ["--max-nodes"], f"complete 'plan --max': {complete('plan', '--max')}")
        check("--time-limit" in complete("batch", "x", "--ti"), f"complete 'batch x --ti': {complete('batch', 'x', '--ti')}")
        check(complete("step", "--joints") == ["--joints-deg"], f"complete 'step --joints': {complete('step', '--joints')}")
        check("--version" in complete("--ver"), f"complete '--ver': {complete('--ver')}")

    return finish("cli flags")


if __name__ == "__main__":
    sys.exit(main())
