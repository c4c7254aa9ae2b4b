#!/usr/bin/env python3
"""End-to-end checks of `regrasp serve` and `regrasp request` over real LCM UDP multicast.

Multicast must never leave this test's own network namespace: the script re-runs itself inside
`unshare -n` with `lo` up and a 224.0.0.0/4 route on `lo`, on a non-default port. Inside:

* a daemon started with --ready-file is waited for (its file appears), never slept for;
* `regrasp request scenes/heptagon-slide.yaml --request-id heptagon-slide` gets a found plan
  (exit 0), and the daemon published one REGRASP_PLAN_NODE per node of both trees (counted by the
  client), as many per tree as `regrasp plan scenes/heptagon-slide.yaml --json` finds;
* `regrasp request --out DIR` writes the plan.json and trajectory.csv `regrasp plan --out` writes
  for the same scene (apart from wall_time_s): a found plan, an exhausted one (the joint columns
  in its header) and one planned with `--max-nodes 2 --spokes 8` (recorded in stats.overrides,
  the request's max_nodes and a rewritten scene); the state is said once in its report line;
  `--time-limit none` and a bad option value are refused (exit 1, one line);
* fault tests: random bytes on the request channel; hostile messages of both types the daemon
  decodes (a request and a cancel whose id length field is INT32_MIN, INT32_MAX, -1 or 0, an id
  or scene with a NUL inside, invalid UTF-8, every truncation of a valid encoding, trailing
  bytes) — each counted undecodable in the heartbeat, none answered, the daemon serving on; an
  invalid scene, a request cancelled while
  running (scenes/heptagon.yaml: a long search that ends exhausted), a burst of 100 requests —
  each answered as specified (a final status per request, error ones saying why) — and the next
  good request is still served;
* SIGTERM during a job (scenes/heptagon.yaml again): the job's final status is published
  (cancelled) and the daemon exits 0;
* regrasp-plot draws all its figures from the logger's log;
* a regrasp-logger running alongside records every message: for every request that ran, its
  log holds exactly as many REGRASP_PLAN_NODE messages as the final status counts nodes (so
  none is lost, in the burst either), and the re-assembled heptagon-slide/plan.json is the plan
  `regrasp plan` finds for the scene (apart from wall_time_s, and stats.method, which the
  messages do not carry: "" there).

Usage: daemon_test.py REGRASP_BINARY PROJECT_ROOT BUILD_DIR
"""
import json
import os
import pathlib
import random
import re
import select
import subprocess
import sys
import tempfile
import time

# A non-default port, and receive buffers large enough for a burst (a udpm socket receives every
# channel, the daemon's own node messages included; the kernel drops what does not fit).
URL = "udpm://239.255.76.67:7702?ttl=0&recv_buf_size=4194304"


def outside(argv):
    cmd = ("ip link set lo up && ip route add 224.0.0.0/4 dev lo && "
           f"exec {sys.executable} {' '.join(map(str, argv))} --inside")
    r = subprocess.run(["unshare", "-n", "sh", "-c", cmd])
    return r.returncode


def wait_for(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.01)
    raise RuntimeError(f"timed out waiting for {what}")


def hostile_messages(regrasp):
    """(channel, bytes) pairs the daemon must count as undecodable and otherwise ignore."""
    req = regrasp.plan_request_t()
    req.utime = 1
    req.request_id = "hostile"
    req.scene_yaml = "format: regrasp.scene/1\n"
    good_req = req.encode()
    cancel = regrasp.cancel_t()
    cancel.utime = 1
    cancel.request_id = "hostile"
    good_cancel = cancel.encode()
    id_length_at = 8 + 8  # fingerprint, utime
    out = []
    for channel, good in (("REGRASP_PLAN_REQUEST", good_req), ("REGRASP_PLAN_CANCEL", good_cancel)):
        for length in (-2**31, 2**31 - 1, -1, 0):
            out.append((channel, good[:id_length_at] + length.to_bytes(4, "big", signed=True) + good[id_length_at + 4:]))
        for n in range(1, len(good)):
            out.append((channel, good[:n]))
        out.append((channel, good + b"\0"))
        for bad_id in (b"host\0ile", b"hostile\xff", b"hostile\xc0\xaf", b"hostile\xed\xa0\x80"):
            out.append((channel, good[:id_length_at] + (len(bad_id) + 1).to_bytes(4, "big") + bad_id + b"\0"
                        + good[id_length_at + 4 + len("hostile") + 1:]))
    scene_at = id_length_at + 4 + len("hostile") + 1
    out.append(("REGRASP_PLAN_REQUEST", good_req[:scene_at] + (4).to_bytes(4, "big") + b"a\0b\0"
                + good_req[scene_at + 4 + len(req.scene_yaml) + 1:]))
    return out


def inside(binary, root, build):
    sys.path.insert(0, str(pathlib.Path(build) / "lcmtypes"))
    import lcm
    import regrasp

    failures = []
    statuses = {}
    lc = lcm.LCM(URL)

    def on_status(channel, data):
        st = regrasp.plan_status_t.decode(data)
        statuses.setdefault(st.request_id, []).append(st)

    lc.subscribe("REGRASP_PLAN_STATUS", on_status).set_queue_capacity(100000)
    heartbeats = []
    lc.subscribe("REGRASP_HEARTBEAT", lambda ch, data: heartbeats.append(regrasp.heartbeat_t.decode(data)))

    def pump(seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rlist, _, _ = select.select([lc.fileno()], [], [], 0.05)
            if rlist:
                lc.handle()

    def final(rid, timeout=60):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for st in statuses.get(rid, []):
                if regrasp.plan_status_t.STATE_FOUND <= st.state <= regrasp.plan_status_t.STATE_CANCELLED:
                    return st
            pump(0.05)
        return None

    def request(rid, scene_text, max_nodes=0):
        r = regrasp.plan_request_t()
        r.utime = int(time.time() * 1e6)
        r.request_id = rid
        r.scene_yaml = scene_text
        r.max_nodes = max_nodes
        r.time_limit_s = 0.0
        lc.publish("REGRASP_PLAN_REQUEST", r.encode())

    with tempfile.TemporaryDirectory() as tmp:
        logger_ready = pathlib.Path(tmp) / "logger-ready"
        logger_out = pathlib.Path(tmp) / "logger"
        logger = subprocess.Popen([str(pathlib.Path(binary).parent / "regrasp-logger"), "--out", str(logger_out),
                                   "--lcm-url", URL, "--ready-file", str(logger_ready)],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        wait_for(logger_ready.exists, 30, "the logger's ready file")
        ready = pathlib.Path(tmp) / "ready"
        daemon = subprocess.Popen([binary, "serve", "--lcm-url", URL, "--workers", "2", "--ready-file", str(ready)],
                                  stderr=subprocess.PIPE, text=True)
        try:
            wait_for(ready.exists, 30, "the daemon's ready file")
            hept = root / "scenes" / "heptagon.yaml"  # a long search that ends exhausted: to cancel and SIGTERM
            slide = root / "scenes" / "heptagon-slide.yaml"  # a found plan
            found_id = "heptagon-slide"
            # The same scene planned locally (no LCM): what the daemon must find.
            planned_dir = pathlib.Path(tmp) / "planned"
            r = subprocess.run([binary, "plan", str(slide), "--out", str(planned_dir), "--json"],
                               capture_output=True, text=True, timeout=180)
            planned = json.loads(r.stdout) if r.returncode == 0 else None
            if planned is None or planned["status"] != "found":
                failures.append(f"plan heptagon-slide: exit {r.returncode}: {r.stdout} {r.stderr}")
            r = subprocess.run([binary, "request", str(slide), "--lcm-url", URL, "--json", "--timeout", "120",
                                "--request-id", found_id], capture_output=True, text=True, timeout=180)
            summary = json.loads(r.stdout) if r.returncode == 0 else None
            if summary is None or summary.get("status") != "found":
                failures.append(f"request heptagon-slide: exit {r.returncode}: {r.stdout} {r.stderr}")
            else:
                if summary["request_id"] != found_id:
                    failures.append(f"request heptagon-slide: request id {summary['request_id']!r}")
                if summary["node_messages"] != summary["nodes_start_tree"] + summary["nodes_goal_tree"]:
                    failures.append(f"request heptagon-slide: {summary['node_messages']} node messages for "
                                    f"{summary['nodes_start_tree'] + summary['nodes_goal_tree']} nodes")
                if planned is not None and [summary[k] for k in ("nodes_start_tree", "nodes_goal_tree",
                                                                 "cf_transitions")] != [
                        planned["stats"][k] for k in ("nodes_start_tree", "nodes_goal_tree", "cf_transitions")]:
                    failures.append(f"request heptagon-slide: counts {summary}, regrasp plan --json: "
                                    f"{planned['stats']}")
            # request --out: the files `regrasp plan --out` writes, from what the daemon sent (apart
            # from wall_time_s), with the planner options applied and recorded; the state said once.
            def same_plan(a, b):
                x, y = (json.loads(pathlib.Path(f).read_text()) for f in (a, b))
                x["stats"]["wall_time_s"] = y["stats"]["wall_time_s"] = 0
                return x == y and (a.parent / "trajectory.csv").read_bytes() == (b.parent / "trajectory.csv").read_bytes()

            out_dir = pathlib.Path(tmp) / "requested"
            r = subprocess.run([binary, "request", str(slide), "--lcm-url", URL, "--timeout", "120",
                                "--request-id", "slide-out", "--out", str(out_dir)],
                               capture_output=True, text=True, timeout=180)
            if r.returncode != 0 or not r.stdout.startswith("request slide-out: found: the trees meet") \
                    or "found: found" in r.stdout:
                failures.append(f"request --out: exit {r.returncode}: {r.stdout} {r.stderr}")
            elif not same_plan(out_dir / "plan.json", planned_dir / "plan.json"):
                failures.append("request --out: plan.json or trajectory.csv differ from regrasp plan's")
            for args, rid in ((["--max-nodes", "2", "--spokes", "8"], "slide-small"), ([], "square-out")):
                scene = slide if args else root / "scenes" / "square.yaml"
                local, remote = pathlib.Path(tmp) / f"local-{rid}", pathlib.Path(tmp) / f"remote-{rid}"
                subprocess.run([binary, "plan", str(scene), "--out", str(local), "--time-limit", "none", *args],
                               capture_output=True, text=True, timeout=180)
                r = subprocess.run([binary, "request", str(scene), "--lcm-url", URL, "--timeout", "120",
                                    "--request-id", rid, "--out", str(remote), *args],
                                   capture_output=True, text=True, timeout=180)
                state = "budget" if args else "exhausted"
                if r.returncode != 3 or not r.stdout.startswith(f"request {rid}: {state}: ") \
                        or f"{state}: {state}" in r.stdout:
                    failures.append(f"request {rid}: exit {r.returncode}: {r.stdout!r} {r.stderr!r}")
                elif not same_plan(remote / "plan.json", local / "plan.json"):
                    failures.append(f"request {rid} --out: plan.json or trajectory.csv differ from regrasp plan's")
                elif (remote / "trajectory.csv").read_text() != "t,q0_rad,q1_rad,x,y,theta_rad\n":
                    failures.append(f"request {rid}: trajectory.csv {(remote / 'trajectory.csv').read_text()!r}")
            overrides = json.loads((pathlib.Path(tmp) / "remote-slide-small" / "plan.json").read_text())["stats"]
            if overrides.get("overrides") != {"spokes": 8, "max_nodes": 2}:
                failures.append(f"request --max-nodes 2 --spokes 8: recorded {overrides}")
            for args, needle in ((["--time-limit", "none"], "--time-limit none: not available for request"),
                                 (["--max-nodes", "0"], "--max-nodes: must be an integer in [1, 10000000], got 0")):
                r = subprocess.run([binary, "request", str(slide), "--lcm-url", URL, "--timeout", "5", *args],
                                   capture_output=True, text=True, timeout=60)
                if r.returncode != 1 or needle not in r.stderr or len(r.stderr.splitlines()) != 1:
                    failures.append(f"request {' '.join(args)}: exit {r.returncode}: {r.stderr!r}")
            # Faults.
            rng = random.Random(7)
            lc.publish("REGRASP_PLAN_REQUEST", bytes(rng.randrange(256) for _ in range(64)))
            hostile = hostile_messages(regrasp)
            for channel, data in hostile:
                lc.publish(channel, data)
            want_undecodable = 1 + len(hostile)
            wait_for(lambda: (heartbeats and heartbeats[-1].messages_undecodable >= want_undecodable) or pump(0.05),
                     30, f"a heartbeat counting {want_undecodable} undecodable messages")
            if heartbeats[-1].messages_undecodable != want_undecodable:
                failures.append(f"hostile messages: heartbeat counts {heartbeats[-1].messages_undecodable} "
                                f"undecodable, {want_undecodable} sent")
            if daemon.poll() is not None:
                failures.append(f"hostile messages: the daemon exited {daemon.returncode}")
            answered = sorted(rid for rid in statuses if rid.startswith("hostile"))
            if answered:
                failures.append(f"hostile messages: statuses published for {answered}")
            request("bad-scene", "format: regrasp.scene/1\nname: broken\n")
            st = final("bad-scene")
            if st is None or st.state != regrasp.plan_status_t.STATE_ERROR or "hand" not in st.message:
                failures.append(f"invalid scene: {st and (st.state, st.message)}")
            request("to-cancel", hept.read_text())
            wait_for(lambda: any(s.state == regrasp.plan_status_t.STATE_RUNNING
                                 for s in statuses.get("to-cancel", [])) or pump(0.05), 30, "the job to run")
            c = regrasp.cancel_t()
            c.utime = int(time.time() * 1e6)
            c.request_id = "to-cancel"
            lc.publish("REGRASP_PLAN_CANCEL", c.encode())
            st = final("to-cancel")
            # exhausted: the search ended before the cancel arrived (it takes seconds, so rarely)
            if st is None or st.state not in (regrasp.plan_status_t.STATE_CANCELLED,
                                              regrasp.plan_status_t.STATE_EXHAUSTED):
                failures.append(f"cancel: {st and (st.state, st.message)}")
            tri = (root / "scenes" / "triangle.yaml").read_text()
            for i in range(100):
                request(f"burst-{i}", tri)
            burst_end = time.monotonic() + 120
            answered = sum(final(f"burst-{i}", timeout=max(0.1, burst_end - time.monotonic())) is not None
                           for i in range(100))
            if answered != 100:
                failures.append(f"burst: {answered} of 100 requests got a final status")
            r = subprocess.run([binary, "request", str(root / "scenes" / "square.yaml"), "--lcm-url", URL,
                                "--timeout", "60"], capture_output=True, text=True, timeout=120)
            if r.returncode != 3 or "exhausted" not in r.stdout:
                failures.append(f"good request after faults: exit {r.returncode}: {r.stdout} {r.stderr}")
            # SIGTERM during a job.
            request("at-sigterm", hept.read_text())
            wait_for(lambda: any(s.state == regrasp.plan_status_t.STATE_RUNNING
                                 for s in statuses.get("at-sigterm", [])) or pump(0.05), 30, "the last job to run")
            daemon.terminate()
            rc = daemon.wait(timeout=60)
            st = final("at-sigterm", timeout=10)
            if rc != 0:
                failures.append(f"daemon exit {rc} on SIGTERM")
            if st is None or st.state not in (regrasp.plan_status_t.STATE_CANCELLED,
                                              regrasp.plan_status_t.STATE_EXHAUSTED):
                failures.append(f"SIGTERM during a job: final status {st and st.state}")
            # The logger saw everything the daemon published.
            wait_for(lambda: (logger_out / found_id / "plan.json").exists(), 30, "the logger's heptagon-slide plan")
            pump(0.5)
            logger.terminate()
            logger.wait(timeout=60)
            nodes_logged = {}
            for event in lcm.EventLog(str(logger_out / "engine.lcmlog"), "r"):
                if event.channel == "REGRASP_PLAN_NODE":
                    rid = regrasp.plan_node_t.decode(event.data).request_id
                    nodes_logged[rid] = nodes_logged.get(rid, 0) + 1
            checked = 0
            for rid, sts in statuses.items():
                done = [st for st in sts if st.state in (regrasp.plan_status_t.STATE_FOUND,
                                                         regrasp.plan_status_t.STATE_EXHAUSTED)]
                if not done:
                    continue
                checked += 1
                want = done[-1].nodes_start_tree + done[-1].nodes_goal_tree
                if nodes_logged.get(rid, 0) != want:
                    failures.append(f"logger: {rid}: {nodes_logged.get(rid, 0)} node messages logged, {want} published")
            if checked < 20:
                failures.append(f"logger: only {checked} finished requests to compare")
            logged_text = (logger_out / found_id / "plan.json").read_text()
            logged_plan = json.loads(logged_text)
            if logged_plan["status"] != "found" or not logged_plan["trajectory"]:
                failures.append(f"logger: heptagon-slide plan.json status {logged_plan['status']}")
            elif planned is not None:
                if len(logged_plan["trajectory"]) != planned["samples"]:
                    failures.append(f"logger: heptagon-slide plan.json has {len(logged_plan['trajectory'])} "
                                    f"samples, regrasp plan --json {planned['samples']}")
                def no_wall_time(text):
                    return re.sub(r'"wall_time_s": [^,\n}]+', '"wall_time_s": X', text)

                def no_method(text):  # the LCM messages do not carry stats.method: "" when filed
                    return re.sub(r'"method": "[a-z]*"', '"method": ""', text)
                if logged_plan["stats"]["method"] != "":
                    failures.append(f"logger: stats.method {logged_plan['stats']['method']!r}, expected \"\" "
                                    "(not carried over LCM)")
                if no_wall_time(logged_text) != no_method(no_wall_time((planned_dir / "plan.json").read_text())):
                    failures.append("logger: heptagon-slide plan.json differs from regrasp plan's "
                                    "apart from wall_time_s and stats.method")
            # regrasp-plot draws every figure from the logger's log.
            plots = pathlib.Path(tmp) / "plots"
            r = subprocess.run([str(pathlib.Path(binary).parent / "regrasp-plot"), str(logger_out / "engine.lcmlog"),
                                "--scene", str(slide), "--request-id", found_id, "--out", str(plots)],
                               capture_output=True, text=True, timeout=300)
            figures = ["frames", "forces", "torque", "joints", "object", "trees"]
            missing = [f"{f}.{ext}" for f in figures for ext in ("png", "svg") if not (plots / f"{f}.{ext}").exists()]
            if r.returncode != 0 or missing:
                failures.append(f"regrasp-plot on the logger's log: exit {r.returncode}, missing {missing}: {r.stderr}")
        finally:
            for proc in (daemon, logger):
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
    for f in failures:
        print("FAIL:", f)
    print(f"daemon checks: {len(failures)} failures")
    return 1 if failures else 0


def main():
    if "--inside" in sys.argv:
        args = [a for a in sys.argv[1:] if a != "--inside"]
        return inside(args[0], pathlib.Path(args[1]), args[2])
    return outside([pathlib.Path(__file__).resolve(), *sys.argv[1:]])


if __name__ == "__main__":
    sys.exit(main())
