"""Live mode (regrasp-plot --live URL): follows one request on the LCM bus, redrawing its CF
trees as nodes arrive and every figure on its final status.
"""
import os
import sys
import tempfile
import time

from .errors import PROG, PlotError, one_line
from .figures import plot_trees, render
from .logs import FINAL_STATES, Channels, Collector, check_consistency, scene_of_request
from .report import summary


def run_live(args, scene, formats):
    """Subscribes with lcm.LCM(URL) and follows one request (--request-id, else the first one
    seen): redraws the trees every --every new nodes and all figures on its final status, then
    exits. A receiver thread only queues the raw messages, so drawing does not hold up the
    socket (UDP multicast still drops messages under load; the summary counts what arrived
    against what the status reports). scene: the --scene Scene, or None to take the scene from the
    followed request's plan_request_t heard on the bus (PlotError at the end when none was).
    Returns the exit status."""
    import queue
    import threading

    import lcm

    # liblcm prints its own complaint about a bad URL on fd 2; fold it into the one error line.
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as captured:
        os.dup2(captured.fileno(), 2)
        try:
            lc = lcm.LCM(args.live)
            failure = None
        except (OSError, RuntimeError, ValueError) as e:
            failure = one_line(e)
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        captured.seek(0)
        said = one_line(captured.read().decode(errors="replace"))
    if failure is not None:
        raise PlotError(f"--live {args.live}: cannot open LCM: {failure}" + (f" ({said})" if said else ""))
    if said:
        print(f"liblcm: {said}", file=sys.stderr)
    collector = Collector(Channels(args.channel_suffix), args.request_id)
    inbox = queue.Queue()
    provider_stopped = object()  # queued once the provider ends (a file:// log at its end)
    channels = collector.channels
    for ch in (channels.node, channels.trajectory, channels.status, channels.request):
        lc.subscribe(ch, lambda channel, data: inbox.put((channel, data)))
    stop = threading.Event()

    def receive():
        while not stop.is_set():
            try:
                lc.handle_timeout(100)
            except OSError:
                inbox.put(provider_stopped)
                return

    receiver = threading.Thread(target=receive, name="lcm-receive", daemon=True)
    receiver.start()
    followed = args.request_id
    drawn_nodes = 0
    deadline = None if args.timeout is None else time.monotonic() + args.timeout
    print(f"listening on {args.live} ({channels.node}, {channels.trajectory}, {channels.status})"
          + (f" for request {followed}" if followed else ""), flush=True)
    ended = None
    try:
        while ended is None:
            try:
                batch = [inbox.get(timeout=0.2)]
            except queue.Empty:
                batch = []
            while True:
                try:
                    batch.append(inbox.get_nowait())
                except queue.Empty:
                    break
            for item in batch:
                if item is provider_stopped:
                    ended = "the LCM provider stopped (end of a file:// log?)"
                    break
                kind, req = collector.add(*item)
                if req is None:
                    continue
                if followed is None:
                    followed = req.request_id
                    collector.wanted = followed
                    print(f"following request {followed}", flush=True)
                if req.request_id != followed:
                    continue
                if kind == "status" and req.status.state in FINAL_STATES:
                    ended = "final status"
                    break
                if kind == "node" and len(req.nodes) - drawn_nodes >= args.every:
                    if scene is not None:
                        check_consistency(req, scene)
                    plot_trees(req, args.out, formats, scene.name if scene is not None else "")
                    drawn_nodes = len(req.nodes)
                    print(f"  {drawn_nodes} nodes: redrew trees", flush=True)
            if ended is None and deadline is not None and time.monotonic() >= deadline:
                ended = f"no final status within --timeout {args.timeout:g} s"
    finally:
        stop.set()
        receiver.join(timeout=1.0)
    if followed is None or followed not in collector.requests:
        raise PlotError(f"--live {args.live}: no regrasp messages ({ended})")
    req = collector.requests[followed]
    if scene is None:  # no --scene: the request heard on the bus names it
        scene = scene_of_request(collector, req, f"--live {args.live}")
    paths, series = render(req, scene, args.out, formats, args.frames)
    print(summary(collector, req, scene, series, paths, args.out))
    if ended != "final status":
        print(f"{PROG}: error: --live: stopped before the final status of request {followed} "
              f"({ended}); drew what arrived", file=sys.stderr)
        return 1
    return 0
