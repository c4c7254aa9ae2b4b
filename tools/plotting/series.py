"""The numbers behind the figures, computed from the decoded messages without drawing anything
(the tests check them independently, tests/tools/regrasp_plot_test.py): trajectory_series() for
the time plots, tree_layout() for the CF trees, pick_frames() for the motion frames.
"""
import collections
import math

import numpy as np

from .errors import PlotError

# The torque check: |net torque| must stay below this times the object's radius times |g_ext|.
TORQUE_TOLERANCE = 1e-6


def trajectory_series(trajectory, num_vertices, gravity=None):
    """The time series drawn in forces, torque, joints and object, from a regrasp.trajectory_t.

    Returns a dict of numpy arrays over the S samples:
      t_s (S,)                 sample time, seconds
      joints_rad (S, J)        joint angles
      pose (S, 3)              X_WO as x, y (length unit), theta_rad (as published, wrapped)
      theta_unwrapped_rad (S,) theta made continuous
      grasp (S,)               plan_node_t.GRASP_*
      num_contacts (S,)
      vertex_force (S, n)      sum of the force magnitudes of the vertex_edge contacts at object
                               vertex v (units of |g_ext|)
      vertex_contact (S, n)    True where vertex v has at least one vertex_edge contact
      edge_force (S, n)        the same for edge_vertex contacts on object edge e (a hand vertex
                               pushing inside the edge; not attributed to a vertex)
      edge_contact (S, n)
      total_force (S,)         sum of every contact's force magnitude: equals the row sums of
                               vertex_force plus edge_force
      torque (S,)              net torque of the contact forces about the object's centre of
                               gravity (X_WO's x, y): sum over contacts of
                               (p_WC - p_WO) x (force * n_C_W), in |g_ext| x length; g_ext acts at
                               the centre of gravity and adds none, so equilibrium means ~0
      torque_by_polygon {hand_polygon: (S,)}  each hand polygon's share of the torque
      torque_scale (S,)        sum of |each contact's torque|: what the net torque cancels
      force_residual (S, 2)    sum(force * n_C_W) + g_ext (only when gravity is given)
    Raises PlotError for a contact whose object feature is out of range (a wrong --scene).
    """
    samples = trajectory.samples
    S = len(samples)
    J = samples[0].num_joints if S else 0
    out = {
        "t_s": np.array([s.t_s for s in samples], dtype=float),
        "joints_rad": np.array([list(s.joints_rad) for s in samples], dtype=float).reshape(S, J),
        "pose": np.array([[s.X_WO.x, s.X_WO.y, s.X_WO.theta_rad] for s in samples], dtype=float).reshape(S, 3),
        "grasp": np.array([s.grasp for s in samples], dtype=int),
        "num_contacts": np.array([s.num_contacts for s in samples], dtype=int),
        "vertex_force": np.zeros((S, num_vertices)),
        "vertex_contact": np.zeros((S, num_vertices), dtype=bool),
        "edge_force": np.zeros((S, num_vertices)),
        "edge_contact": np.zeros((S, num_vertices), dtype=bool),
        "total_force": np.zeros(S),
        "torque": np.zeros(S),
        "torque_scale": np.zeros(S),
        "torque_by_polygon": {},
    }
    out["theta_unwrapped_rad"] = np.unwrap(out["pose"][:, 2]) if S else np.zeros(0)
    residual = np.zeros((S, 2))
    for i, s in enumerate(samples):
        if s.num_joints != J:
            raise PlotError(f"trajectory sample {i} has {s.num_joints} joints, sample 0 has {J}")
        cog = np.array([s.X_WO.x, s.X_WO.y])
        for k, c in enumerate(s.contacts):
            feature = c.object_feature
            if not 0 <= feature < num_vertices:
                raise PlotError(f"trajectory sample {i} contact {k}: object feature {feature} is out of range "
                                f"for the scene's {num_vertices}-vertex object (wrong --scene?)")
            if c.kind == 0:  # contact_t.KIND_VERTEX_EDGE: the object vertex is the feature
                out["vertex_force"][i, feature] += c.force
                out["vertex_contact"][i, feature] = True
            else:  # KIND_EDGE_VERTEX: a hand vertex inside object edge `feature`
                out["edge_force"][i, feature] += c.force
                out["edge_contact"][i, feature] = True
            f = c.force * np.array(c.n_C_W, dtype=float)
            r = np.array(c.p_WC, dtype=float) - cog
            tau = float(r[0] * f[1] - r[1] * f[0])
            out["total_force"][i] += c.force
            out["torque"][i] += tau
            out["torque_scale"][i] += abs(tau)
            out["torque_by_polygon"].setdefault(c.hand_polygon, np.zeros(S))[i] += tau
            residual[i] += f
    if gravity is not None:
        out["force_residual"] = residual + np.asarray(gravity, dtype=float)
    return out


def tree_layout(nodes):
    """Positions of CF-tree nodes for the trees figure: {(tree, node_id): (x, row)}.

    nodes: plan_node_t messages (any order). Each tree is laid out on its own: y is the node's
    breadth-first row; within a row, nodes are ordered by their parent's x (then by node id), so
    siblings sit together and edges rarely cross, and take x = 0, 1, 2, ... centred on 0."""
    pos = {}
    for tree in sorted({n.tree for n in nodes}):
        rows = collections.defaultdict(list)
        for n in nodes:
            if n.tree == tree:
                rows[n.row].append(n)
        for row in sorted(rows):
            def key(n):
                parent = pos.get((tree, n.parent_id))
                return (parent[0] if parent is not None and parent[1] < row else math.inf, n.node_id)
            members = sorted(rows[row], key=key)
            for i, n in enumerate(members):
                pos[(tree, n.node_id)] = (i - (len(members) - 1) / 2.0, row)
    return pos


def pick_frames(num_samples, frames):
    """Indices of `frames` (at least 2) samples spread evenly over 0..num_samples-1, first and last
    included, sorted and without repeats."""
    frames = max(2, frames)
    return sorted({round(i * (num_samples - 1) / (frames - 1)) for i in range(frames)})
