"""The plain-text summary of one plotted request that regrasp-plot prints on stdout: what the
log held (status, engine counts, nodes received against nodes counted, the trajectory), the
equilibrium check of the drawn samples, what was ignored and which files were written.
"""
import collections

import numpy as np

from .errors import one_line
from .figures import FIGURES
from .logs import FINAL_STATES, STATE_NAMES
from .series import TORQUE_TOLERANCE


def summary(collector, req, scene, series, paths, out_dir):
    """The plain-text summary printed on stdout."""
    lines = []
    st = req.status
    scene_name = req.trajectory.scene if req.trajectory is not None else scene.name
    lines.append(f"request {req.request_id} (scene {scene_name}; geometry from {scene.path})")
    if scene.name and req.trajectory is not None and req.trajectory.scene != scene.name:
        lines.append(f"  warning: the log's trajectory is for scene {req.trajectory.scene!r}, "
                     f"--scene is {scene.name!r}")
    if st is not None:
        state = STATE_NAMES.get(st.state, str(st.state))
        message = one_line(st.message)
        lines.append(f"  status: {message if message.startswith(state) else f'{state}: {message}'}")
        lines.append(f"  engine counts: {st.nodes_start_tree} start-tree + {st.nodes_goal_tree} goal-tree nodes, "
                     f"{st.cf_transitions} CF transitions, {st.steps} steps, {st.elapsed_s:.3f} s")
    else:
        lines.append("  status: none in the log")
    by_tree = collections.Counter(n.tree for n in req.nodes.values())
    lines.append(f"  plan nodes received: {len(req.nodes)} ({by_tree.get(0, 0)} start tree, "
                 f"{by_tree.get(1, 0)} goal tree)" +
                 (f", {req.repeated_nodes} repeated (the later kept)" if req.repeated_nodes else ""))
    if st is not None and st.state in FINAL_STATES and (by_tree.get(0, 0), by_tree.get(1, 0)) != (
            st.nodes_start_tree, st.nodes_goal_tree):
        missing = st.nodes_start_tree + st.nodes_goal_tree - len(req.nodes)
        lines.append(f"  warning: the status counts {st.nodes_start_tree} + {st.nodes_goal_tree} nodes: "
                     f"{missing} never arrived (dropped in transport?); the trees show what arrived")
    if req.trajectory is not None:
        traj = req.trajectory
        span = f", t = {traj.samples[0].t_s:.2f} .. {traj.samples[-1].t_s:.2f} s" if traj.num_samples else ""
        lines.append(f"  trajectory: {traj.num_path} path nodes, {traj.num_samples} samples{span}")
    else:
        why = "no plan found" if st is not None and st.state in FINAL_STATES else "no final status either"
        lines.append(f"  trajectory: none in the log ({why}): drew the trees only")
    if series is not None:
        tol = TORQUE_TOLERANCE * scene.radius * scene.g_norm
        worst = float(np.max(np.abs(series["torque"])))
        lines.append(f"  max |net torque about the CoG| = {worst:.3g} (|g_ext| x length; tolerance {tol:.3g}: "
                     f"{'ok' if worst <= tol else 'NOT IN EQUILIBRIUM'})")
        if "force_residual" in series:
            lines.append(f"  max |sum of contact forces + g_ext| = "
                         f"{float(np.max(np.linalg.norm(series['force_residual'], axis=1))):.3g} (|g_ext|)")
    others = [r for r in collector.requests if r != req.request_id]
    lines.append(f"  input: {collector.events} messages; ignored channels: {collector.describe_ignored()}; "
                 f"other request ids: {', '.join(others) if others else 'none'}")
    if collector.truncated:
        lines.append("  warning: the log ends in a partly written event or stray bytes (read up to the last "
                     "whole event)")
    names = sorted({p.stem for p in paths}, key=FIGURES.index)
    exts = sorted({p.suffix[1:] for p in paths})
    lines.append(f"  wrote {len(paths)} files in {out_dir}: {', '.join(names)} as {'/'.join(exts)}")
    return "\n".join(lines)
