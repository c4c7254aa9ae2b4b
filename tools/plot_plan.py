#!/usr/bin/env python3
"""Draws a regrasp plan: snapshots of hand and object along the trajectory, and the joint angles
and object rotation against time.

Usage: plot_plan.py SCENE.yaml PLAN.json OUT.png [--frames N]

Geometry comes from the scene file and each sample's joints and object pose
(tools/geometry_model.py), so the picture shows exactly what plan.json says. A frame is
drawn and the frames are picked as regrasp-plot does it, by the plotting package
(tools/plotting/: figures.draw_frame, series.pick_frames).
"""
import argparse
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from plotting.errors import PlotError  # noqa: E402
from plotting.figures import draw_frame  # noqa: E402
from plotting.logs import load_json  # noqa: E402
from plotting.scene import Scene  # noqa: E402
from plotting.series import pick_frames  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene")
    parser.add_argument("plan")
    parser.add_argument("out")
    parser.add_argument("--frames", type=int, default=8)
    args = parser.parse_args()
    try:
        scene = Scene(args.scene)
        plan = load_json(args.plan, "a regrasp plan")
        if not isinstance(plan, dict) or plan.get("format") != "regrasp.plan/1":
            raise PlotError(f"{args.plan}: not a regrasp plan (no \"format\": \"regrasp.plan/1\")")
    except PlotError as e:
        print(f"plot_plan: error: {e}", file=sys.stderr)
        return 1
    samples = plan.get("trajectory") or []
    if not samples:
        print(f"plot_plan: error: {args.plan}: no trajectory (status {plan.get('status')})", file=sys.stderr)
        return 1
    picks = pick_frames(len(samples), args.frames)
    outline = scene.outline
    fig = plt.figure(figsize=(3.0 * len(picks) / 2, 8.5))
    cols = (len(picks) + 1) // 2
    for k, i in enumerate(picks):
        ax = fig.add_subplot(3, cols, k + 1)
        s = samples[i]
        o = s["object"]
        draw_frame(ax, scene.hand, outline, s["joints_rad"], (o["x"], o["y"], o["theta_rad"]),
                   [(c["point"], c["normal"], c["force"]) for c in s["contacts"]],
                   f"t = {s['t']:.2f} s\n{s['grasp'].replace('_', ' ')}", (-70, 70), (-12, 70))
    ax = fig.add_subplot(3, 1, 3)
    t = [s["t"] for s in samples]
    names = [f["name"] for f in scene.hand["fingers"]]
    for k in range(len(samples[0]["joints_rad"])):
        label = names[k] if k < len(names) and len(names) == len(samples[0]["joints_rad"]) else f"joint {k}"
        ax.plot(t, [math.degrees(s["joints_rad"][k]) for s in samples], label=f"{label} joint (deg)")
    theta = np.degrees(np.unwrap([s["object"]["theta_rad"] for s in samples]))
    ax.plot(t, theta, "--", label="object theta (deg, unwrapped)")
    ax.set_xlabel("t (s)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    st = plan["stats"]
    fig.suptitle(f"{plan['scene']}: {plan['status']}, {st['cf_transitions']} CF transitions, "
                 f"{len(samples)} samples", fontsize=10)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
