#!/usr/bin/env python3
"""End-to-end check of regrasp-logger over real UDP multicast LCM.

Usage: logger_test.py BIN_DIR PROJECT_ROOT
  BIN_DIR holds regrasp and regrasp-logger (the build's bin/).

Multicast traffic must not leave this test or meet other LCM users, so the scenario runs inside
a private network namespace (`unshare -n`, which needs root or user namespaces) with only the
loopback device up and a multicast route on it, on a non-default LCM port with ttl=0. The script
re-executes itself there with --inside.

Inside:
  1. start regrasp-logger --ready-file and wait for the file (bounded poll);
  2. run `regrasp plan scenes/heptagon-slide.yaml --out TMP/plan --lcm-url URL` (the heptagon slid
     along the palm: a found plan, so a trajectory is broadcast too);
  3. wait until the logger has filed the plan (its plan.json appears: the final status is the
     last message), then SIGTERM it and wait for it;
  4. check engine.lcmlog (one REGRASP_PLAN_NODE per node of plan.json's stats, one trajectory,
     one final status and no request; the same payloads, in order, as the engine's own
     plan.lcmlog after its first message, the plan_request_t naming the scene that `regrasp
     plan` writes into the file only and never publishes; receive stamps inside the run), the
     filed plan.json (the engine's, apart from wall_time_s and
     stats.method, which the LCM messages do not carry: "" there; its joint_path_rad, recomputed
     from the samples, is the engine's to the bit) and trajectory.csv, and the one-line summary;
  5. replay engine.lcmlog with the wheel's real lcm-logplayer binary (site-packages/bin, not the
     .venv/bin Python wrappers, which mishandle signals) and count what a Python LCM subscriber
     receives until it matches or a timeout;
  6. a second logger with --max-messages 3 gets, from a Python publisher, a final status whose
     request id is not a plain file name, garbage on the node channel and a good final status:
     it must exit by itself, reject the first, count the second and file the third only;
  7. a third logger reads a `file://` log (an evo_progress_t, then the engine's plan.lcmlog) and
     must exit by itself at its end, having recorded every event and filed the plan.
Prints "logger checks: K failures" and exits non-zero when K > 0.
"""
import json
import os
import pathlib
import re
import shutil
import signal
import struct
import subprocess
import sys
import sysconfig
import tempfile
import time

from tool_test_support import wait_for

URL = "udpm://239.255.76.67:7701?ttl=0"
SCENE = "scenes/heptagon-slide.yaml"  # a found plan (scenes/heptagon.yaml now ends exhausted)
REQUEST_ID = "heptagon-slide"  # `regrasp plan` publishes under the scene's name
CHANNELS = ["REGRASP_PLAN_REQUEST", "REGRASP_PLAN_NODE", "REGRASP_PLAN_TRAJECTORY", "REGRASP_PLAN_STATUS",
            "REGRASP_PLAN_CANCEL", "REGRASP_HEARTBEAT", "REGRASP_EVO_PROGRESS"]

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)
    return ok


def read_log(path):
    import lcm
    log = lcm.EventLog(str(path), "r")
    events = [(e.channel, bytes(e.data), e.timestamp) for e in log]
    log.close()
    return events


def without_wall_time(text):
    return re.sub(r'"wall_time_s": [^,\n}]+', '"wall_time_s": X', text)


def without_method(text):
    """stats.method blanked: a plan filed from LCM messages says "" (they do not carry it)."""
    return re.sub(r'"method": "[a-z]*"', '"method": ""', text)


def replay_check(log_path, events):
    import lcm
    player = pathlib.Path(sysconfig.get_paths()["purelib"]) / "bin" / "lcm-logplayer"
    if not check(player.is_file() and os.access(player, os.X_OK), f"lcm-logplayer binary at {player}"):
        return
    received = []
    lc = lcm.LCM(URL)
    sub = lc.subscribe(".*", lambda channel, data: received.append((channel, bytes(data))))
    sub.set_queue_capacity(100000)  # LCM's default (30) would drop a burst of nodes
    proc = subprocess.Popen([str(player), "--lcm-url=" + URL, str(log_path)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while len(received) < len(events) and time.monotonic() < deadline:
        lc.handle_timeout(100)
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        check(False, "lcm-logplayer exits at the end of the log")
    lc.unsubscribe(sub)
    check(proc.returncode == 0, f"lcm-logplayer exit status 0 (got {proc.returncode}; "
                                f"stderr {proc.stderr.read().decode(errors='replace').strip()!r})")
    check(len(received) == len(events), f"replayed {len(received)} of {len(events)} messages")
    check([(c, d) for c, d, _ in events] == received, "replayed channels and payloads equal the log's, in order")


def inside(bin_dir, root):
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="regrasp_logger_test_"))
    try:
        run_scenario(bin_dir, root, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def run_scenario(bin_dir, root, tmp):
    log_dir, plan_dir, ready = tmp / "log", tmp / "plan", tmp / "ready"
    started_us = int(time.time() * 1e6)
    logger_out, logger_err = open(tmp / "logger.out", "w+"), open(tmp / "logger.err", "w+")
    logger = subprocess.Popen([str(bin_dir / "regrasp-logger"), "--out", str(log_dir), "--lcm-url", URL,
                               "--ready-file", str(ready)], stdout=logger_out, stderr=logger_err)
    try:
        if not check(wait_for(lambda: ready.exists() or logger.poll() is not None, 20) and ready.exists(),
                     "logger creates its ready file"):
            return
        plan = subprocess.run([str(bin_dir / "regrasp"), "plan", SCENE, "--out", str(plan_dir), "--lcm-url", URL, "--time-limit", "none"],
                              cwd=root, capture_output=True, text=True, timeout=600)
        if not check(plan.returncode == 0, f"regrasp plan exit status 0 (got {plan.returncode}: {plan.stderr.strip()})"):
            return
        filed = log_dir / REQUEST_ID / "plan.json"
        check(wait_for(lambda: filed.exists() or logger.poll() is not None, 30) and filed.exists(),
              f"logger files {REQUEST_ID}/plan.json")
    finally:
        if logger.poll() is None:
            logger.send_signal(signal.SIGTERM)
        try:
            logger.wait(timeout=20)
        except subprocess.TimeoutExpired:
            logger.kill()
            logger.wait()
            check(False, "logger exits within 20 s of SIGTERM")
    ended_us = int(time.time() * 1e6)
    logger_out.seek(0)
    logger_err.seek(0)
    out, err = logger_out.read(), logger_err.read()
    check(logger.returncode == 0, f"logger exit status 0 after SIGTERM (got {logger.returncode}; stderr {err!r})")
    summary = out.strip().splitlines()
    check(len(summary) == 1 and summary[0].startswith("regrasp-logger: "), f"one summary line (got {out!r})")

    engine = json.loads((plan_dir / "plan.json").read_text())
    check(engine["scene"] == REQUEST_ID, f"the plan's scene is {REQUEST_ID}")
    nodes = engine["stats"]["nodes_start_tree"] + engine["stats"]["nodes_goal_tree"]
    events = read_log(log_dir / "engine.lcmlog")
    counts = {c: sum(1 for e in events if e[0] == c) for c in CHANNELS}
    check(counts["REGRASP_PLAN_NODE"] == nodes, f"{counts['REGRASP_PLAN_NODE']} node messages logged, plan has {nodes}")
    check(counts["REGRASP_PLAN_TRAJECTORY"] == 1, f"one trajectory logged (got {counts['REGRASP_PLAN_TRAJECTORY']})")
    check(counts["REGRASP_PLAN_STATUS"] == 1, f"one status logged (got {counts['REGRASP_PLAN_STATUS']})")
    check(bool(events) and events[-1][0] == "REGRASP_PLAN_STATUS", "the status is the last message")
    check(len(events) == sum(counts.values()), "only engine channels logged")
    engine_events = read_log(plan_dir / "plan.lcmlog")
    # plan.lcmlog starts with the request for the scene (docs/formats.md §3), written into the
    # file only: the live broadcast, which the logger heard, is the rest of it.
    check(bool(engine_events) and engine_events[0][0] == "REGRASP_PLAN_REQUEST" and
          sum(1 for e in engine_events if e[0] == "REGRASP_PLAN_REQUEST") == 1,
          "the engine's plan.lcmlog starts with its one request")
    if engine_events and engine_events[0][0] == "REGRASP_PLAN_REQUEST":
        sys.path.insert(0, str(bin_dir.parent / "lcmtypes"))
        from regrasp import plan_request_t
        request = plan_request_t.decode(engine_events[0][1])
        check(request.request_id == REQUEST_ID and f"\nname: {REQUEST_ID}\n" in request.scene_yaml
              and request.max_nodes == 0 and request.time_limit_s == 0,
              f"the log's request is for {REQUEST_ID} with its scene (got {request.request_id!r})")
    check([(c, d) for c, d, _ in events] == [(c, d) for c, d, _ in engine_events[1:]],
          "logged payloads equal the engine's plan.lcmlog after its request, in order")
    stamps = [t for _, _, t in events]
    check(stamps == sorted(stamps) and all(started_us <= t <= ended_us for t in stamps),
          "log stamps are receive times within the run, in order")
    expected_summary = (f"regrasp-logger: {len(events)} messages (REGRASP_PLAN_REQUEST 0, REGRASP_PLAN_NODE {nodes}, "
                        "REGRASP_PLAN_TRAJECTORY 1, REGRASP_PLAN_STATUS 1, REGRASP_PLAN_CANCEL 0, "
                        "REGRASP_HEARTBEAT 0, REGRASP_EVO_PROGRESS 0), 1 requests written")
    check(bool(summary) and summary[0].startswith(expected_summary) and " 0 dropped" in summary[0],
          f"summary counts the messages, the written request and no drops (got {summary[:1]})")

    check(sorted(p.name for p in log_dir.iterdir()) == ["engine.lcmlog", REQUEST_ID],
          f"the logger's directory holds engine.lcmlog and {REQUEST_ID}/ only")
    filed = log_dir / REQUEST_ID
    if check((filed / "plan.json").is_file(), "filed plan.json exists"):
        a, b = (plan_dir / "plan.json").read_text(), (filed / "plan.json").read_text()
        check(without_method(without_wall_time(a)) == without_wall_time(b),
              "filed plan.json equals the engine's apart from wall_time_s and stats.method")
        ja, jb = json.loads(a), json.loads(b)
        check(ja["stats"]["method"] in ("thesis", "contact") and jb["stats"]["method"] == "",
              f"stats.method: the engine's {ja['stats']['method']!r}, the filed one {jb['stats']['method']!r} (not carried)")
        for j in (ja, jb):
            j["stats"].pop("wall_time_s")
            j["stats"].pop("method")
        check(ja == jb, "filed plan.json parses to the engine's apart from wall_time_s and stats.method")
    check((filed / "trajectory.csv").is_file() and
          (filed / "trajectory.csv").read_bytes() == (plan_dir / "trajectory.csv").read_bytes(),
          "filed trajectory.csv equals the engine's")

    replay_check(log_dir / "engine.lcmlog", events)
    status_hash = next(d[:8] for c, d, _ in events if c == "REGRASP_PLAN_STATUS")
    bad_input_check(bin_dir, tmp, status_hash)
    file_log_check(bin_dir, tmp, plan_dir)


def lcm_string(text):
    data = text.encode() + b"\0"
    return struct.pack(">i", len(data)) + data


def status_bytes(type_hash, request_id, state, message):
    """plan_status_t (lcmtypes/regrasp/plan_status_t.lcm), encoded by hand."""
    return (type_hash + struct.pack(">q", int(time.time() * 1e6)) + lcm_string(request_id) + struct.pack(">b", state) +
            lcm_string(message) + struct.pack(">iiiqd", 4, 5, 0, 99, 0.5))


def bad_input_check(bin_dir, tmp, status_hash):
    import lcm
    log_dir, ready = tmp / "log2", tmp / "ready2"
    logger = subprocess.Popen([str(bin_dir / "regrasp-logger"), "--out", str(log_dir), "--lcm-url", URL,
                               "--ready-file", str(ready), "--max-messages", "3"], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    try:
        if not check(wait_for(lambda: ready.exists() or logger.poll() is not None, 20) and ready.exists(),
                     "second logger creates its ready file"):
            return
        lc = lcm.LCM(URL)
        exhausted = 3  # plan_status_t.STATE_EXHAUSTED
        lc.publish("REGRASP_PLAN_STATUS", status_bytes(status_hash, "../escape", exhausted, "exhausted: test"))
        lc.publish("REGRASP_PLAN_NODE", b"not an lcm message")
        lc.publish("REGRASP_PLAN_STATUS", status_bytes(status_hash, "ok-1", exhausted, "exhausted: test"))
        out, err = logger.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        logger.kill()
        out, err = logger.communicate()
        check(False, "--max-messages 3 makes the logger exit by itself")
    check(logger.returncode == 0, f"second logger exit status 0 (got {logger.returncode})")
    check("1 requests written" in out and "1 ids rejected" in out and "1 undecodable" in out and
          " 18 dropped" in out,  # each fake status claims 4 + 5 nodes that never came
          f"summary counts 1 written, 1 rejected, 1 undecodable, 18 dropped (got {out.strip()!r})")
    check("'../escape' is not a plain file name" in err, f"the rejected id is reported on stderr (got {err.strip()!r})")
    check(sorted(p.name for p in log_dir.iterdir()) == ["engine.lcmlog", "ok-1"] and
          not (tmp / "escape").exists(), "only ok-1/ is filed, nothing outside the directory")
    filed = log_dir / "ok-1" / "plan.json"
    if check(filed.is_file(), "ok-1/plan.json exists"):
        doc = json.loads(filed.read_text())
        check(doc["scene"] == "ok-1" and doc["status"] == "exhausted" and doc["message"] == "exhausted: test" and
              doc["stats"] == {"nodes_start_tree": 4, "nodes_goal_tree": 5, "cf_transitions": 0, "steps": 99,
                               "wall_time_s": 0.5, "joint_path_rad": 0.0, "method": ""} and
              doc["path"] == [] and doc["trajectory"] == [],
              "ok-1/plan.json is the exhausted status, scene named by the request id")


def evo_progress_bytes(bin_dir):
    """One evo_progress_t, encoded by the generated Python type of this build."""
    sys.path.insert(0, str(bin_dir.parent / "lcmtypes"))
    from regrasp import evo_progress_t
    m = evo_progress_t()
    m.utime, m.run_id, m.experiment, m.variant, m.method = 5, "e-seed-1", "e", "ucu", "microbial"
    m.seed, m.epoch, m.tournaments, m.tournaments_total, m.evaluations = 1, 0, 10, 100, 20
    m.best, m.mean, m.worst = 0.75, 0.5, 0.25
    return m.encode()


def file_log_check(bin_dir, tmp, plan_dir):
    """The logger reads a `file://` log (mode=r) to its end, then exits by itself: it files the
    plan and records the evolve progress message, byte for byte, in engine.lcmlog."""
    import lcm
    source = tmp / "source.lcmlog"
    plan_events = read_log(plan_dir / "plan.lcmlog")
    progress = evo_progress_bytes(bin_dir)
    log = lcm.EventLog(str(source), "w", overwrite=True)
    log.write_event(1, "REGRASP_EVO_PROGRESS", progress)
    for i, (channel, data, _) in enumerate(plan_events):
        log.write_event(2 + i, channel, data)
    log.close()
    log_dir = tmp / "log3"
    try:
        run = subprocess.run([str(bin_dir / "regrasp-logger"), "--out", str(log_dir), "--lcm-url",
                              f"file://{source}?mode=r&speed=0"], capture_output=True, text=True, timeout=60)
    except subprocess.TimeoutExpired:
        check(False, "the logger exits by itself at the end of a file:// log (still running after 60 s)")
        return
    check(run.returncode == 0, f"file:// logger exit status 0 (got {run.returncode}; stderr {run.stderr.strip()!r})")
    check("REGRASP_EVO_PROGRESS 1)" in run.stdout and "1 requests written" in run.stdout and " 0 undecodable" in run.stdout,
          f"file:// logger summary counts the progress message and the written plan (got {run.stdout.strip()!r})")
    logged = read_log(log_dir / "engine.lcmlog") if (log_dir / "engine.lcmlog").is_file() else []
    check([(c, d) for c, d, _ in logged] == [("REGRASP_EVO_PROGRESS", progress)] + [(c, d) for c, d, _ in plan_events],
          "the file:// logger records every event, the progress message first, byte for byte")
    filed = log_dir / REQUEST_ID / "trajectory.csv"
    check(filed.is_file() and filed.read_bytes() == (plan_dir / "trajectory.csv").read_bytes(),
          "the file:// logger files the plan's trajectory.csv, equal to the engine's")


def outside(bin_dir, root):
    for tool in ("unshare", "ip"):
        if shutil.which(tool) is None:
            print(f"logger_test: '{tool}' not found: cannot make a private network namespace")
            print("logger checks: 1 failures")
            return 1
    probe = subprocess.run(["unshare", "-n", "true"], capture_output=True, text=True)
    if probe.returncode != 0:
        print(f"logger_test: 'unshare -n' does not work here (needs root or user namespaces): {probe.stderr.strip()}")
        print("logger checks: 1 failures")
        return 1
    script = ('ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec "$0" "$@"')
    proc = subprocess.run(["unshare", "-n", "sh", "-c", script, sys.executable, os.path.abspath(__file__), "--inside",
                           str(bin_dir), str(root)], timeout=900)
    return proc.returncode


def main():
    args = sys.argv[1:]
    if args and args[0] == "--inside":
        bin_dir, root = pathlib.Path(args[1]).resolve(), pathlib.Path(args[2]).resolve()
        try:
            inside(bin_dir, root)
        except Exception as e:  # a crash in the checks is a failure too, with its reason
            check(False, f"scenario raised {type(e).__name__}: {e}")
        print(f"logger checks: {len(failures)} failures")
        return 1 if failures else 0
    if len(args) != 2:
        print(__doc__)
        return 1
    return outside(pathlib.Path(args[0]).resolve(), pathlib.Path(args[1]).resolve())


if __name__ == "__main__":
    sys.exit(main())
