#!/usr/bin/env python3
"""Output files are never written through a symbolic link, and killed writers' temporaries go.

* `regrasp plan scenes/square.yaml --out OUT` with OUT/plan.lcmlog a symlink to a file: exit 1,
  one line naming OUT/plan.lcmlog, the file it points at unchanged, nothing written (the LCM log
  writer used to follow the link and overwrite its target); the same with OUT itself a symlink
  to a directory, which stays empty;
* `regrasp-logger --out L` with L/engine.lcmlog a symlink: exit 1, one line, target unchanged;
  with L/<request id>/ a symlink to a directory (the logger reading a found plan's plan.lcmlog as a
  file:// log): the plan is not filed (one line, a write failure), the directory stays empty;
* `regrasp atlas` with DIR/scenes or DIR/runs a symlink to a directory: exit 1, one line naming
  it, the directory stays empty;
* a temporary ".NAME.tmp.PID.N" of a pid that no longer runs is removed from OUT by `regrasp
  plan`, from the logger's DIR by the logger and from a batch's DIR by the batch; one of a running
  process (this test's) and unrelated files stay.

Usage: output_files_test.py BIN_DIR PROJECT_ROOT  (BIN_DIR holds regrasp and regrasp-logger)
"""
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

REFUSAL = ": is a symbolic link; refusing to write through it"


def run(*args, cwd, timeout=300):
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, cwd=cwd, timeout=timeout)


def dead_pid():
    """A pid that names no process: a child that has ended and been reaped."""
    child = subprocess.Popen(["true"])
    child.wait()
    try:
        os.kill(child.pid, 0)
    except ProcessLookupError:
        return child.pid
    raise AssertionError(f"pid {child.pid} was reused at once")


def check_refusal(r, program, path, label, failures):
    lines = r.stderr.strip().splitlines()
    want = f"{program}: error: {path}{REFUSAL}"
    if r.returncode != 1 or lines != [want]:
        failures.append(f"{label}: expected exit 1 and the one line {want!r}, got exit {r.returncode}: {r.stderr!r}")


def wait_for(predicate, what, timeout_s=60):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.02)
    raise AssertionError(f"timed out waiting for {what}")


def main():
    bin_dir, root = pathlib.Path(sys.argv[1]).resolve(), pathlib.Path(sys.argv[2]).resolve()
    regrasp, logger = bin_dir / "regrasp", bin_dir / "regrasp-logger"
    square = root / "scenes" / "square.yaml"
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        (tmp / "target").write_text("precious\n")

        # plan.lcmlog a symlink to a file.
        (tmp / "OUT").mkdir()
        (tmp / "OUT" / "plan.lcmlog").symlink_to("../target")
        check_refusal(run(regrasp, "plan", square, "--out", "OUT", cwd=tmp), "regrasp", "OUT/plan.lcmlog",
                      "plan through a symlinked plan.lcmlog", failures)
        if (tmp / "target").read_text() != "precious\n":
            failures.append("plan through a symlinked plan.lcmlog: the target changed")
        if sorted(p.name for p in (tmp / "OUT").iterdir()) != ["plan.lcmlog"]:
            failures.append(f"plan through a symlinked plan.lcmlog wrote {sorted(os.listdir(tmp / 'OUT'))}")

        # OUT a symlink to a directory.
        (tmp / "elsewhere").mkdir()
        (tmp / "LINKED").symlink_to("elsewhere")
        check_refusal(run(regrasp, "plan", square, "--out", "LINKED", cwd=tmp), "regrasp", "--out LINKED",
                      "plan into a symlinked directory", failures)
        if any((tmp / "elsewhere").iterdir()):
            failures.append("plan into a symlinked directory wrote into the directory it points at")

        # The logger's engine.lcmlog a symlink (memq://: no network needed to get that far).
        (tmp / "LOGS").mkdir()
        (tmp / "LOGS" / "engine.lcmlog").symlink_to("../target")
        check_refusal(run(logger, "--out", "LOGS", "--lcm-url", "memq://", cwd=tmp, timeout=60), "regrasp-logger",
                      "LOGS/engine.lcmlog", "logger through a symlinked engine.lcmlog", failures)
        if (tmp / "target").read_text() != "precious\n":
            failures.append("logger through a symlinked engine.lcmlog: the target changed")

        # The logger's DIR/<request id>/ a symlink to a directory: the logger reads a found plan's
        # plan.lcmlog (a file:// log, read to its end), refuses to file the plan through the link
        # (one line; counted as a write failure) and writes nothing where it points.
        slide = root / "scenes" / "heptagon-slide.yaml"
        r = run(regrasp, "plan", slide, "--out", "SLIDE", cwd=tmp)
        if r.returncode != 0:
            failures.append(f"plan heptagon-slide: exit {r.returncode}: {r.stderr.strip()!r}")
        (tmp / "LOGS2").mkdir()
        (tmp / "elsewhere2").mkdir()
        (tmp / "LOGS2" / "heptagon-slide").symlink_to("../elsewhere2")
        r = run(logger, "--out", "LOGS2", "--lcm-url", f"file://{tmp / 'SLIDE' / 'plan.lcmlog'}?mode=r&speed=0",
                cwd=tmp, timeout=60)
        if r.returncode != 0 or "1 write failures" not in r.stdout or "symbolic link" not in r.stderr:
            failures.append(f"logger into a symlinked DIR/<request id>/: expected exit 0, a refusal on stderr and "
                            f"1 write failure, got exit {r.returncode}: {r.stdout.strip()!r} {r.stderr.strip()!r}")
        if any((tmp / "elsewhere2").iterdir()):
            failures.append("logger into a symlinked DIR/<request id>/ wrote into the directory it points at")

        # The atlas's DIR/scenes and DIR/runs symlinks to a directory: refused, nothing written there.
        triangle = root / "scenes" / "triangle.yaml"
        for sub in ("scenes", "runs"):
            atlas_dir, elsewhere = tmp / f"ATLAS-{sub}", tmp / f"elsewhere-{sub}"
            atlas_dir.mkdir()
            elsewhere.mkdir()
            (atlas_dir / sub).symlink_to(f"../elsewhere-{sub}")
            r = run(regrasp, "atlas", triangle, "--out", atlas_dir.name, "--jobs", "1", cwd=tmp)
            lines = r.stderr.strip().splitlines()
            if r.returncode != 1 or len(lines) != 1 or f"ATLAS-{sub}/{sub}" not in lines[0] or \
                    "symbolic link" not in lines[0]:
                failures.append(f"atlas with a symlinked DIR/{sub}: expected exit 1 and one line naming "
                                f"ATLAS-{sub}/{sub}, got exit {r.returncode}: {r.stderr!r}")
            if any(elsewhere.iterdir()):
                failures.append(f"atlas with a symlinked DIR/{sub} wrote into the directory it points at")

        # Stale temporaries: a dead writer's go, a running one's and other files stay.
        dead, alive = dead_pid(), os.getpid()
        for name, program in (("PLAN", "plan"), ("LOGGER", "logger"), ("BATCH", "batch")):
            d = tmp / name
            d.mkdir()
            (d / f".plan.json.tmp.{dead}.0").write_text("{")
            (d / f".summary.csv.tmp.{dead}.12").write_text("index")
            (d / f".plan.json.tmp.{alive}.0").write_text("{")
            (d / "notes.txt").write_text("mine")
            if program == "plan":
                r = run(regrasp, "plan", square, "--out", d, cwd=tmp)
                ok = r.returncode == 3
            elif program == "logger":
                ready = tmp / "logger.ready"
                proc = subprocess.Popen([str(logger), "--out", str(d), "--lcm-url", "memq://", "--ready-file",
                                         str(ready)], cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                wait_for(lambda: ready.exists() or proc.poll() is not None, "the logger's ready file")
                proc.send_signal(signal.SIGTERM)
                out, err = proc.communicate(timeout=60)
                ok = proc.returncode == 0
                r = subprocess.CompletedProcess(proc.args, proc.returncode, out, err)
            else:
                corpus = tmp / "corpus"
                corpus.mkdir()
                (corpus / "triangle.yaml").write_text((root / "scenes" / "triangle.yaml").read_text())
                r = run(regrasp, "batch", corpus, "--out", d, "--jobs", "1", cwd=tmp)
                ok = r.returncode == 0
            if not ok:
                failures.append(f"{program}: exit {r.returncode}: {r.stderr.strip()!r}")
            names = {p.name for p in d.iterdir()}
            if f".plan.json.tmp.{dead}.0" in names or f".summary.csv.tmp.{dead}.12" in names:
                failures.append(f"{program}: a dead writer's temporary was kept: {sorted(names)}")
            if f".plan.json.tmp.{alive}.0" not in names or "notes.txt" not in names:
                failures.append(f"{program}: removed a running writer's temporary or another file: {sorted(names)}")

    for f in failures:
        print("FAIL:", f)
    print(f"output_files_test: {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
