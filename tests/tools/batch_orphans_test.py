#!/usr/bin/env python3
"""A SIGKILLed `regrasp batch` leaves no worker running.

The batch's workers run in process groups of their own (so that a terminal's Ctrl-C reaches
only the batch), so nothing took them down with a batch that was killed outright: they went on
planning and writing into the `.partial` folders a resumed batch plans the same scenes into.
Each worker now has SIGKILL as its parent-death signal.

The test plans copies of a scene that takes far longer than the test may (the dodecagon with
360 spokes, 0.05 degree steps and an hour's budget) with --jobs 2, waits until both workers
have started (`batch-worker` processes whose parent is the batch) and made their `.partial`
folders, SIGKILLs the batch and then waits until every worker it saw is gone (ended, or a
zombie). The overall timeout only guards
against a failure; survivors are reported and killed.

Usage: batch_orphans_test.py REGRASP_BINARY PROJECT_ROOT
"""
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

import yaml

GUARD_S = 120  # a failure guard, not a budget: the passing test ends as soon as the workers do


def stat_fields(pid):
    """(state, ppid, starttime) of a process from /proc/PID/stat, or None when it is gone."""
    try:
        text = pathlib.Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return None
    fields = text[text.rindex(")") + 2:].split()  # after "pid (comm) "
    return fields[0], int(fields[1]), int(fields[19])


def cmdline(pid):
    try:
        return pathlib.Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
    except (FileNotFoundError, ProcessLookupError):
        return []


def workers_of(parent):
    """{pid: starttime} of the running `batch-worker` children of `parent`."""
    found = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        fields = stat_fields(int(entry))
        if fields and fields[1] == parent and fields[0] != "Z" and b"batch-worker" in cmdline(int(entry)):
            found[int(entry)] = fields[2]
    return found


def alive(pid, starttime):
    fields = stat_fields(pid)
    return fields is not None and fields[2] == starttime and fields[0] != "Z"


def wait_for(predicate, what):
    deadline = time.monotonic() + GUARD_S
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.02)
    print(f"FAIL: timed out waiting for {what}")
    return False


def main():
    binary, root = pathlib.Path(sys.argv[1]).resolve(), pathlib.Path(sys.argv[2]).resolve()
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        corpus = tmp / "corpus"
        corpus.mkdir()
        scene = yaml.safe_load((root / "scenes" / "dodecagon.yaml").read_text())
        scene["planner"].update(spokes=360, step_deg=0.05, max_nodes=10000000, time_limit_s=3600)
        for k in range(3):
            scene["name"] = f"slow-{k}"
            (corpus / f"slow-{k}.yaml").write_text(yaml.safe_dump(scene, sort_keys=False))
        env = {k: v for k, v in os.environ.items() if k != "REGRASP_BATCH_WORKER"}
        batch = subprocess.Popen([str(binary), "batch", "corpus", "--out", "out", "--jobs", "2"], cwd=tmp, env=env,
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        seen = {}
        try:
            partials = [tmp / "out" / f"{name}.partial" for name in ("slow-0", "slow-1")]

            def both_started():  # the workers run and have made their folders
                seen.update(workers_of(batch.pid))
                return (len(seen) >= 2 and all(p.is_dir() for p in partials)) or batch.poll() is not None

            if not wait_for(both_started, "two batch-worker processes and their .partial folders") or len(seen) < 2:
                failures.append(f"the batch started {len(seen)} workers (exit {batch.poll()})")
            batch.send_signal(signal.SIGKILL)
            batch.wait()
            if not wait_for(lambda: not any(alive(p, t) for p, t in seen.items()), "the workers to end"):
                survivors = [p for p, t in seen.items() if alive(p, t)]
                failures.append(f"{len(survivors)} of {len(seen)} workers outlived the SIGKILLed batch: {survivors}")
        finally:
            if batch.poll() is None:
                batch.kill()
                batch.wait()
            for pid, start in seen.items():
                if alive(pid, start):
                    os.kill(pid, signal.SIGKILL)

    for f in failures:
        print("FAIL:", f)
    print(f"batch_orphans_test: {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
