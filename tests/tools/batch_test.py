#!/usr/bin/env python3
"""End-to-end checks of `regrasp batch`, `regrasp batch-merge` and `regrasp atlas`:

* a batch over copies of shipped scenes with an invalid scene and a scene whose worker crashes
  (REGRASP_BATCH_WORKER names a script that kills itself on it) in the middle: every row is
  present, in discovery order, with the right status (the heptagon's 1 -> 2 roll `exhausted`,
  as plan_test.py asserts; heptagon-slide, the corpus's one `found` scene); the planned rows
  agree with the plan.json in each scene's folder; the found row's status, cf_transitions,
  node counts and steps are what `regrasp plan --json` on the same file reports; hashes are the
  files' SHA-256 (hashlib);
* --jobs 1 and --jobs 2 give the same rows apart from wall_time_s;
* a rerun skips every planned scene (their plan.json are not rewritten) and retries the
  crashed one; an edited scene is planned again and its row carries the new hash;
* two shards writing into one directory plus batch-merge give the unsharded summary;
* every row records its planner method (the scene's, or --method's, which reaches the worker:
  its plan.json says it); a rerun with the same --method skips, one with another method is
  refused (exit 1, naming the folder) and leaves everything as it was; --force replans with it;
* --timeout kills a hanging worker (row `timeout`); SIGTERM stops a batch, keeps its finished
  rows and leaves no worker and no partial folder behind; a terminal gets a progress line;
* workers that break the protocol (app/batch_worker.h: garbage on stdout, exit 1 without a
  record, a record for another scene) are `crashed` rows and the batch goes on; a planned
  scene's folder holds the plan.json and trajectory.csv `regrasp plan` writes for its file;
* bad usage and bad input exit 1 with one line on stderr;
* an atlas of the triangle: 9 cells in row-major order, the diagonal `same`, each cell equal to
  planning its written scene file directly, and a rerun that plans nothing.

Usage: batch_test.py REGRASP_BINARY PROJECT_ROOT
"""
import csv
import hashlib
import io
import json
import os
import pathlib
import pty
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import yaml

COLUMNS = ("index,scene,file,scene_sha256,status,message,cf_transitions,nodes_start_tree,"
           "nodes_goal_tree,steps,wall_time_s,method,engine_version").split(",")

WORKER = """#!/bin/sh
# A batch worker for tests, started as `worker.sh batch-worker SCENE PARTIAL [--method M]`:
# crashes on scenes whose file name holds "crash", hangs on those holding "sleep" (after writing
# its pid to $MARKER), prints garbage and exits 0 on "garbage", exits 1 saying nothing on stdout
# on "mute", reports the shipped triangle (another scene) on "other", runs regrasp otherwise.
case "$2" in
  *crash*) echo "worker: crashing on purpose" >&2; kill -SEGV $$ ;;
  *sleep*) echo $$ > "$MARKER.tmp" && mv "$MARKER.tmp" "$MARKER"; exec sleep 600 ;;
  *garbage*) echo "not a record"; exit 0 ;;
  *mute*) echo "worker: no record" >&2; exit 1 ;;
  *other*) exec "{regrasp}" batch-worker "{triangle}" "$3" ;;
esac
exec "{regrasp}" "$@"
"""


def run(binary, *args, env=None, cwd=None, timeout=300):
    return subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True, env=env, cwd=cwd,
                          timeout=timeout)


def read_summary(path):
    text = pathlib.Path(path).read_text()
    rows = list(csv.DictReader(io.StringIO(text)))
    header = text.splitlines()[0].split(",")
    return header, rows


def without_times(rows):
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def scene_with(root, source, **changes):
    scene = yaml.safe_load((root / "scenes" / source).read_text())
    scene.update(changes)
    return yaml.safe_dump(scene, sort_keys=False)


def wait_for(predicate, what, timeout_s=60):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.02)
    raise AssertionError(f"timed out waiting for {what}")


def check_one_error_line(r, pattern, label, failures):
    lines = r.stderr.strip().splitlines()
    if r.returncode != 1 or len(lines) != 1 or not lines[0].startswith("regrasp: error: ") or pattern not in lines[0]:
        failures.append(f"{label}: expected exit 1 and one line with '{pattern}', got exit {r.returncode}: "
                        f"{r.stderr.strip()!r}")


def main():
    binary, root = pathlib.Path(sys.argv[1]).resolve(), pathlib.Path(sys.argv[2]).resolve()
    failures = []
    version = run(binary, "--version").stdout.strip().split()[-1]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        worker = tmp / "worker.sh"
        worker.write_text(WORKER.replace("{regrasp}", str(binary)).replace(
            "{triangle}", str(root / "scenes" / "triangle.yaml")))
        worker.chmod(0o755)
        env = dict(os.environ, REGRASP_BATCH_WORKER=str(worker), MARKER=str(tmp / "marker"))
        plain_env = {k: v for k, v in os.environ.items() if k != "REGRASP_BATCH_WORKER"}

        # The corpus, in discovery order; the invalid scene and the crashing one in the middle, and
        # an experiment file that is not a scene at all.
        corpus = tmp / "corpus"
        (corpus / "sub").mkdir(parents=True)
        (corpus / "a-triangle.yaml").write_text((root / "scenes" / "triangle.yaml").read_text())
        (corpus / "b-square.yaml").write_text((root / "scenes" / "square.yaml").read_text())
        (corpus / "c-broken.yaml").write_text(scene_with(root, "square.yaml", name="broken", gravity=[0, "down"]))
        (corpus / "d-crash.yaml").write_text(scene_with(root, "triangle.yaml", name="crash-me"))
        (corpus / "e-heptagon.yaml").write_text((root / "scenes" / "heptagon.yaml").read_text())
        (corpus / "f-heptagon-slide.yaml").write_text((root / "scenes" / "heptagon-slide.yaml").read_text())
        (corpus / "sub" / "two-link.yaml").write_text((root / "scenes" / "two-link.yaml").read_text())
        (corpus / "notes.yaml").write_text("format: regrasp.experiment/1\nname: notes\n")
        expected = [  # (file, scene, status)
            ("corpus/a-triangle.yaml", "triangle-0-to-1", "exhausted"),
            ("corpus/b-square.yaml", "square-0-to-1", "exhausted"),
            ("corpus/c-broken.yaml", "c-broken", "invalid"),  # named by its file stem
            ("corpus/d-crash.yaml", "crash-me", "crashed"),
            ("corpus/e-heptagon.yaml", "heptagon-1-to-2", "exhausted"),
            ("corpus/f-heptagon-slide.yaml", "heptagon-slide", "found"),
            ("corpus/sub/two-link.yaml", "two-link-square-0-to-1", "budget"),  # its max_nodes
        ]

        # --- one batch, two jobs -------------------------------------------------------------
        r = run(binary, "batch", "corpus", "--out", "out2", "--jobs", "2", "--time-limit", "none", env=env, cwd=tmp)
        if r.returncode != 0:
            failures.append(f"batch --jobs 2: exit {r.returncode}: {r.stderr}")
        header, rows2 = read_summary(tmp / "out2" / "summary.csv")
        if header != COLUMNS:
            failures.append(f"summary.csv header {header}")
        got = [(row["file"], row["scene"], row["status"]) for row in rows2]
        if got != expected:
            failures.append(f"rows {got}, expected {expected}")
        for k, row in enumerate(rows2):
            if row["index"] != str(k):
                failures.append(f"row {k}: index {row['index']}")
            digest = hashlib.sha256((tmp / row["file"]).read_bytes()).hexdigest()
            if row["scene_sha256"] != digest:
                failures.append(f"{row['scene']}: scene_sha256 {row['scene_sha256']}, hashlib says {digest}")
            if row["engine_version"] != version:
                failures.append(f"{row['scene']}: engine_version {row['engine_version']}, --version says {version}")
            # The scenes name no method (the default, contact) but the heptagon (thesis); a file
            # that does not load has none.
            want_method = ("" if row["status"] == "invalid" else
                           "thesis" if row["scene"] == "heptagon-1-to-2" else "contact")
            if row["method"] != want_method:
                failures.append(f"{row['scene']}: method {row['method']!r}, expected {want_method!r}")
            folder = tmp / "out2" / row["scene"]
            if row["status"] in ("found", "exhausted", "budget"):
                plan = json.loads((folder / "plan.json").read_text())
                for key in ("nodes_start_tree", "nodes_goal_tree", "steps"):
                    if row[key] != str(plan["stats"][key]):
                        failures.append(f"{row['scene']}: {key} {row[key]}, plan.json says {plan['stats'][key]}")
                if plan["status"] != row["status"]:
                    failures.append(f"{row['scene']}: status {row['status']}, plan.json says {plan['status']}")
                want_cf = str(plan["stats"]["cf_transitions"]) if row["status"] == "found" else ""
                if row["cf_transitions"] != want_cf:
                    failures.append(f"{row['scene']}: cf_transitions '{row['cf_transitions']}', want '{want_cf}'")
                for name in ("trajectory.csv", "plan.lcmlog", "batch-row.json"):
                    if not (folder / name).is_file():
                        failures.append(f"{row['scene']}: no {name}")
            elif folder.exists():
                failures.append(f"{row['scene']} ({row['status']}): has a folder")
        by_scene = {row["scene"]: row for row in rows2}
        if "signal 11" not in by_scene.get("crash-me", {}).get("message", ""):
            failures.append(f"crashed row message: {by_scene.get('crash-me')}")
        if "gravity" not in by_scene.get("c-broken", {}).get("message", ""):
            failures.append(f"invalid row message: {by_scene.get('c-broken')}")
        # The found row against planning the same file directly (outside the batch).
        direct = run(binary, "plan", corpus / "f-heptagon-slide.yaml", "--out", tmp / "direct-slide", "--json", "--time-limit", "none",
                     env=plain_env)
        summary = json.loads(direct.stdout) if direct.returncode in (0, 3) else {}
        if direct.returncode != 0 or summary.get("status") != "found":
            failures.append(f"regrasp plan heptagon-slide: exit {direct.returncode}, {summary.get('status')}: "
                            f"{direct.stderr.strip()}")
        else:
            want = {"status": "found", "cf_transitions": str(summary["stats"]["cf_transitions"]),
                    **{key: str(summary["stats"][key]) for key in ("nodes_start_tree", "nodes_goal_tree", "steps")}}
            have = {key: by_scene.get("heptagon-slide", {}).get(key) for key in want}
            if have != want:
                failures.append(f"heptagon-slide row: {have}, planning its file directly gives {want}")
        leftovers = sorted(p.name for p in (tmp / "out2").iterdir() if p.name.endswith(".partial") or p.name.startswith("."))
        if leftovers:
            failures.append(f"out2 holds {leftovers}")
        for line in ("found            1", "exhausted        3", "budget           1", "invalid          1", "crashed          1", "total            7"):
            if line not in r.stdout:
                failures.append(f"final table lacks '{line}': {r.stdout}")
        if "left out 1 file(s) of another regrasp format" not in r.stderr:
            failures.append(f"the experiment file was not reported as left out: {r.stderr}")

        # --- --jobs 1: the same rows ---------------------------------------------------------
        r = run(binary, "batch", "corpus", "--out", "out1", "--jobs", "1", "--time-limit", "none", env=env, cwd=tmp)
        _, rows1 = read_summary(tmp / "out1" / "summary.csv")
        if r.returncode != 0 or without_times(rows1) != without_times(rows2):
            failures.append("--jobs 1 and --jobs 2 give different rows")

        # --- rerun: planned scenes skipped, the crashed one tried again ------------------------
        mtimes = {p: p.stat().st_mtime_ns for p in (tmp / "out2").glob("*/plan.json")}
        r = run(binary, "batch", "corpus", "--out", "out2", "--jobs", "2", "--time-limit", "none", env=env, cwd=tmp)
        _, rerun = read_summary(tmp / "out2" / "summary.csv")
        if r.returncode != 0 or "0 planned now" in r.stdout or "1 planned now, 5 skipped" not in r.stdout:
            failures.append(f"rerun: expected 1 planned (the crashed scene), 5 skipped: {r.stdout}")
        if {p: p.stat().st_mtime_ns for p in mtimes} != mtimes:
            failures.append("rerun rewrote a plan.json")
        skipped = [row for row in rerun if row["status"] not in ("crashed",)]
        if skipped != [row for row in rows2 if row["status"] not in ("crashed",)]:
            failures.append("rerun: skipped rows are not carried over unchanged")

        # --- an edited scene is planned again ------------------------------------------------
        tri = corpus / "a-triangle.yaml"
        tri.write_text(tri.read_text().replace("An equilateral triangle", "An edited triangle"))
        before = (tmp / "out2" / "triangle-0-to-1" / "plan.json").stat().st_mtime_ns
        r = run(binary, "batch", "corpus", "--out", "out2", "--jobs", "2", "--time-limit", "none", env=env, cwd=tmp)
        _, edited = read_summary(tmp / "out2" / "summary.csv")
        if "triangle-0-to-1: scene file changed since it was planned: planning it again" not in r.stderr:
            failures.append(f"edited scene: no re-plan line: {r.stderr}")
        if "2 planned now, 4 skipped" not in r.stdout:
            failures.append(f"edited scene: expected 2 planned (edited + crashed), 4 skipped: {r.stdout}")
        if (tmp / "out2" / "triangle-0-to-1" / "plan.json").stat().st_mtime_ns == before:
            failures.append("edited scene: its plan.json was not rewritten")
        if edited[0]["scene_sha256"] != hashlib.sha256(tri.read_bytes()).hexdigest():
            failures.append("edited scene: the row has the old hash")
        recorded = json.loads((tmp / "out2" / "triangle-0-to-1" / "batch-row.json").read_text())
        if recorded["scene_sha256"] != edited[0]["scene_sha256"]:
            failures.append("edited scene: batch-row.json has the old hash")

        # --- --method: recorded per row; another method in the same DIR is refused ---------------
        pair = ("corpus/a-triangle.yaml", "corpus/f-heptagon-slide.yaml")
        r = run(binary, "batch", *pair, "--out", "out-m", "--method", "thesis", "--time-limit", "none", env=env, cwd=tmp)
        _, mrows = read_summary(tmp / "out-m" / "summary.csv")
        if r.returncode != 0 or [row["method"] for row in mrows] != ["thesis", "thesis"]:
            failures.append(f"--method thesis: exit {r.returncode}, methods {[row['method'] for row in mrows]}")
        if "every scene planned with method thesis (--method)" not in r.stderr:
            failures.append(f"--method thesis: not announced: {r.stderr}")
        for row in mrows:
            plan = json.loads((tmp / "out-m" / row["scene"] / "plan.json").read_text())
            recorded = json.loads((tmp / "out-m" / row["scene"] / "batch-row.json").read_text())
            if plan["stats"]["method"] != "thesis" or recorded["method"] != "thesis":
                failures.append(f"--method thesis: {row['scene']}'s plan.json says {plan['stats']['method']}, "
                                f"batch-row.json {recorded['method']}")
        r = run(binary, "batch", *pair, "--out", "out-m", "--method", "thesis", "--time-limit", "none", env=env, cwd=tmp)
        if r.returncode != 0 or "0 planned now, 2 skipped" not in r.stdout:
            failures.append(f"--method thesis again: expected everything skipped: {r.stdout}")
        before = (tmp / "out-m" / "summary.csv").read_text()
        for args in (("--method", "contact"), ()):
            what = f"batch {' '.join(args) or 'without --method'} into a thesis DIR"
            check_one_error_line(run(binary, "batch", *pair, "--out", "out-m", *args, env=env, cwd=tmp),
                                 "planned with method thesis, this run plans with contact (and 1 more); "
                                 "plan another method (or other planner settings) into another --out", what, failures)
            if (tmp / "out-m" / "summary.csv").read_text() != before:
                failures.append(f"{what}: the refused batch rewrote summary.csv")
        r = run(binary, "batch", *pair, "--out", "out-m", "--method", "contact", "--force", "--time-limit", "none", env=env, cwd=tmp)
        _, frows = read_summary(tmp / "out-m" / "summary.csv")
        if r.returncode != 0 or [row["method"] for row in frows] != ["contact", "contact"]:
            failures.append(f"--method contact --force: exit {r.returncode}, methods {[row['method'] for row in frows]}")
        for row in frows:
            plan = json.loads((tmp / "out-m" / row["scene"] / "plan.json").read_text())
            if plan["stats"]["method"] != "contact":
                failures.append(f"--force: {row['scene']}'s plan.json says {plan['stats']['method']}")

        # --- two shards into one directory + batch-merge == the unsharded run --------------------
        for i in (0, 1):
            r = run(binary, "batch", "corpus", "--out", "shared", "--shard", f"{i}/2", "--jobs", "2", "--time-limit", "none", env=env, cwd=tmp)
            if r.returncode != 0:
                failures.append(f"shard {i}/2: exit {r.returncode}: {r.stderr}")
        names = sorted(p.name for p in (tmp / "shared").glob("summary*.csv"))
        if names != ["summary-0-of-2.csv", "summary-1-of-2.csv"]:
            failures.append(f"shard summaries: {names}")
        _, shard0 = read_summary(tmp / "shared" / "summary-0-of-2.csv")
        if [row["index"] for row in shard0] != ["0", "2", "4", "6"]:
            failures.append(f"shard 0/2 indices {[row['index'] for row in shard0]}")
        r = run(binary, "batch-merge", "shared", "--out", "merged", cwd=tmp)
        _, merged = read_summary(tmp / "merged" / "summary.csv")
        # The corpus mixes methods (the heptagon names thesis): the merge says so, once.
        mixed = ("regrasp batch-merge: warning: the rows were planned with different methods: contact (5 rows, "
                 "first in shared/summary-0-of-2.csv), thesis (1 rows, first in shared/summary-0-of-2.csv) "
                 "(see the method column)")
        if r.returncode != 0 or r.stderr.strip() != mixed or without_times(merged) != without_times(edited):
            failures.append(f"merge of two shards differs from the unsharded run: {r.stderr}")
        r = run(binary, "batch-merge", "shared/summary-0-of-2.csv", "--out", "half", cwd=tmp)
        if r.returncode != 0 or "warning: no summary for shard(s) 1 of 2" not in r.stderr:
            failures.append(f"merge of one shard: expected a warning: {r.returncode} {r.stderr}")
        check_one_error_line(run(binary, "batch-merge", "shared", "shared", "--out", "m3", cwd=tmp),
                             "appears twice", "merge of a shard twice", failures)
        check_one_error_line(run(binary, "batch-merge", "corpus", "--out", "m4", cwd=tmp),
                             "no summary.csv or summary-I-of-N.csv", "merge of a directory without summary", failures)

        # --- timeout, interruption -----------------------------------------------------------
        slow = tmp / "slow"
        slow.mkdir()
        (slow / "a.yaml").write_text((root / "scenes" / "triangle.yaml").read_text())
        (slow / "b-sleep.yaml").write_text(scene_with(root, "square.yaml", name="sleep-me"))
        r = run(binary, "batch", "slow", "--out", "out-t", "--jobs", "2", "--timeout", "0.5", env=env, cwd=tmp)
        _, trows = read_summary(tmp / "out-t" / "summary.csv")
        statuses = [(row["scene"], row["status"], row["message"]) for row in trows]
        if r.returncode != 0 or statuses != [("triangle-0-to-1", "exhausted", statuses[0][2]),
                                             ("sleep-me", "timeout", "stopped after --timeout 0.5 s")]:
            failures.append(f"timeout: {r.returncode} {statuses}")
        elif not float(trows[1]["wall_time_s"]) >= 0.5:
            failures.append(f"timeout row wall_time_s {trows[1]['wall_time_s']} < the 0.5 s timeout")
        if (tmp / "out-t" / "sleep-me").exists() or (tmp / "out-t" / "sleep-me.partial").exists():
            failures.append("timeout: a folder for the killed scene")
        (tmp / "marker").unlink(missing_ok=True)

        proc = subprocess.Popen([str(binary), "batch", "slow", "--out", "out-i", "--jobs", "1"], cwd=tmp, env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        wait_for(lambda: (tmp / "marker").exists(), "the hanging worker")
        sleeper = int((tmp / "marker").read_text())
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=60)
        _, irows = read_summary(tmp / "out-i" / "summary.csv")
        if proc.returncode != 3 or "interrupted" not in err:
            failures.append(f"SIGTERM: exit {proc.returncode}, stderr {err!r}")
        if [row["scene"] for row in irows] != ["triangle-0-to-1"]:
            failures.append(f"SIGTERM: kept rows {[row['scene'] for row in irows]}")
        try:
            os.kill(sleeper, 0)
            failures.append("SIGTERM: the worker still runs")
        except ProcessLookupError:
            pass
        if (tmp / "out-i" / "sleep-me.partial").exists() or (tmp / "out-i" / "sleep-me").exists():
            failures.append("SIGTERM: a folder for the stopped scene")

        # --- workers that break the protocol: crashed rows, the batch goes on -------------------
        liars = tmp / "liars"
        liars.mkdir()
        for name in ("a-garbage", "b-mute", "c-other"):
            (liars / f"{name}.yaml").write_text(scene_with(root, "square.yaml", name=name))
        (liars / "d-square.yaml").write_text((root / "scenes" / "square.yaml").read_text())
        r = run(binary, "batch", "liars", "--out", "out-l", "--jobs", "2", "--time-limit", "none", env=env, cwd=tmp)
        _, lrows = read_summary(tmp / "out-l" / "summary.csv")
        want = [("a-garbage", "crashed", "worker exit status 0 but its stdout is not a result record "
                                         "(worker result: not a JSON object)"),
                ("b-mute", "crashed", "worker exit status 1 but its stdout is not a result record "
                                      "(worker result: not a JSON object): worker: no record"),
                ("c-other", "crashed", "worker exit status 3 but its result is for scene 'triangle-0-to-1'"),
                ("square-0-to-1", "exhausted", None)]
        got = [(row["scene"], row["status"], row["message"] if want[k][2] else None) for k, row in enumerate(lrows)]
        if r.returncode != 0 or got != want:
            failures.append(f"protocol breakers: exit {r.returncode}, rows {got}")
        if sorted(p.name for p in (tmp / "out-l").iterdir()) != ["square-0-to-1", "summary.csv"]:
            failures.append(f"protocol breakers left {sorted(p.name for p in (tmp / 'out-l').iterdir())}")
        # The worker's folder holds what `regrasp plan` writes for the same file.
        direct = run(binary, "plan", liars / "d-square.yaml", "--out", tmp / "direct-square", "--time-limit", "none", env=plain_env)
        for name in ("plan.json", "trajectory.csv"):
            ours = (tmp / "out-l" / "square-0-to-1" / name).read_text()
            theirs = (tmp / "direct-square" / name).read_text()
            if name == "plan.json":  # the same bytes but for the planner's own wall time
                ours, theirs = (re.sub(r'"wall_time_s": [^,\n}]*', '"wall_time_s": 0', t) for t in (ours, theirs))
            if direct.returncode != 3 or ours != theirs:
                failures.append(f"the batch's {name} differs from regrasp plan's")
        if "batch-worker" in run(binary, "--help").stdout:
            failures.append("regrasp --help lists the hidden batch-worker command")

        # --- progress on a terminal ----------------------------------------------------------
        master, slave = pty.openpty()
        p = subprocess.run([str(binary), "batch", "corpus/b-square.yaml", "--out", "out-tty"], cwd=tmp, env=plain_env,
                           stdout=subprocess.PIPE, stderr=slave, timeout=60)
        os.close(slave)
        tty_text = b""
        try:
            while True:
                chunk = os.read(master, 65536)
                if not chunk:
                    break
                tty_text += chunk
        except OSError:
            pass
        os.close(master)
        if p.returncode != 0 or b"\r\x1b[K[1/1] 100% exhausted 1" not in tty_text:
            failures.append(f"terminal progress line missing: {tty_text!r}")

        # --- bad usage ------------------------------------------------------------------------
        (tmp / "a-file").write_text("mine\n")
        (tmp / "empty").mkdir()
        (tmp / "foreign" / "square-0-to-1").mkdir(parents=True)
        (tmp / "foreign" / "square-0-to-1" / "mine.txt").write_text("mine\n")
        bad = [
            (("batch", "corpus"), "--out is required"),
            (("batch", "corpus", "--out", "x", "--shard", "2/2"), "--shard 2/2: I must be in 0..N-1"),
            (("batch", "corpus", "--out", "x", "--shard", "1"), "--shard 1: expected I/N"),
            (("batch", "corpus", "--out", "x", "--jobs", "0"), "--jobs: must be 1..1024"),
            (("batch", "corpus", "--out", "x", "--timeout", "-1"), "--timeout: must be a number of seconds > 0"),
            (("batch", "corpus", "--out", "x", "--method", "rrt"), "--method rrt: unknown method (expected thesis or contact)"),
            (("batch", "corpus", "--out", "a-file"), "--out a-file: exists and is not a directory"),
            (("batch", "nowhere", "--out", "x"), "nowhere: no such file or directory"),
            (("batch", "empty", "--out", "x"), "no scene files found"),
            (("batch", "corpus/b-square.yaml", "--out", "foreign"), "was not written by regrasp batch"),
            (("batch-merge", "nowhere", "--out", "x"), "nowhere: no such file or directory"),
            (("atlas", "corpus/c-broken.yaml", "--out", "x"), "gravity"),
        ]
        for args, pattern in bad:
            check_one_error_line(run(binary, *args, env=plain_env, cwd=tmp), pattern, " ".join(args), failures)
        check_one_error_line(run(binary, "batch", "corpus", "--out", "x",
                                 env=dict(plain_env, REGRASP_BATCH_WORKER="/nonexistent/worker"), cwd=tmp),
                             "batch worker /nonexistent/worker: not an executable file", "a missing worker", failures)
        if (tmp / "a-file").read_text() != "mine\n" or not (tmp / "foreign" / "square-0-to-1" / "mine.txt").exists():
            failures.append("a refused batch touched the user's files")
        if (tmp / "x").exists():
            failures.append("a refused batch created its --out")

        # --- atlas of the triangle -----------------------------------------------------------
        r = run(binary, "atlas", root / "scenes" / "triangle.yaml", "--out", "atlas", "--jobs", "2", "--time-limit", "none", env=plain_env, cwd=tmp)
        if r.returncode != 0:
            failures.append(f"atlas: exit {r.returncode}: {r.stderr}")
        atlas = json.loads((tmp / "atlas" / "atlas.json").read_text())
        source = yaml.safe_load((root / "scenes" / "triangle.yaml").read_text())
        if (atlas["format"], atlas["scene"], atlas["edges"], len(atlas["cells"])) != ("regrasp.atlas/1", source["name"], 3, 9):
            failures.append(f"atlas header: {[atlas[k] for k in ('format', 'scene', 'edges')]}, {len(atlas['cells'])} cells")
        with open(tmp / "atlas" / "atlas.csv") as f:
            csv_cells = list(csv.DictReader(f))
        for k, cell in enumerate(atlas["cells"]):
            i, j = divmod(k, 3)
            if (cell["start_edge"], cell["goal_edge"]) != (i, j):
                failures.append(f"atlas cell {k}: edges {cell['start_edge']}, {cell['goal_edge']}")
                continue
            if csv_cells[k]["status"] != cell["status"] or csv_cells[k]["scene"] != cell["scene"]:
                failures.append(f"atlas.csv row {k} differs from atlas.json")
            if i == j:
                if cell["status"] != "same" or cell["steps"] is not None:
                    failures.append(f"atlas diagonal cell {k}: {cell}")
                continue
            scene_file = tmp / "atlas" / "scenes" / f"{source['name']}-e{i}-to-e{j}.yaml"
            written = yaml.safe_load(scene_file.read_text())
            if (written["name"], written["start"]["palm_edge"], written["goal"]["palm_edge"]) != (cell["scene"], i, j):
                failures.append(f"atlas cell {k}: written scene {written['name']} {written['start']} {written['goal']}")
            if written["hand"]["palm"]["polygon"] != source["hand"]["palm"]["polygon"]:
                failures.append(f"atlas cell {k}: the hand changed")
            direct = run(binary, "plan", scene_file, "--out", tmp / "direct" / cell["scene"], "--json", "--time-limit", "none", env=plain_env)
            summary = json.loads(direct.stdout)
            want = {"status": summary["status"], "nodes_start_tree": summary["stats"]["nodes_start_tree"],
                    "nodes_goal_tree": summary["stats"]["nodes_goal_tree"], "steps": summary["stats"]["steps"],
                    "cf_transitions": summary["stats"]["cf_transitions"] if summary["status"] == "found" else None}
            have = {key: cell[key] for key in want}
            if have != want:
                failures.append(f"atlas cell ({i}, {j}): {have}, planning its scene directly gives {want}")
        first = (tmp / "atlas" / "atlas.json").read_text()
        r = run(binary, "atlas", root / "scenes" / "triangle.yaml", "--out", "atlas", "--time-limit", "none", env=plain_env, cwd=tmp)
        if r.returncode != 0 or "0 planned now, 6 skipped" not in r.stdout:
            failures.append(f"atlas rerun: {r.stdout}")
        if (tmp / "atlas" / "atlas.json").read_text() != first:
            failures.append("atlas rerun: atlas.json changed")

    for f in failures:
        print("FAIL:", f)
    print(f"batch_test: {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
