"""Pieces shared by the plotting tools. tools/regrasp_plot.py (plots an LCM log) and its figure
families (tools/plot_batch.py, tools/plot_reach.py) parse their options and end the same way
(_Parser, add_output_options, run_main, family_main: one stderr line per error).
tools/plot_plan.py (plots plan.json) and tools/regrasp_plot.py draw one motion frame with the
hand, the object and the contact forces, and choose which trajectory samples to draw as frames,
the same way.

Geometry comes only from the scene file and a sample's joints and object pose, through
tools/geometry_model.py, so a picture shows exactly what the plan says. Conventions as in
docs/formats.md: W frame, scene length unit, radians, forces in units of |g_ext|.
"""
import argparse
import pathlib
import os
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from geometry_model import hand_polygons_world, transform  # noqa: E402

PALM_COLOR = "0.55"
LINK_COLOR = "0.75"
HAND_EDGE_COLOR = "0.2"
OBJECT_COLOR = "#7fb3d5"
OBJECT_EDGE_COLOR = "#1b4f72"
CONTACT_COLOR = "#c0392b"
# Length of a force arrow per unit of force (|g_ext| = 1), in scene length units.
FORCE_ARROW_SCALE = 12.0
PROG = "regrasp-plot"


class PlotError(Exception):
    """Bad input: the message becomes the one stderr line."""


def _one_line(text):
    return " ".join(str(text).split())


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one stderr line, like every other bad input
        raise PlotError(f"{_one_line(message)} (see --help)")


def add_output_options(parser):
    """--out OUT (required) and --format, as every figure family takes them."""
    parser.add_argument("--out", required=True, metavar="OUT", help="output directory (created if missing)")
    parser.add_argument("--format", default="png,svg", metavar="png,svg", help="comma-separated formats (default png,svg)")


def run_main(body):
    """Runs body() and returns its exit code, the way every regrasp-plot command ends: bad input
    (PlotError) as the one stderr line "regrasp-plot: error: <message>" and exit 1, Ctrl-C as exit
    130, and any other exception (a bug) still as one line, "internal error: <type>: ...", exit 1."""
    try:
        return body()
    except PlotError as e:
        print(f"{PROG}: error: {_one_line(e)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{PROG}: error: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # stdout closed early (`regrasp-plot ... | head`): not an error
        # Python would report the pipe again when it flushes stdout at exit.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception as e:  # a bug must still end in one line, not a traceback
        print(f"{PROG}: error: internal error: {type(e).__name__}: {_one_line(e)}", file=sys.stderr)
        return 1


def family_main(argv, runners, build_parser):
    """main() of a module of figure families (plot_batch.py, plot_reach.py): argv (None: the
    command line) starts with a family name, one of the keys of runners; the rest is parsed by
    build_parser(family) and handed to runners[family](args), which returns the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)

    def body():
        if not argv or argv[0] not in runners:
            names = " or ".join(f"'{name}'" for name in runners)
            raise PlotError(f"expected {names} first (see --help)")
        family = argv[0]
        return runners[family](build_parser(family).parse_args(argv[1:]))
    return run_main(body)


def pick_frames(num_samples, frames):
    """Indices of `frames` (at least 2) samples spread evenly over 0..num_samples-1, first and last
    included, sorted and without repeats."""
    frames = max(2, frames)
    return sorted({round(i * (num_samples - 1) / (frames - 1)) for i in range(frames)})


def frame_polygons(hand, outline, joints, pose):
    """World vertices of the hand polygons (palm first) and of the object for one sample;
    pose is the object's (x, y, theta_rad) X_WO."""
    x, y, theta = pose
    return hand_polygons_world(hand, joints), transform(x, y, theta, outline)


def draw_frame(ax, hand, outline, joints, pose, contacts, title, xlim, ylim,
               arrow_scale=FORCE_ARROW_SCALE, title_size=8, label_vertices=False):
    """Draws one motion frame on ax: hand polygons (palm darker), the object at pose (x, y,
    theta_rad), a dot at every contact and an arrow along each contact normal (into the object)
    whose length is arrow_scale times its force. contacts: iterable of (point_W, normal_W, force).
    label_vertices writes each object vertex's index (v0, v1, ...) just inside the object.
    Axes are equal-aspect, limited to xlim and ylim, and hidden."""
    hand_w, obj = frame_polygons(hand, outline, joints, pose)
    for j, poly in enumerate(hand_w):
        ax.fill(poly[:, 0], poly[:, 1], color=PALM_COLOR if j == 0 else LINK_COLOR,
                ec=HAND_EDGE_COLOR, lw=0.6)
    ax.fill(obj[:, 0], obj[:, 1], color=OBJECT_COLOR, ec=OBJECT_EDGE_COLOR, lw=0.8)
    if label_vertices:
        centre = np.array(pose[:2], dtype=float)
        for k, v in enumerate(obj):
            at = centre + 0.72 * (v - centre)
            ax.text(at[0], at[1], f"v{k}", fontsize=7, ha="center", va="center", color=OBJECT_EDGE_COLOR)
    for point, normal, force in contacts:
        px, py = point
        nx, ny = normal
        ax.plot(px, py, "o", ms=2.5, color=CONTACT_COLOR)
        if force > 1e-9:
            length = arrow_scale * force
            ax.arrow(px, py, length * nx, length * ny, width=0.4, color=CONTACT_COLOR,
                     length_includes_head=True)
    ax.set_title(title, fontsize=title_size)
    ax.set_aspect("equal")
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.axis("off")


def frames_extent(hand, outline, frames, arrow_scale=FORCE_ARROW_SCALE, margin=0.05):
    """Axis limits ((xmin, xmax), (ymin, ymax)) that hold every hand polygon, the object and every
    force arrow of frames, an iterable of (joints, pose, contacts) as draw_frame takes them, plus
    a margin (fraction of the larger side)."""
    pts = []
    for joints, pose, contacts in frames:
        hand_w, obj = frame_polygons(hand, outline, joints, pose)
        pts.extend(hand_w)
        pts.append(obj)
        for point, normal, force in contacts:
            p = np.asarray(point, dtype=float)
            pts.append(np.array([p, p + arrow_scale * force * np.asarray(normal, dtype=float)]))
    pts = np.vstack(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = margin * float(max(hi - lo))
    return (lo[0] - pad, hi[0] + pad), (lo[1] - pad, hi[1] + pad)
