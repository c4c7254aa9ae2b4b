"""regrasp-plot: draws a regrasp plan from an LCM log (or live from LCM) as the thesis' ch. 5 figures.

Usage:
  regrasp-plot LOG.lcmlog --out DIR [--scene SCENE.yaml] [--request-id ID] [--format png,svg]
  regrasp-plot LOG.lcmlog --out DIR --animate [--stride N] [--scene SCENE.yaml] [--request-id ID]
  regrasp-plot --live URL --out DIR [--scene SCENE.yaml] [--request-id ID] [--every N] [--timeout S]
  regrasp-plot atlas|scaling|batch|evolve|study ...   (other figure families; see regrasp-plot FAMILY --help)

Input: regrasp.plan_node_t (REGRASP_PLAN_NODE), regrasp.trajectory_t (REGRASP_PLAN_TRAJECTORY) and
regrasp.plan_status_t (REGRASP_PLAN_STATUS), each channel name optionally followed by
_<--channel-suffix>; a regrasp.plan_request_t (REGRASP_PLAN_REQUEST) gives a request's scene
(below). Every other channel (LCM_SELF_TEST, cancels, heartbeats, ...) is ignored and counted, and
so are messages of other request ids: the plot is of --request-id, by default the request id of
the last plan message in the log (in live mode, of the first one seen). The scene
gives the geometry (tools/geometry_model.py); the log gives joints, poses, contacts and forces. The
scene is --scene when given, else the scene_yaml of the log's regrasp.plan_request_t
(REGRASP_PLAN_REQUEST) with the request's id: `regrasp plan` writes one into every plan.lcmlog, and a
logger records the requests clients send to the daemon (in live mode, the request must be heard).

Figures written into DIR, each as every --format (png and svg by default):
  frames   hand and object at evenly spaced samples, with contact force arrows (thesis Fig. 5.2)
  forces   contact force history per object feature (Fig. 5.3): one panel per object vertex that is
           ever in contact, plotting the total (scalar sum) of the force magnitudes of the
           vertex_edge contacts at that vertex. An edge_vertex contact (a hand vertex on an object
           edge) pushes at a point inside the edge, not at a vertex, so it is NOT attributed to
           either end vertex: it gets its own "edge e<k>" panel. Vertex and edge panels together
           sum to the total contact force of the sample.
  torque   net torque about the object's centre of gravity from the contact forces (Fig. 5.4),
           drawn together with each hand polygon's share so that its ~0 shows at the true scale,
           and |net| on a log axis against a 1e-6 tolerance
  joints   joint angles against time, with the scene's joint limits (Fig. 5.5)
  object   object pose x, y, theta against time (Fig. 5.6)
  trees    the start and goal CF trees by breadth-first row, the found path highlighted, nodes
           coloured by grasp condition
A log with nodes but no trajectory (no plan found) gives the trees only.
With --animate, DIR gets instead the animated plan: plan.html (one self-contained page, the
trajectory's frames as inline SVG with a slider and a play button; every --stride-th sample, the
last included) and plan-still.svg (its middle frame); a request without a trajectory is an error. A plain-text summary goes
to stdout. Bad input gives one line "regrasp-plot: error: ..." on stderr and exit status 1.

This module is the command line: the option parser (Parser: one stderr line for a bad option),
plot_log() for the plan figures, run_main() that turns errors into that line and an exit status,
and main(), which hands atlas, scaling, evolve and study to their own modules (FAMILIES). The
numbers behind the figures come from series.trajectory_series() and series.tree_layout(), which
the tests check independently (tests/tools/regrasp_plot_test.py).
"""
import argparse
import os
import sys

from .errors import PROG, PlotError, one_line
from .figures import make_out_dir, parse_formats, render
from .animation import picked_samples, write_animation
from .live import run_live
from .logs import STATE_NAMES, check_consistency, lcm_types, read_log, scene_of_request
from .report import summary
from .scene import Scene

TOOLS_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # tools/, above this package


class Parser(argparse.ArgumentParser):
    """argparse, with a bad option reported as PlotError (the one stderr line) instead of
    argparse's usage text and exit status 2."""

    def error(self, message):  # one stderr line, like every other bad input
        raise PlotError(f"{one_line(message)} (see --help)")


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
        print(f"{PROG}: error: {one_line(e)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{PROG}: error: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # stdout closed early (`regrasp-plot ... | head`): not an error
        # Python would report the pipe again when it flushes stdout at exit.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception as e:  # a bug must still end in one line, not a traceback
        print(f"{PROG}: error: internal error: {type(e).__name__}: {one_line(e)}", file=sys.stderr)
        return 1


def family_parser(family, module_doc, dest, metavar, help, epilog=False):
    """The parser of one figure family of a module of families (plot_batch.py, plot_reach.py):
    prog "regrasp-plot FAMILY", the description from the first paragraph of module_doc (after its
    "name: "), with epilog its middle paragraphs (the usage and the last one left out); then the
    family's one input argument and the output options."""
    doc = module_doc.split("\n\n")
    p = Parser(prog=f"{PROG} {family}", description=doc[0].split(": ", 1)[1],
               epilog="\n\n".join(doc[2:-1]) if epilog else None,
               formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument(dest, metavar=metavar, help=help)
    add_output_options(p)
    return p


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


def build_parser():
    """The parser of the plan figures command; its help is this module's docstring (the first
    paragraph the description, the usage and the last paragraph left out)."""
    doc = __doc__.split("\n\n")
    p = Parser(prog=PROG, description=doc[0].split(": ", 1)[1], formatter_class=argparse.RawDescriptionHelpFormatter,
               epilog="\n\n".join(doc[2:-1]))
    p.add_argument("log", nargs="?", metavar="LOG.lcmlog", help="LCM log written by regrasp plan/serve/logger")
    p.add_argument("--scene", metavar="SCENE.yaml",
                   help="the scene file (gives the geometry; default: the scene of the log's request)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing)")
    p.add_argument("--request-id", metavar="ID", help="plot this request (default: the last one in the log)")
    p.add_argument("--format", default="png,svg", metavar="png,svg", help="comma-separated formats (default png,svg)")
    p.add_argument("--animate", action="store_true", help="write DIR/plan.html (the animated plan) and "
                   "DIR/plan-still.svg instead of the figures")
    p.add_argument("--stride", type=int, default=1, metavar="N", help="--animate: draw every N-th sample (default 1)")
    p.add_argument("--frames", type=int, default=8, metavar="N", help="motion frames to draw (default 8)")
    p.add_argument("--channel-suffix", default="", metavar="SUFFIX",
                   help="read channels REGRASP_PLAN_*_SUFFIX, as regrasp --channel-suffix publishes them")
    p.add_argument("--live", metavar="URL", help="subscribe with lcm.LCM(URL) instead of reading LOG; "
                   "exit on the followed request's final status")
    p.add_argument("--every", type=int, default=100, metavar="N", help="--live: redraw the trees every N new nodes")
    p.add_argument("--timeout", type=float, metavar="S", help="--live: give up after S seconds (exit 1)")
    return p


def plot_log(argv):
    """The plan figures of one request, from LOG.lcmlog or --live URL; returns the exit code."""
    args = build_parser().parse_args(argv)
    if (args.log is None) == (args.live is None):
        raise PlotError("give either LOG.lcmlog or --live URL")
    if args.frames < 2:
        raise PlotError(f"--frames {args.frames}: at least 2")
    if args.every < 1:
        raise PlotError(f"--every {args.every}: at least 1")
    if args.stride < 1:
        raise PlotError(f"--stride {args.stride}: at least 1")
    if args.animate and args.live is not None:
        raise PlotError("--animate reads a LOG.lcmlog, not --live")
    formats = parse_formats(args.format)
    scene = Scene(args.scene) if args.scene is not None else None
    if args.live is not None:
        lcm_types()
        make_out_dir(args.out)
        return run_live(args, scene, formats)
    collector = read_log(args.log, args.request_id, args.channel_suffix)
    req = collector.selected()
    if scene is None:
        scene = scene_of_request(collector, req, args.log)
    if args.animate:
        check_consistency(req, scene)
        make_out_dir(args.out)
        paths = write_animation(req, scene, args.out, args.stride)
        frames = len(picked_samples(len(req.trajectory.samples), args.stride))
        print(f"request {req.request_id} (geometry from {scene.path}): {frames} frames of "
              f"{len(req.trajectory.samples)} samples; wrote {', '.join(str(p) for p in paths)}")
        return 0
    if not req.nodes and req.trajectory is None:
        why = f" (status {STATE_NAMES.get(req.status.state, req.status.state)}: {one_line(req.status.message)})" \
            if req.status is not None else ""
        raise PlotError(f"{args.log}: request {req.request_id!r} has no plan nodes and no trajectory{why}")
    make_out_dir(args.out)
    paths, series = render(req, scene, args.out, formats, args.frames)
    print(summary(collector, req, scene, series, paths, args.out))
    return 0


# Other figure families, each in its own module (tools/<module>.py) with main(argv) taking the
# whole argument list, the family name first: `regrasp-plot atlas DIR ...`.
FAMILIES = {"atlas": "plot_batch", "scaling": "plot_batch", "batch": "plot_batch", "evolve": "plot_reach", "study": "plot_reach"}


def project_version():
    """The project version, `project(regrasp VERSION x.y.z ...)` of the CMakeLists.txt above
    tools/ (the version `regrasp --version` starts with); "unknown" where that file is not."""
    import re
    try:
        with open(os.path.join(os.path.dirname(TOOLS_DIR), "CMakeLists.txt"), encoding="utf-8") as f:
            m = re.search(r"^project\(regrasp VERSION ([0-9][0-9.]*)", f.read(), re.MULTILINE)
    except OSError:
        m = None
    return m.group(1) if m else "unknown"


def main(argv=None):
    """regrasp-plot's main: argv (None: the command line) without the program name; returns the
    exit status. A figure family's name first hands the whole argv to that family's module;
    `--version` alone prints "regrasp-plot <project version>"."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv == ["--version"]:
        print(f"{PROG} {project_version()}")
        return 0
    if argv and argv[0] in FAMILIES:
        import importlib
        sys.path.insert(0, TOOLS_DIR)
        return importlib.import_module(FAMILIES[argv[0]]).main(argv)
    return run_main(lambda: plot_log(argv))
