"""Drawing with matplotlib (the Agg backend): one motion frame (draw_frame, shared with
tools/plot_plan.py), the six figures of a plan (thesis ch. 5; render() writes them all) and the
saving every figure family uses (save, parse_formats, make_out_dir).

Figures of a request, each written as every format:
  frames   hand and object at evenly spaced samples, with contact force arrows (Fig. 5.2)
  forces   contact force history per object vertex, and per object edge for edge_vertex
           contacts (Fig. 5.3)
  torque   net torque about the object's centre of gravity and each hand polygon's share (Fig. 5.4)
  joints   joint angles against time with the scene's joint limits (Fig. 5.5)
  object   object pose x, y, theta against time (Fig. 5.6)
  trees    the start and goal CF trees by breadth-first row, the found path highlighted
The same input gives the same files: SVGs are written with a fixed hash salt and no date.
"""
import collections
import math
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
import numpy as np  # noqa: E402

from .errors import PlotError, one_line  # noqa: E402
from .logs import STATE_NAMES, TREE_NAMES, check_consistency  # noqa: E402
from .scene import FORCE_ARROW_SCALE, frame_polygons, frames_extent  # noqa: E402
from .series import TORQUE_TOLERANCE, pick_frames, trajectory_series, tree_layout  # noqa: E402

FIGURES = ("frames", "forces", "torque", "joints", "object", "trees")
FORMATS = ("png", "svg")

PALM_COLOR = "0.55"
LINK_COLOR = "0.75"
HAND_EDGE_COLOR = "0.2"
OBJECT_COLOR = "#7fb3d5"
OBJECT_EDGE_COLOR = "#1b4f72"
CONTACT_COLOR = "#c0392b"
GRASP_NAMES = {0: "form closure", 1: "force closure", 2: "unstable"}
GRASP_COLORS = {0: "#2471a3", 1: "#27ae60", 2: "#cb4335"}
PATH_COLOR = "#e67e22"

matplotlib.rcParams["svg.hashsalt"] = "regrasp-plot"  # the same input gives the same SVG


# ---------------------------------------------------------------------------------------------
# Saving


def save(fig, out_dir, name, formats):
    """Writes fig as out_dir/name.<format> for every format (SVG without a date) and closes it;
    returns the paths written."""
    paths = []
    for fmt in formats:
        path = pathlib.Path(out_dir) / f"{name}.{fmt}"
        fig.savefig(path, dpi=120, metadata={"Date": None} if fmt == "svg" else None)
        paths.append(path)
    plt.close(fig)
    return paths


def parse_formats(text):
    """The formats of a --format value (comma-separated, any case, repeats dropped); PlotError
    for an empty list or a format not in FORMATS."""
    formats = [f.strip().lower() for f in text.split(",") if f.strip()]
    bad = [f for f in formats if f not in FORMATS]
    if not formats or bad:
        raise PlotError(f"--format {text!r}: choose from {','.join(FORMATS)} (comma-separated)")
    return list(dict.fromkeys(formats))


def make_out_dir(out):
    """Creates the output directory out (and its parents) unless it exists; PlotError if it
    cannot."""
    try:
        pathlib.Path(out).mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise PlotError(f"cannot create output directory {out}: {one_line(e.strerror or e)}") from None


# ---------------------------------------------------------------------------------------------
# One motion frame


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


# ---------------------------------------------------------------------------------------------
# The figures of a request


def _grasp_strip(ax, t, grasp):
    """A thin strip under a time plot: the grasp condition of each sample as coloured spans (each
    sample's span runs half-way to its neighbours), with a legend of the conditions present."""
    if len(t) >= 2:
        edges = np.concatenate([[t[0]], (t[1:] + t[:-1]) / 2, [t[-1]]])
    else:
        edges = np.array([t[0] - 0.5, t[0] + 0.5]) if len(t) else np.zeros(2)
    i = 0
    while i < len(t):
        j = i
        while j + 1 < len(t) and grasp[j + 1] == grasp[i]:
            j += 1
        ax.axvspan(edges[i], edges[j + 1], color=GRASP_COLORS.get(int(grasp[i]), "0.5"), lw=0)
        i = j + 1
    ax.set_yticks([])
    ax.set_ylabel("grasp", rotation=0, ha="right", va="center", fontsize=9)
    present = sorted(set(int(g) for g in grasp))
    ax.legend(handles=[Patch(color=GRASP_COLORS[g], label=GRASP_NAMES[g]) for g in present if g in GRASP_COLORS],
              loc="upper left", bbox_to_anchor=(1.005, 1.4), fontsize=8, frameon=False, title="grasp condition",
              title_fontsize=8)


def _title(req, scene_name):
    state = STATE_NAMES.get(req.status.state, str(req.status.state)) if req.status else "no status"
    name = scene_name or req.request_id
    return f"{name}: {state}" if name == req.request_id else f"{name} (request {req.request_id}): {state}"


def plot_frames(scene, traj, req, out_dir, formats, frames=8):
    samples = traj.samples
    picks = pick_frames(len(samples), frames)

    def frame(s):
        return (list(s.joints_rad), (s.X_WO.x, s.X_WO.y, s.X_WO.theta_rad),
                [(tuple(c.p_WC), tuple(c.n_C_W), c.force) for c in s.contacts])

    xlim, ylim = frames_extent(scene.hand, scene.outline, [frame(samples[i]) for i in picks])
    cols = min(4, len(picks))
    nrows = math.ceil(len(picks) / cols)
    aspect = (ylim[1] - ylim[0]) / (xlim[1] - xlim[0])
    fig, axes = plt.subplots(nrows, cols, figsize=(3.2 * cols, 3.2 * cols * aspect * nrows / cols + 1.3),
                             squeeze=False)
    for ax in axes.flat[len(picks):]:
        ax.axis("off")
    for ax, i in zip(axes.flat, picks):
        s = samples[i]
        joints, pose, contacts = frame(s)
        draw_frame(ax, scene.hand, scene.outline, joints, pose, contacts,
                   f"sample {i}, t = {s.t_s:.2f} s\n{GRASP_NAMES.get(s.grasp, '?')}, {s.num_contacts} contacts",
                   xlim, ylim, title_size=9, label_vertices=(i == picks[0]))
    fig.suptitle(f"Frames of the motion: {_title(req, traj.scene)}\n"
                 f"grey: palm and links; blue: object (vertex numbers in the first frame); red arrows: "
                 f"contact forces ({FORCE_ARROW_SCALE:g} length units per |g_ext|)", fontsize=10)
    fig.tight_layout()
    return save(fig, out_dir, "frames", formats)


def plot_forces(series, traj, req, out_dir, formats):
    t = series["t_s"]
    panels = [("vertex", v) for v in range(series["vertex_force"].shape[1]) if series["vertex_contact"][:, v].any()]
    panels += [("edge", e) for e in range(series["edge_force"].shape[1]) if series["edge_contact"][:, e].any()]
    never = [v for v in range(series["vertex_force"].shape[1]) if not series["vertex_contact"][:, v].any()]
    top = max(1e-12, float(max(series["vertex_force"].max(initial=0), series["edge_force"].max(initial=0))))
    fig, axes = plt.subplots(max(1, len(panels)), 1, sharex=True, squeeze=False,
                             figsize=(9, 1.25 * max(1, len(panels)) + 1.6))
    axes = axes[:, 0]
    colors = plt.get_cmap("tab10")
    for ax, (kind, k) in zip(axes, panels):
        force = series[f"{kind}_force"][:, k]
        touch = series[f"{kind}_contact"][:, k]
        shown = np.where(touch, force, np.nan)
        color = colors(k % 10)
        ax.plot(t, shown, color=color, lw=1.4, ls="-" if kind == "vertex" else "--", marker="o", ms=2)
        ax.fill_between(t, 0, shown, where=touch, color=color, alpha=0.18, lw=0)
        ax.set_ylim(-0.05 * top, 1.12 * top)
        ax.set_ylabel(f"v{k}" if kind == "vertex" else f"edge e{k}", rotation=0, ha="right", va="center",
                      fontsize=10)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
    if not panels:
        axes[0].text(0.5, 0.5, "no contacts in the trajectory", ha="center", va="center",
                     transform=axes[0].transAxes)
    axes[-1].set_xlabel("t (s)")
    fig.supylabel("contact force (units of |g_ext|)", fontsize=10)
    note = "line, dots (samples) and shading: in contact; a gap: not in contact"
    if never:
        note += "; never in contact: " + ", ".join(f"v{v}" for v in never)
    if any(kind == "edge" for kind, _ in panels):
        note += "; dashed 'edge' panels: a hand vertex pushing inside that object edge"
    fig.suptitle(f"Contact force per object vertex: {_title(req, traj.scene)}\n{note}", fontsize=10)
    fig.tight_layout()
    return save(fig, out_dir, "forces", formats)


def plot_torque(series, scene, traj, req, out_dir, formats):
    t = series["t_s"]
    net = series["torque"]
    tol = TORQUE_TOLERANCE * scene.radius * scene.g_norm
    fig, (ax, ax2) = plt.subplots(2, 1, sharex=True, figsize=(11, 6.4), height_ratios=[3, 2])
    for poly, tau in sorted(series["torque_by_polygon"].items()):
        name = scene.polygon_names[poly] if poly < len(scene.polygon_names) else f"hand polygon {poly}"
        ax.plot(t, tau, lw=1.0, alpha=0.85, label=f"from {name} contacts")
    ax.plot(t, net, color="black", lw=2.2, label="net torque (sum)")
    ax.axhline(0, color="0.4", lw=0.6)
    ax.set_ylabel("torque about the CoG\n(|g_ext| x length unit)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1), frameon=False)
    ax.grid(alpha=0.3)
    ax.set_title("contributions and net, on one linear scale", fontsize=9)
    floor = 1e-18 * max(1.0, scene.radius * scene.g_norm)
    ax2.semilogy(t, np.maximum(np.abs(net), floor), color="black", lw=1.2, label="|net torque|")
    ax2.semilogy(t, np.maximum(series["torque_scale"], floor), color="0.55", lw=1.0, ls=":",
                 label="sum of |each contact's torque|")
    ax2.axhline(tol, color="#cb4335", ls="--", lw=1.0,
                label=f"tolerance:\n{TORQUE_TOLERANCE:g} x object radius x |g_ext|\n= {tol:.2g}")
    ax2.set_ylabel("|torque| (log scale)")
    ax2.set_xlabel("t (s)")
    ax2.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1), frameon=False)
    ax2.grid(alpha=0.3, which="both")
    worst = float(np.max(np.abs(net))) if len(net) else 0.0
    fig.suptitle(f"Net torque on the object about its centre of gravity: {_title(req, traj.scene)}\n"
                 f"max |net| = {worst:.2g} (equilibrium: ~0; g_ext acts at the CoG and adds no torque)",
                 fontsize=10)
    fig.tight_layout()
    return save(fig, out_dir, "torque", formats)


def plot_joints(series, scene, traj, req, out_dir, formats):
    t = series["t_s"]
    q = np.degrees(series["joints_rad"])
    fig, (ax, strip) = plt.subplots(2, 1, sharex=True, figsize=(11, 5.2), height_ratios=[10, 0.6])
    colors = plt.get_cmap("tab10")
    for k in range(q.shape[1]):
        name = scene.joint_names[k] if k < len(scene.joint_names) else f"joint {k}"
        ax.plot(t, q[:, k], color=colors(k % 10), lw=1.6, label=name)
        limits = scene.joint_limits_deg[k] if k < len(scene.joint_limits_deg) else None
        if limits:
            for v in limits:
                ax.axhline(v, color=colors(k % 10), ls="--", lw=0.8, alpha=0.7)
    handles, _ = ax.get_legend_handles_labels()
    handles.append(Line2D([], [], color="0.3", ls="--", lw=0.8, label="joint limits (same colour)"))
    ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1), frameon=False)
    _grasp_strip(strip, t, series["grasp"])
    strip.set_xlabel("t (s)")
    ax.set_ylabel("joint angle (deg)")
    ax.grid(alpha=0.3)
    ax.set_title(f"Joint trajectories: {_title(req, traj.scene)}\n"
                 "joint 0 from the palm +x axis, joint j > 0 from the previous link", fontsize=10)
    fig.tight_layout()
    return save(fig, out_dir, "joints", formats)


def plot_object(series, traj, req, out_dir, formats):
    t = series["t_s"]
    values = [(series["pose"][:, 0], "x (length unit)"), (series["pose"][:, 1], "y (length unit)"),
              (np.degrees(series["theta_unwrapped_rad"]), "theta (deg, unwrapped)")]
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(11, 7.0), height_ratios=[3, 3, 3, 0.45])
    for ax, (v, label) in zip(axes, values):
        ax.plot(t, v, color="#1b4f72", lw=1.6)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    _grasp_strip(axes[-1], t, series["grasp"])
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(f"Object motion X_WO (centre of gravity, world frame): {_title(req, traj.scene)}", fontsize=10)
    fig.tight_layout()
    return save(fig, out_dir, "object", formats)


def plot_trees(req, out_dir, formats, scene_name=""):
    nodes = list(req.nodes.values())
    pos = tree_layout(nodes)
    path = list(req.trajectory.path) if req.trajectory is not None else []
    widths = {}
    for (tree, _), (x, _) in pos.items():
        widths[tree] = max(widths.get(tree, 1.0), 2 * abs(x) + 1)
    ratios = [max(4.0, widths.get(tr, 1.0)) for tr in (0, 1)]
    fig, axes = plt.subplots(1, 2, figsize=(15, 7.5), width_ratios=ratios)
    counts = collections.Counter(n.tree for n in nodes)
    for tree, ax in zip((0, 1), axes):
        members = [n for n in nodes if n.tree == tree]
        segs = []
        for n in members:
            p = pos.get((tree, n.parent_id))
            if n.parent_id >= 0 and p is not None:
                segs.append([p, pos[(tree, n.node_id)]])
        ax.add_collection(LineCollection(segs, colors="0.7", linewidths=0.5, zorder=1))
        size = float(np.clip(4000.0 / max(1, len(members)), 14, 60))  # small trees get bigger dots
        for g in (0, 1, 2):
            xy = np.array([pos[(tree, n.node_id)] for n in members if n.grasp == g]).reshape(-1, 2)
            ax.scatter(xy[:, 0], xy[:, 1], s=size, color=GRASP_COLORS[g], zorder=2, lw=0)
        if len(members) <= 60:  # few enough to name: the node id beside each dot
            for n in members:
                ax.annotate(str(n.node_id), pos[(tree, n.node_id)], xytext=(5, -9), textcoords="offset points",
                            fontsize=7, color="0.35")
        on_path = [(p.tree, p.node_id) for p in path if p.tree == tree and (p.tree, p.node_id) in pos]
        if on_path:
            xy = np.array([pos[k] for k in on_path])
            ax.plot(xy[:, 0], xy[:, 1], color=PATH_COLOR, lw=2.4, zorder=3)
            ax.scatter(xy[:, 0], xy[:, 1], s=46, facecolor="none", edgecolor="black", lw=1.0, zorder=4)
            meet = on_path[-1] if tree == 0 else on_path[0]
            ax.annotate("trees meet", pos[meet], xytext=(8, 6), textcoords="offset points", fontsize=8,
                        color="black", zorder=5)
        roots = np.array([pos[(tree, n.node_id)] for n in members if n.parent_id < 0]).reshape(-1, 2)
        ax.scatter(roots[:, 0], roots[:, 1], s=140, marker="*", color="black", zorder=5)
        if members:
            half = max(abs(pos[(tree, n.node_id)][0]) for n in members) + 1
            ax.set_xlim(-half, half)
            ax.set_ylim(max(pos[(tree, n.node_id)][1] for n in members) + 0.7, -0.7)
        else:
            ax.text(0.5, 0.5, "no nodes in the log", ha="center", va="center", transform=ax.transAxes)
        ax.set_title(f"{TREE_NAMES[tree]} tree ({'start' if tree == 0 else 'goal'} grasp at the root): "
                     f"{counts.get(tree, 0)} nodes", fontsize=10)
        ax.set_xlabel("position within the row")
        ax.set_ylabel("row (breadth-first depth from the root)")
        ax.yaxis.get_major_locator().set_params(integer=True)
        ax.grid(alpha=0.25, axis="y")
    legend = [Line2D([], [], marker="o", ls="", color=GRASP_COLORS[g], label=GRASP_NAMES[g]) for g in (0, 1, 2)]
    legend += [Line2D([], [], marker="*", ls="", color="black", ms=11, label="root"),
               Line2D([], [], color="0.7", lw=0.8, label="parent -> child (small trees: node ids)")]
    if path:
        legend.append(Line2D([], [], color=PATH_COLOR, lw=2.4, marker="o", mfc="none", mec="black",
                             label=f"found path ({len(path)} CF nodes)"))
    fig.legend(handles=legend, loc="lower center", ncol=len(legend), fontsize=9, frameon=False)
    status = ""
    if req.status is not None:
        status = f"\n{one_line(req.status.message)}"
    elif not path:
        status = "\nno status message in the log"
    fig.suptitle(f"CF trees: {_title(req, scene_name)}" + ("" if path else ", no path") + status, fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return save(fig, out_dir, "trees", formats)


def render(req, scene, out_dir, formats, frames=8):
    """Writes the figures for one request into out_dir; returns (paths, series or None)."""
    check_consistency(req, scene)
    paths = []
    series = None
    traj = req.trajectory
    if traj is not None and len(traj.samples) > 0:
        series = trajectory_series(traj, len(scene.outline), scene.gravity)
        paths += plot_frames(scene, traj, req, out_dir, formats, frames)
        paths += plot_forces(series, traj, req, out_dir, formats)
        paths += plot_torque(series, scene, traj, req, out_dir, formats)
        paths += plot_joints(series, scene, traj, req, out_dir, formats)
        paths += plot_object(series, traj, req, out_dir, formats)
    paths += plot_trees(req, out_dir, formats, traj.scene if traj is not None else scene.name)
    return paths, series
