#!/usr/bin/env python3
"""lcm-spy's class-path check: the Java LCM types of the build (build/lcmtypes/regrasp-types.jar)
decode every regrasp message.

Usage: lcm_java_test.py REGRASP PROJECT_ROOT BUILD_DIR

1. `regrasp plan scenes/heptagon-slide.yaml` writes plan.lcmlog (nodes, a trajectory, the final
   status: a found plan); a second log holds one message of each other channel type
   (plan_request_t, cancel_t, heartbeat_t, evo_progress_t), encoded by the build's Python types,
   with non-ASCII text in its strings.
2. LcmSpyCheck (tests/tools/java/LcmSpyCheck.java) runs with lcm-spy's class path (lcm.jar and
   its chart jars), regrasp-types.jar and itself, finds the types by lcm-spy's own scan (lcm.spy.LCMTypeDatabase),
   decodes every event of both logs and encodes it again: the bytes must be the event's, and the
   type the one docs/formats.md §8 gives for the channel.
3. Without regrasp-types.jar on the class path the same check must fail (no type has the
   fingerprint): the check can tell.
Prints "lcm java checks: K failures" and exits non-zero when K > 0.
"""
import pathlib
import subprocess
import sys
import tempfile

from tool_test_support import check, finish, run_program

SCENE = "scenes/heptagon-slide.yaml"
TYPE_OF_CHANNEL = {
    "REGRASP_PLAN_REQUEST": "regrasp.plan_request_t", "REGRASP_PLAN_CANCEL": "regrasp.cancel_t",
    "REGRASP_PLAN_NODE": "regrasp.plan_node_t", "REGRASP_PLAN_TRAJECTORY": "regrasp.trajectory_t",
    "REGRASP_PLAN_STATUS": "regrasp.plan_status_t", "REGRASP_HEARTBEAT": "regrasp.heartbeat_t",
    "REGRASP_EVO_PROGRESS": "regrasp.evo_progress_t",
}


def other_messages(path):
    """Writes one message of each channel type plan.lcmlog lacks; returns their channels."""
    import lcm
    from regrasp import cancel_t, evo_progress_t, heartbeat_t, plan_request_t
    request = plan_request_t()
    request.utime, request.request_id, request.scene_yaml = 1, "r-ü-1", "name: ünïcode\n"
    request.max_nodes, request.time_limit_s = 5, 2.5
    cancel = cancel_t()
    cancel.utime, cancel.request_id = 2, "r-ü-1"
    beat = heartbeat_t()
    beat.utime, beat.engine_id, beat.jobs_running, beat.jobs_queued = 3, "engine-ß", 1, 2
    beat.requests_dropped, beat.messages_undecodable = 3, 4
    progress = evo_progress_t()
    progress.utime, progress.run_id, progress.experiment, progress.variant = 4, "e-seed-7", "e", "ucb"
    progress.method, progress.seed, progress.epoch, progress.tournaments = "cma-es", 2**63 - 1, 3, 40
    progress.tournaments_total, progress.evaluations, progress.best, progress.mean = 100, 80, 0.9, 0.5
    progress.worst = -0.25
    messages = [("REGRASP_PLAN_REQUEST", request), ("REGRASP_PLAN_CANCEL", cancel),
                ("REGRASP_HEARTBEAT", beat), ("REGRASP_EVO_PROGRESS", progress)]
    log = lcm.EventLog(str(path), "w", overwrite=True)
    for i, (channel, message) in enumerate(messages):
        log.write_event(10 + i, channel, message.encode())
    log.close()
    return [channel for channel, _ in messages]


def log_channels(path):
    import lcm
    log = lcm.EventLog(str(path), "r")
    channels = [e.channel for e in log]
    log.close()
    return channels


def main():
    regrasp, root, build = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
    sys.path.insert(0, str(build / "lcmtypes"))
    import lcm
    types_jar = build / "lcmtypes" / "regrasp-types.jar"
    check_jar = build / "tests" / "lcm-spy-check.jar"
    lcm_jar = pathlib.Path(lcm.__file__).parent.parent / "share" / "java" / "lcm.jar"
    for jar, what in ((types_jar, "the regrasp types"), (check_jar, "the check"), (lcm_jar, "the lcm wheel's")):
        if not check(jar.is_file(), f"{what} jar {jar} exists (built when CMake finds a JDK: `make setup` installs one)"):
            return finish("lcm java")
    with tempfile.TemporaryDirectory(prefix="regrasp_lcm_java_") as tmp:
        tmp = pathlib.Path(tmp)
        plan = run_program(regrasp, "plan", root / SCENE, "--out", tmp / "plan", "--json", timeout=600)
        if not check(plan.returncode == 0, f"regrasp plan {SCENE}: exit {plan.returncode} ({plan.stderr.strip()!r})"):
            return finish("lcm java")
        plan_log, other_log = tmp / "plan" / "plan.lcmlog", tmp / "other.lcmlog"
        other_messages(other_log)
        channels = log_channels(plan_log) + log_channels(other_log)
        check(set(channels) == set(TYPE_OF_CHANNEL), f"the two logs hold every channel type (got {sorted(set(channels))})")

        def spy_check(*jars):
            cp = ":".join(str(j) for j in jars)
            return subprocess.run(["java", "-Djava.awt.headless=true", "-cp", cp, "LcmSpyCheck", str(plan_log),
                                   str(other_log)], capture_output=True, text=True, timeout=120)

        # lcm-spy's own class path (the wheel's bin/lcm-spy): lcm.jar and the chart jars beside
        # it, then $CLASSPATH, which is where a user puts regrasp-types.jar.
        spy_jars = [lcm_jar] + [lcm_jar.parent / j for j in ("jchart2d-3.2.2.jar", "xmlgraphics-commons-1.3.1.jar",
                                                             "jide-oss-2.9.7.jar")]
        run = spy_check(*spy_jars, types_jar, check_jar)
        lines = run.stdout.strip().splitlines()
        check(run.returncode == 0, f"LcmSpyCheck exit 0 (got {run.returncode}; {run.stderr.strip()[-400:]!r})")
        check(bool(lines) and lines[-1] == f"decoded {len(channels)} of {len(channels)} events",
              f"every one of the {len(channels)} events decodes and re-encodes (got {lines[-1:]!r})")
        expected = [f"{c} {TYPE_OF_CHANNEL[c]} ok" for c in channels]
        # The class-path scan reports the chart jars' classes it cannot load, as in lcm-spy: not events.
        got = [line for line in lines if line.startswith("FAIL ") or line.split(" ")[0] in TYPE_OF_CHANNEL]
        check(got == expected, "each event decodes as its channel's type: "
              + "; ".join(g for g, e in zip(got, expected) if g != e)[:400])

        bare = spy_check(*spy_jars, check_jar)
        check(bare.returncode == 1 and "no type on the class path has fingerprint" in bare.stdout,
              f"without regrasp-types.jar nothing decodes (exit {bare.returncode})")
    return finish("lcm java")


if __name__ == "__main__":
    sys.exit(main())
