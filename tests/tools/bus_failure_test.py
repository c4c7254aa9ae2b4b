#!/usr/bin/env python3
"""A bus that refuses every publish ends `regrasp serve` and `regrasp request` cleanly.

LCM on a log opened read-only (`file://PATH?mode=r`) delivers the log's events and refuses every
publish. On such a bus, with an existing log (a `regrasp plan` of scenes/triangle.yaml):

* `regrasp serve` exits 2 (not 134: the refused heartbeat used to escape as an exception and
  abort) with exactly one line on stderr naming the URL and the refused channel;
* `regrasp request` exits 2 with one line naming the refused request channel.

No network is used. Usage: bus_failure_test.py REGRASP_BINARY PROJECT_ROOT
"""
import pathlib
import subprocess
import sys
import tempfile


def main():
    binary, root = sys.argv[1], pathlib.Path(sys.argv[2])
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "tri"
        r = subprocess.run([binary, "plan", str(root / "scenes" / "triangle.yaml"), "--out", str(out)],
                           capture_output=True, text=True, timeout=120)
        log = out / "plan.lcmlog"
        if r.returncode != 3 or not log.is_file():
            print(f"setup: plan exited {r.returncode}, {log} missing: {r.stderr}")
            return 1
        url = f"file://{log}?mode=r"
        for what, args, channel in [
                ("serve", ["serve", "--lcm-url", url], "REGRASP_HEARTBEAT"),
                ("request", ["request", str(root / "scenes" / "triangle.yaml"), "--lcm-url", url,
                             "--timeout", "5"], "REGRASP_PLAN_REQUEST")]:
            r = subprocess.run([binary, *args], capture_output=True, text=True, timeout=60)
            lines = r.stderr.splitlines()
            if r.returncode != 2:
                failures.append(f"{what}: exit {r.returncode}, expected 2 (stderr {r.stderr!r})")
            if len(lines) != 1:
                failures.append(f"{what}: {len(lines)} stderr lines, expected 1: {r.stderr!r}")
            elif not (lines[0].startswith("regrasp: error: ") and url in lines[0]
                      and f"could not publish on {channel}" in lines[0]):
                failures.append(f"{what}: stderr {lines[0]!r} does not name {url} and {channel}")
            if r.stdout:
                failures.append(f"{what}: unexpected stdout {r.stdout!r}")
    for f in failures:
        print("FAIL:", f)
    print(f"bus_failure_test: {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
