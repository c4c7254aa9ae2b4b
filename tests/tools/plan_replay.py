#!/usr/bin/env python3
"""An independent forward replay of a `regrasp.plan/1` trajectory (frictionless, planar,
quasi-static), used by plan_check.py. numpy only; the engine's numbers are only data under test:
the replay reads the plan's joint angles and its first object pose, and compares every later
object pose with its own.

API
  replay_plan(scene, plan) -> list of failure strings, each starting with "replay: " (empty: the
      plan replays). scene: the parsed scene YAML; plan: the parsed plan.json. Only `found` plans
      with a trajectory are replayed (anything else gives []).
  replay(scene, plan, per_segment=False) -> (records, failures): the same, with one record
      (sample, replayed pose, plan pose, position error, angle error) per sample reached;
      per_segment=True restarts each segment from the plan's own pose (a diagnostic: which
      segments are wrong by themselves).
  plan_replay.py SCENE.yaml PLAN.json [--per-segment] [--all]   the same from the shell.

Physics. The object (scene `object`; its frame origin is its centre of gravity) is a rigid convex
polygon with pose (x, y, theta); the hand polygons are placed by the joint angles
(geometry_model.hand_polygons_world). g_ext (scene `gravity`, default [0, -1]) acts at the centre
of gravity: the potential energy is U(x, y, theta) = -g_ext . (x, y). At fixed joint angles the
object rests at a local minimum of U subject to non-penetration with every hand polygon; contacts
are frictionless (only the constraints' normals carry force).

What is checked:
* the object is settled at the first sample's joints, starting from the first sample's pose;
* for each pair of consecutive samples i, i+1 the joints go linearly from sample i's to sample
  i+1's in SUBSTEPS = 10 equal sub-increments; at each the object pose is solved as the local
  minimum of U under non-penetration, warm-started from the previous replayed pose (where that
  solve lets go of a contact that carried force, also from the pose the last sub-increment's
  motion predicts, and the equilibrium that keeps the loaded contacts is taken; where neither
  does, over REFINE equal parts of the sub-increment by the same rule: _follow);
* every solved pose is verified: no hand polygon penetrates it deeper than PEN_TOL R (separating
  axes: geometry_model.separation at the samples, its vectorised twin at the sub-increments
  between them); it is an equilibrium: the touching constraints' wrenches balance g_ext with
  non-negative forces (an independent non-negative least squares, residual <= BALANCE_TOL |g| in
  force and BALANCE_TOL |g| R in moment); and it is stable: no negative curvature of the
  Lagrangian along a motion the contacts allow (an unstable equilibrium is left along its
  downhill direction, as a real object would, and the solve goes on from there);
* the object must come to rest: if it slides or turns farther than FALL_DISTANCE R or FALL_ANGLE
  within one sub-increment (it falls), no non-negative forces hold it, the fingers squeeze it
  (no pose satisfies the contacts), or the solve does not converge, the replay fails at that
  sample and stops;
* at every sample the replayed pose must match the plan's `object`: position within POS_TOL R and
  angle within ANGLE_TOL rad (R = the object's radius, its largest vertex distance from the centre
  of gravity; values and their justification at POS_TOL below). A mismatch is reported (the
  first MAX_REPORTED one by one, then a count) and the replay continues from the *replayed* pose.

Constraint formulation. Non-penetration of two convex polygons is a disjunction (some edge's line
separates them), not a smooth constraint. Locally it is carried by vertex/edge pairs: an object
vertex against a hand edge, or a hand vertex against an object edge, with the signed distance of
the vertex to the edge's supporting line >= 0. Such a constraint is sound only while the vertex
is in front of that very edge: behind the line, beyond the edge's ends or across a thin polygon a
vertex can be far outside the polygon, and a line constraint there would push it through. So the
pairs are chosen afresh at every iterate of the solve, per (vertex, polygon):
  - a vertex outside the polygon: the edge in whose strip it lies (in front of the line, signed
    distance in [0, search radius], projecting onto the segment, parameter in [0, 1]). The strips
    of a convex polygon's edges are disjoint except at its vertices; a vertex sitting on the other
    polygon's vertex (in two strips) keeps the edge whose line best separates the two polygons
    (the separating axis; e.g. a square sliding off the palm's corner stays on the palm's top
    face, not against its side);
  - a vertex inside the polygon (the fingers moved into the warm start): only its exit edge —
    the edge of its pair that carried force in the last solve, if it has one (the face that
    pushed it: at a finger's corner the vertex may be least deep behind the tip face, and
    leaving through that would push the object along the finger into a squeeze), else the edge
    it is least deep behind (for an interior point that edge's foot lies on the segment).
The search radius is 4 contact_epsilon plus the farthest any vertex can move in one step (3 times
the step bound, itself at least twice the hand's motion over the sub-increment), so no pair that
can touch during a step is missed; the step bound stays below a tenth of the thinnest polygon's
width, so no vertex crosses a polygon in one step. A vertex sliding past an edge's end leaves the
set (the other polygon's vertex there then carries the contact). What the set might still miss,
the separating-axis check catches.

Solver: sequential quadratic programming in (x, y, R theta). Each iterate solves (first trying
the last iterate's active set, else with a dual active-set Goldfarb-Idnani method, both written
in numpy) the QP min grad U . d + 1/2 d'Hd subject to the
linearised constraints gap_j + grad gap_j . d >= 0 and a box |d_k| <= step bound, H being the
Lagrangian's Hessian (-sum lambda_j Hess gap_j with the last multipliers) made positive definite.
With three independent touching contacts this is Newton's method on them; with fewer it follows
the contacts' curvature; a direction nothing constrains and gravity does not pull (a slide along
the palm under vertical gravity) does not move. When the linearised contacts cannot all hold
within the box (the hand moves faster than one step resolves, or squeezes the object) the step is
elastic: an exact l1 penalty on the violations. A step after which the worst violation is larger
than before (more than PEN_TOL R) is taken back and the bound halved for the rest of the solve
(a trust region: past a corner the pairs change between iterates, and full steps can go into a
polygon and back out forever). Converged when the step is below CONVERGE_TOL R
(with three independent contacts the violation is then as small); a violation left that no step
reduces is a squeeze when it is deeper than PEN_TOL R, the penetration every pose is allowed (a
hand whose joint angles are rounded in the plan closes onto a form-closed object to within
round-off, not exactly).
"""
import math
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "tools"))
from geometry_model import hand_polygons_world, object_vertices, separation, transform  # noqa: E402

SUBSTEPS = 10  # sub-increments per pair of samples

# Agreement with the plan at each sample. Measured on the shipped heptagon plan (143 samples,
# R = 22): the 104 samples that replay agree with the plan to 1.4e-11 in position (6e-13 R) and
# 1.3e-12 rad (the engine converges its pose solves to 1e-11; path dependence along frictionless
# slides and its finer 0.1 deg increments add nothing measurable). The smallest real defects are
# 0.0126 (5.7e-4 R) with 1.5e-3 rad -- a sample whose "contact" is 0.023 apart yet carries force
# -- and 0.0128 (5.8e-4 R), an object following a retreating finger by that much; the others are
# 0.06 to 1.5 in position and up to 25 deg. 1e-4 R and 1e-4 rad sit eight orders above the
# numerical agreement and 5x (position) and 15x (angle) below the smallest defect: a sample a few
# 1e-5 R off still passes (plan_check's self-test rocks a finger whose corner goes 3e-4 into the
# square, as its contact_epsilon rule allows; the square is really pushed 3e-4 = 2e-5 R), an
# object where no equilibrium puts it does not.
POS_TOL = 1e-4  # times the object's radius R
ANGLE_TOL = 1e-4  # rad

PEN_TOL = 1e-8  # times R: the replayed pose may penetrate no hand polygon deeper
REFINE = 8  # parts of a sub-increment when neither warm start keeps the loaded contacts (_follow)
BALANCE_TOL = 1e-7  # times |g| (force) and |g| R (moment): the equilibrium residual
CONVERGE_TOL = 1e-11  # times R: SQP step and constraint violation at convergence
FALL_DISTANCE = 1.0  # times R: farther than this in one sub-increment and the object has fallen
FALL_ANGLE = 1.0  # rad, likewise
MAX_ITERATIONS = 200  # SQP iterations per sub-increment
MAX_REPORTED = 25  # pose mismatches listed one by one; the rest are summarised
FORCE_TOL = 1e-9  # times |g|: a contact with a larger multiplier carries force
TP_TOL = 1e-9  # a vertex "projects onto" an edge with its parameter in [-TP_TOL, 1 + TP_TOL]


def _edges(poly):
    """(start points, edge vectors, lengths, unit outward normals) of a CCW polygon."""
    d = np.empty_like(poly)
    d[:-1] = poly[1:] - poly[:-1]
    d[-1] = poly[0] - poly[-1]
    length = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)
    n = np.empty_like(d)
    n[:, 0] = d[:, 1] / length
    n[:, 1] = -d[:, 0] / length
    return poly, d, length, n


def _fast_separation(a, b):
    """geometry_model.separation vectorised (the same separating-axis value), for the
    sub-increments between samples; the samples themselves use geometry_model's."""
    best = -math.inf
    for p, q in ((a, b), (b, a)):
        start, _, _, n = _edges(p)
        best = max(best, float(np.einsum("mkj,mj->mk", q[None, :, :] - start[:, None, :], n).min(axis=1).max()))
    return best


def _width(poly):
    """The polygon's smallest width (the thinnest separating-axis extent)."""
    a, _, _, n = _edges(poly)
    return min(float(np.max((poly - a[i]) @ -n[i])) for i in range(len(poly)))


def _qp(G, c, C, b, tol=1e-13):
    """min 1/2 d'Gd + c'd subject to C d >= b (G positive definite), by Goldfarb and Idnani's dual
    active-set method, the projections recomputed directly at each step (the problems are tiny).
    Returns (d, multipliers) or None when the constraints are infeasible (or, never seen, when it
    does not finish)."""
    Ginv = np.linalg.inv(G)
    x = -Ginv @ c
    norms = np.maximum(np.linalg.norm(C, axis=1), 1e-300)
    active, u, ignored = [], np.zeros(0), []
    m = len(b)
    slack = 1e-9 * (1.0 + float(np.abs(b).max(initial=0.0)))
    for _ in range(4 * m + 10):
        s = (C @ x - b) / norms
        s[active + ignored] = np.inf
        p = int(np.argmin(s)) if m else 0
        if not m or s[p] >= -tol:
            break
        n_p = C[p]
        u_p = 0.0
        for _ in range(2 * m + 10):
            if active:
                N = C[active].T
                GN = Ginv @ N
                try:
                    Nstar = np.linalg.solve(N.T @ GN, GN.T)
                except np.linalg.LinAlgError:
                    return None
                r = Nstar @ n_p
                z = Ginv @ n_p - GN @ r if len(active) < len(c) else np.zeros(len(c))
            else:
                r = np.zeros(0)
                z = Ginv @ n_p
            t1, k = math.inf, -1
            rtol = 1e-12 * max(1.0, float(np.abs(r).max(initial=0.0)))
            for j in range(len(active)):
                if r[j] > rtol and u[j] / r[j] < t1:
                    t1, k = u[j] / r[j], j
            zn = float(z @ n_p)
            gap = float(n_p @ x - b[p])
            # (n_p dependent on the active normals up to round-off: no primal step.)
            t2 = -gap / zn if zn > 1e-10 * float(n_p @ Ginv @ n_p) else math.inf
            if math.isinf(t1) and math.isinf(t2):
                if u_p == 0.0 and gap >= -slack * norms[p]:
                    ignored.append(p)  # dependent on the active set, violated by round-off only
                    break
                return None
            if math.isinf(t2):
                u, u_p = u - t1 * r, u_p + t1
                del active[k]
                u = np.delete(u, k)
                continue
            t = min(t1, t2)
            x, u, u_p = x + t * z, u - t * r, u_p + t
            if t2 <= t1:
                active.append(p)
                u = np.append(u, u_p)
                break
            del active[k]
            u = np.delete(u, k)
        else:
            return None
    else:
        return None
    # Round-off can hide infeasibility (a dual step of ~1e16 instead of "no step"): the answer
    # must satisfy the constraints.
    if m and ((C @ x - b) / norms).min() < -slack:
        return None
    lam = np.zeros(m)
    lam[active] = np.maximum(u, 0.0)
    return x, lam


def _qp_on(G, c, C, b, rows):
    """_qp's answer if the constraints `rows` (a guess: the last solve's active set) are exactly
    the active ones: the equality-constrained solution, accepted only when it satisfies every
    constraint and its multipliers are >= 0. Else None."""
    n, q = len(c), len(rows)
    if q > n:
        return None
    A = C[rows]
    K = np.zeros((n + q, n + q))
    K[:n, :n] = G
    K[:n, n:] = -A.T
    K[n:, :n] = A
    try:
        sol = np.linalg.solve(K, np.concatenate([-c, b[rows]]))
    except np.linalg.LinAlgError:
        return None
    x, mult = sol[:n], sol[n:]
    norms = np.linalg.norm(C, axis=1)
    slack = 1e-9 * (1.0 + float(np.abs(b).max(initial=0.0)))
    if not np.isfinite(sol).all() or (q and mult.min() < -1e-12 * (1.0 + float(np.abs(mult).max()))):
        return None
    if ((C @ x - b) / norms).min() < -slack:
        return None
    lam = np.zeros(len(b))
    lam[rows] = np.maximum(mult, 0.0)
    return x, lam


def _nnls(A, b):
    """Lawson and Hanson's non-negative least squares: argmin |A x - b| over x >= 0, and the
    residual norm."""
    n = A.shape[1]
    x, passive = np.zeros(n), np.zeros(n, dtype=bool)
    scale = max(1.0, float(np.abs(A).max(initial=0.0)) * max(1.0, float(np.abs(b).max())))
    for _ in range(3 * n + 10):
        w = A.T @ (b - A @ x)
        if passive.all() or np.where(passive, -np.inf, w).max() <= 1e-14 * scale:
            break
        passive[int(np.argmax(np.where(passive, -np.inf, w)))] = True
        for _ in range(3 * n + 10):
            z = np.zeros(n)
            z[passive] = np.linalg.lstsq(A[:, passive], b, rcond=None)[0]
            if (z[passive] > 0).all():
                x = z
                break
            bad = passive & (z <= 0)
            denom = x[bad] - z[bad]
            alpha = float(np.min(np.where(denom > 0, x[bad] / np.where(denom > 0, denom, 1.0), 0.0)))
            x = x + alpha * (z - x)
            passive &= x > 1e-15
            x[~passive] = 0.0
    return x, float(np.linalg.norm(A @ x - b))


class _Replayer:
    """The scene's mechanics: candidate feature pairs, the pose solve and its verification."""

    def __init__(self, scene):
        self.scene = scene
        self.local = object_vertices(scene["object"])
        self.R = max(float(np.linalg.norm(v)) for v in self.local)
        g = np.array([float(v) for v in scene.get("gravity", [0.0, -1.0])])
        self.g_norm = float(np.linalg.norm(g))
        # Gradient of U in the scaled variables s = (x, y, R theta).
        self.grad_u = np.array([-g[0], -g[1], 0.0])
        self.eps = float((scene.get("planner") or {}).get("contact_epsilon", 0.05))
        hand0 = hand_polygons_world(scene["hand"], [0.0] * self.num_joints())
        self.min_width = min([_width(self.local)] + [_width(h) for h in hand0])
        # Steps stay well below the thinnest polygon (a vertex moves at most 3x the bound).
        self.max_step = min(0.05 * self.R, self.min_width / 10.0)
        self.mu = 1e-3 * self.g_norm / self.R  # curvature floor of the QP's Hessian

    def num_joints(self):
        return sum(len(f["links"]) for f in self.scene["hand"]["fingers"])

    # --- feature pairs -----------------------------------------------------------------------

    def hand_data(self, hand):
        """The hand polygons' vertices and edges stacked (fixed during one solve): vertices,
        their polygon and index in it; edge starts, vectors, squared lengths, outward normals,
        their polygon and index in it, and where each polygon's edges start."""
        verts, vpoly, vidx, ea, ed, el2, en = [], [], [], [], [], [], []
        for k, H in enumerate(hand):
            a, d, length, n = _edges(H)
            verts.append(H)
            ea.append(a)
            ed.append(d)
            el2.append(length ** 2)
            en.append(n)
            vpoly += [k] * len(H)
            vidx += list(range(len(H)))
        starts = np.cumsum([0] + [len(H) for H in hand[:-1]])
        return {"verts": np.vstack(verts), "vpoly": np.array(vpoly), "vidx": np.array(vidx),
                "ea": np.vstack(ea), "ed": np.vstack(ed), "el2": np.concatenate(el2), "en": np.vstack(en),
                "epoly": np.array(vpoly), "eidx": np.array(vidx), "starts": starts, "polys": hand}

    def pairs(self, pose, hd, radius, held=()):
        """The candidate pairs at `pose` (see the module docstring) with their gaps, gradients and
        Hessians in the scaled variables; `hd` is hand_data(). Each key is (hand polygon, kind,
        vertex, edge): kind 0 an object vertex against a hand edge, 1 a hand vertex against an
        object edge. `held`: the keys that carried force in the last solve; a vertex inside a
        polygon exits through the edge of its held pair, if it has one."""
        x, y, th = pose
        R = self.R
        t0 = np.array([x, y])
        V = transform(x, y, th, self.local)
        oa, od, olen, on = _edges(V)
        tiny = 1e-12 * R
        # kind 0: object vertices (rows) against every hand edge (columns).
        rel = V[:, None, :] - hd["ea"][None, :, :]
        sd = np.einsum("vek,ek->ve", rel, hd["en"])
        tp = np.einsum("vek,ek->ve", rel, hd["ed"]) / hd["el2"][None, :]
        per_poly = np.maximum.reduceat(sd, hd["starts"], axis=1)  # (vertex, polygon)
        outside = per_poly >= -tiny
        take = (sd >= -tiny) & (sd <= radius) & (tp >= -TP_TOL) & (tp <= 1 + TP_TOL) & outside[:, hd["epoly"]]
        for vi, k in zip(*np.nonzero(~outside)):  # inside polygon k: its exit edge only
            cols = np.nonzero(hd["epoly"] == k)[0]
            pushed = [c for c in cols if (int(k), 0, int(vi), int(hd["eidx"][c])) in held]
            take[vi, pushed[0] if pushed else cols[np.argmax(sd[vi, cols])]] = True
        # A vertex in two edges' strips sits on the other polygon's vertex: keep the edge whose
        # line best separates the two polygons (the separating axis), not both.
        axis = sd.min(axis=0)  # per hand edge: the object's least signed distance to its line
        for vi, k in zip(*np.nonzero(np.add.reduceat(take, hd["starts"], axis=1) > 1)):
            cols = np.nonzero(take[vi] & (hd["epoly"] == k))[0]
            take[vi, cols] = False
            take[vi, cols[np.argmax(axis[cols])]] = True
        vi, ei = np.nonzero(take)
        n0, r0, g0 = hd["en"][ei], V[vi] - t0, sd[vi, ei]
        keys = [(int(hd["epoly"][e]), 0, int(v), int(hd["eidx"][e])) for v, e in zip(vi, ei)]
        # kind 1: hand vertices (rows) against every object edge (columns).
        rel = hd["verts"][:, None, :] - oa[None, :, :]
        sd = np.einsum("vek,ek->ve", rel, on)
        tp = np.einsum("vek,ek->ve", rel, od) / (olen ** 2)[None, :]
        outside = sd.max(axis=1) >= -tiny
        take = (sd >= -tiny) & (sd <= radius) & (tp >= -TP_TOL) & (tp <= 1 + TP_TOL) & outside[:, None]
        for h in np.nonzero(~outside)[0]:
            pushed = [o for o in range(len(V)) if (int(hd["vpoly"][h]), 1, int(hd["vidx"][h]), o) in held]
            take[h, pushed[0] if pushed else int(np.argmax(sd[h]))] = True
        several = np.nonzero(take.sum(axis=1) > 1)[0]
        if len(several):
            axis = np.minimum.reduceat(sd, hd["starts"], axis=0)  # (hand polygon, object edge)
            for h in several:
                cols = np.nonzero(take[h])[0]
                take[h, cols] = False
                take[h, cols[np.argmax(axis[hd["vpoly"][h], cols])]] = True
        hi, oi = np.nonzero(take)
        n1, r1, g1 = on[oi], hd["verts"][hi] - t0, sd[hi, oi]
        keys += [(int(hd["vpoly"][h]), 1, int(hd["vidx"][h]), int(o)) for h, o in zip(hi, oi)]
        m0, m1 = len(vi), len(hi)
        grads = np.zeros((m0 + m1, 3))
        hess = np.zeros((m0 + m1, 3, 3))
        grads[:m0, :2] = n0
        grads[:m0, 2] = (n0[:, 1] * r0[:, 0] - n0[:, 0] * r0[:, 1]) / R
        hess[:m0, 2, 2] = -np.einsum("ij,ij->i", n0, r0) / R ** 2
        grads[m0:, :2] = -n1
        grads[m0:, 2] = (n1[:, 0] * r1[:, 1] - n1[:, 1] * r1[:, 0]) / R
        hess[m0:, 2, 2] = -np.einsum("ij,ij->i", n1, r1) / R ** 2
        hess[m0:, 0, 2] = hess[m0:, 2, 0] = n1[:, 1] / R
        hess[m0:, 1, 2] = hess[m0:, 2, 1] = -n1[:, 0] / R
        return keys, np.concatenate([g0, g1]), grads, hess

    @staticmethod
    def lagrangian_hessian(keys, hessians, lam):
        """-sum lambda_j Hess gap_j (the energy U is linear)."""
        weights = np.array([lam.get(k, 0.0) for k in keys])
        return -np.einsum("i,ijk->jk", weights, hessians) if len(keys) else np.zeros((3, 3))

    # --- one pose solve ----------------------------------------------------------------------

    def solve(self, pose, hand, motion, lam):
        """The local minimum of U under non-penetration nearest `pose` (the warm start), with the
        hand polygons `hand`. `motion` is the hand's largest vertex displacement since the warm
        start's joints, `lam` the multipliers of the last solve ({pair key: force}). Returns
        (pose, multipliers, hand_data, None) or (pose, multipliers, hand_data, why it failed)."""
        R = self.R
        start = np.array(pose, dtype=float)
        s = np.array([pose[0], pose[1], pose[2] * R])
        bound = min(self.max_step, max(2.0 * motion, 4.0 * self.eps, 1e-6 * R))
        lam = dict(lam)
        hd = self.hand_data(hand)
        box = np.vstack([np.eye(3), -np.eye(3)])
        step = math.inf
        last = None  # (s, violation, multipliers) of the last iterate
        shrunk = False
        for _ in range(MAX_ITERATIONS):
            p = (s[0], s[1], s[2] / R)
            keys, gaps, grads, hessians = self.pairs(p, hd, 4.0 * self.eps + 3.0 * bound, lam)
            violation = max(0.0, -float(gaps.min())) if gaps.size else 0.0
            if last is not None and violation > last[1] + PEN_TOL * R and step > CONVERGE_TOL * R:
                # The step overshot into a polygon (past a corner, where the pairs change, the
                # linearisation is only local): back to the last iterate with half the bound,
                # which stays small for the rest of this solve (a trust region).
                s, lam, bound, shrunk = last[0], last[2], 0.5 * bound, True
                last = None
                continue
            last = (s.copy(), violation, dict(lam))
            if step <= CONVERGE_TOL * R:
                # Converged. A violation left within PEN_TOL R is the contacts' round-off (the
                # hand's own joint angles are rounded), not a squeeze: verify() judges it against
                # the same PEN_TOL as every other pose.
                if gaps.size == 0 or -gaps.min() <= PEN_TOL * R:
                    hd["last"] = (p, keys, gaps, grads, hessians)  # for verify()
                    return p, lam, hd, None
                return p, lam, hd, (f"no pose satisfies the contacts: the hand squeezes the object "
                                    f"(inadmissible; {-gaps.min():.3g} penetration left)")
            H = self.lagrangian_hessian(keys, hessians, lam)
            w, vecs = np.linalg.eigh(H)
            G = (vecs * np.maximum(w, 0.0)) @ vecs.T + self.mu * np.eye(3)
            C = np.vstack([grads, box])
            b = np.concatenate([-gaps, -bound * np.ones(6)])
            guess = [i for i, key in enumerate(keys) if key in lam]
            sol = _qp_on(G, self.grad_u, C, b, guess) if guess else None
            if sol is None:
                sol = _qp(G, self.grad_u, C, b)
            if sol is not None:
                d, mult = sol
                lam = {key: float(m) for key, m in zip(keys, mult[:len(keys)]) if m > 0.0}
            else:
                # The linearised contacts cannot all hold within the step bound (the hand moved
                # into the object faster than one step resolves, or it squeezes it): an elastic
                # step that reduces the violation, with an exact l1 penalty (rho above any force).
                # Its multipliers are penalty weights, not forces: the Hessian keeps the last
                # forces (weights of rho would make it stiff in one direction and the next QPs
                # ill-conditioned).
                sol = self.elastic_step(G, grads, gaps, box, bound)
                if sol is None:
                    return p, lam, hd, "the pose solve's elastic QP failed (round-off)"
                d = sol[0]
            s = s + d
            moved = np.array([s[0], s[1], s[2] / R]) - start
            if math.hypot(moved[0], moved[1]) > FALL_DISTANCE * R or abs(moved[2]) > FALL_ANGLE:
                return (s[0], s[1], s[2] / R), lam, hd, (
                    f"no stable resting pose: the object falls (moved {math.hypot(moved[0], moved[1]):.3g} "
                    f"and turned {math.degrees(moved[2]):.3g} deg without coming to rest)")
            step = float(np.abs(d).max())
            if step >= 0.999 * bound and not shrunk:
                bound = min(self.max_step, 2.0 * bound)
        return (s[0], s[1], s[2] / R), lam, hd, f"the pose solve did not converge in {MAX_ITERATIONS} iterations"

    def elastic_step(self, G, grads, gaps, box, bound):
        """The QP with a slack s_j >= 0 on every contact constraint, penalised by RHO s_j
        (plus a small quadratic term): (d, multipliers of the contact constraints), or None if
        the QP solver fails on it (round-off)."""
        m = len(gaps)
        rho = 1e3 * self.g_norm
        Ge = np.zeros((3 + m, 3 + m))
        Ge[:3, :3] = G
        Ge[3:, 3:] = self.mu * np.eye(m)
        ce = np.concatenate([self.grad_u, rho * np.ones(m)])
        C = np.vstack([np.hstack([grads, np.eye(m)]), np.hstack([np.zeros((m, 3)), np.eye(m)]),
                       np.hstack([box, np.zeros((6, m))])])
        b = np.concatenate([-gaps, np.zeros(m), -bound * np.ones(6)])
        sol = _qp(Ge, ce, C, b)
        if sol is None:  # the slacks make it feasible: only round-off can fail it
            return None
        return sol[0][:3], sol[1][:m]

    # --- verification --------------------------------------------------------------------------

    def verify(self, pose, hd, reference=True):
        """None when `pose` is a stable equilibrium without penetration; else (kind, why) with kind
        'penetration', 'balance' or ('unstable', downhill direction in scaled variables).
        reference: the penetration check uses geometry_model.separation (else its vectorised
        twin, for speed)."""
        R = self.R
        obj = transform(pose[0], pose[1], pose[2], self.local)
        sep = separation if reference else _fast_separation
        for i, h in enumerate(hd["polys"]):
            pen = -sep(obj, h)
            if pen > PEN_TOL * R:
                return "penetration", f"hand polygon {i} penetrates the replayed object by {pen:.3g}"
        act_tol = 1e-9 * R
        last = hd.get("last")
        if last is not None and last[0] == tuple(pose):  # the solve's final pairs (a wider set)
            keys, gaps, grads, hessians = last[1:]
        else:
            keys, gaps, grads, hessians = self.pairs(pose, hd, act_tol)
        active = np.abs(gaps) <= act_tol
        keys = [k for k, a in zip(keys, active) if a]
        grads, hessians = grads[active], hessians[active]
        # Independent balance: sum f_j grad gap_j = grad U with f >= 0 (grad gap_j is contact
        # j's wrench (n, (p - c) x n / R)).
        if grads.shape[0]:
            f, res = _nnls(grads.T, self.grad_u)
        else:
            f, res = np.zeros(0), float(np.linalg.norm(self.grad_u))
        # The balance's forces, for the next solve's warm start: after an elastic step the
        # solve's own multipliers are penalty weights, not forces.
        self.forces = {k: float(v) for k, v in zip(keys, f) if v > 0.0}
        if res > BALANCE_TOL * self.g_norm:
            return "balance", (f"no non-negative contact forces balance g_ext (residual {res:.3g}, "
                               f"{len(keys)} contacts): the object would fall")
        # Second order: the Lagrangian's curvature along the motions the contacts allow (tangent
        # to those that carry force; not into a touching one). Conservative toward "stable" when
        # more than one direction is free.
        strong = f > 1e-9 * self.g_norm
        Gs = grads[strong]
        if Gs.shape[0]:
            _, sv, vt = np.linalg.svd(Gs)
            rank = int((sv > 1e-9 * sv[0]).sum())
            Z = vt[rank:].T
        else:
            Z = np.eye(3)
        if Z.shape[1] == 0:
            return None
        H = self.lagrangian_hessian(keys, hessians, dict(zip(keys, f)))
        w, vecs = np.linalg.eigh(Z.T @ H @ Z)
        if w[0] >= -1e-9 * self.g_norm / R:
            return None
        d = Z @ vecs[:, 0]
        weak = grads[~strong]
        for sign in (1.0, -1.0):
            if weak.shape[0] == 0 or (weak @ (sign * d)).min() >= -1e-9:
                return ("unstable", sign * d), (f"the replayed pose is an unstable equilibrium "
                                                f"(curvature {w[0]:.3g} along a free motion)")
        return None


def _motion(before, after):
    """The largest displacement of any hand vertex between two hand placements."""
    return max(float(np.linalg.norm(a - b, axis=1).max()) for a, b in zip(before, after))


def _fmt(pose):
    return f"({pose[0]:.4f}, {pose[1]:.4f}, {math.degrees(_wrap(pose[2])):.3f} deg)"


def _wrap(a):
    a = math.remainder(a, 2 * math.pi)
    return a + 2 * math.pi if a <= -math.pi else a


def _settle(rp, pose, hand, motion, lam, reference=True):
    """solve + verify; an unstable equilibrium is left downhill (a few times) before giving up.
    Returns (pose, lam, error or None)."""
    for _ in range(4):
        pose, lam, hd, err = rp.solve(pose, hand, motion, lam)
        if err:
            return pose, lam, err
        bad = rp.verify(pose, hd, reference)
        if bad is None:
            return pose, rp.forces, None
        kind, why = bad
        if not (isinstance(kind, tuple) and kind[0] == "unstable"):
            return pose, lam, why
        d = kind[1] * 1e-4 * rp.R
        pose = (pose[0] + d[0], pose[1] + d[1], pose[2] + d[2] / rp.R)
        motion = 1e-4 * rp.R
    return pose, lam, f"no stable resting pose: {why}"


def _follow(rp, pose, previous, hand, motion, lam, reference=True, hand_at=None):
    """The sub-increment's settled pose, continuing the contact mode the object moves in.
    The solve starts from the last pose. When that lets go of a contact that carried force, it
    is solved again from the prediction 2 pose - previous (inside a segment the hand moves at a
    constant joint velocity, so the object's last sub-increment motion predicts the next one to
    first order); if that equilibrium keeps every contact that carried force, it is the one:
    quasi-static motion follows its equilibrium branch continuously, and a contact is let go
    only where the branch that keeps it ends. From the last pose alone, a warm start the hand has
    moved into by a whole sub-increment, the first linearised step can land in another
    equilibrium's basin when the touching contacts are nearly singular (their lines of action
    almost concurrent), and the object would jump. The prediction is not the first try because
    along a direction no force acts on (a slide along a level palm) the object would coast.
    When neither start keeps the loaded contacts and `hand_at` (the hand polygons at a fraction
    of this sub-increment's motion) is given, the sub-increment is followed over REFINE equal
    parts, each by this rule (without further refinement); if every part keeps the loaded
    contacts, that is the pose (near a singular contact set a whole sub-increment is too coarse
    a warm start), else the plain solve's.
    Returns (pose, lam, error or None)."""
    carried = {k for k, f in lam.items() if f > FORCE_TOL * rp.g_norm}
    plain = _settle(rp, pose, hand, motion, lam, reference)
    if plain[2] is None and carried <= set(plain[1]):
        return plain
    if previous is not None:
        guess = tuple(2.0 * a - b for a, b in zip(pose, previous))
        predicted = _settle(rp, guess, hand, motion, lam, reference)
        if predicted[2] is None and carried <= set(predicted[1]):
            return predicted
    if hand_at is not None:
        # Neither start keeps the loaded contacts: follow the same rule over REFINE equal parts
        # of the hand's motion. If the branch that keeps them goes on through every part, the
        # object is on it (near a singular contact set a whole sub-increment is too coarse a
        # warm start); if a part lets go of one, so does the object.
        p, l = pose, lam
        # The last sub-increment's motion, scaled to one part, predicts the first part.
        before = None if previous is None else tuple(a - (a - b) / REFINE for a, b in zip(pose, previous))
        for j in range(1, REFINE + 1):
            h = hand_at(j / REFINE)
            r = _follow(rp, p, before, h, motion / REFINE, l, reference and j == REFINE)
            if r[2] is not None or not carried <= set(r[1]):
                return plain
            before, p, l = p, r[0], r[1]
        return p, l, None
    return plain


def replay(scene, plan, per_segment=False):
    """The replay itself: (records, failures) with one record (sample, replayed pose, plan pose,
    position error, angle error in rad) per sample reached. per_segment=True restarts every
    segment i -> i+1 from the plan's pose at sample i (settled at its joints) instead of
    continuing from the replayed pose: a diagnostic that tells which segments are wrong by
    themselves."""
    traj = plan.get("trajectory") if isinstance(plan, dict) else None
    if plan.get("status") != "found" or not traj:
        return [], []
    try:
        rp = _Replayer(scene)
        n = rp.num_joints()
        joints = [np.array(s["joints_rad"], dtype=float) for s in traj]
        poses = [(float(s["object"]["x"]), float(s["object"]["y"]), float(s["object"]["theta_rad"])) for s in traj]
        if any(len(q) != n for q in joints):
            return [], [f"replay: cannot replay: a sample does not have the hand's {n} joints"]
    except (KeyError, TypeError, ValueError, IndexError) as e:
        return [], [f"replay: cannot replay a malformed plan: {type(e).__name__} {e}"]

    pos_tol, ang_tol = POS_TOL * rp.R, ANGLE_TOL
    records, failures, mismatches = [], [], []

    def compare(i, pose):
        dpos = math.hypot(pose[0] - poses[i][0], pose[1] - poses[i][1])
        dang = abs(_wrap(pose[2] - poses[i][2]))
        records.append((i, pose, poses[i], dpos, dang))
        if dpos > pos_tol or dang > ang_tol:
            mismatches.append(i)
            if len(mismatches) <= MAX_REPORTED:
                failures.append(f"replay: sample {i}: object at {_fmt(pose)} where the plan has {_fmt(poses[i])}: "
                                f"off by {dpos:.3g} in position and {math.degrees(dang):.3g} deg in angle "
                                f"(tolerance {pos_tol:.3g}, {math.degrees(ang_tol):.3g} deg)")

    def settle_at(i, start):
        hand = hand_polygons_world(scene["hand"], joints[i])
        pose, lam, err = _settle(rp, start, hand, 0.0, {})
        if err:
            failures.append(f"replay: sample {i}: at its joints, from the plan's pose {_fmt(start)}: {err}")
        return hand, pose, lam, err

    hand, pose, lam, err = settle_at(0, poses[0])
    if err:
        return records, failures
    compare(0, pose)
    for i in range(len(traj) - 1):
        if per_segment and i:
            hand, pose, lam, err = settle_at(i, poses[i])
            if err:
                continue
        qa, qb = joints[i], joints[i + 1]
        if np.array_equal(qa, qb):  # the hand holds still: so does the settled object
            compare(i + 1, pose)
            continue
        previous = None
        for k in range(1, SUBSTEPS + 1):
            q = qa + (k / SUBSTEPS) * (qb - qa)
            nxt = hand_polygons_world(scene["hand"], q)
            before = pose
            q_before = qa + ((k - 1) / SUBSTEPS) * (qb - qa)
            pose, lam, err = _follow(rp, pose, previous, nxt, _motion(hand, nxt), lam, reference=k == SUBSTEPS,
                                     hand_at=lambda f, q0=q_before, q1=q: hand_polygons_world(scene["hand"], q0 + f * (q1 - q0)))
            previous = before
            hand = nxt
            if err:
                failures.append(f"replay: sample {i + 1}: between samples {i} and {i + 1} (sub-step {k} of "
                                f"{SUBSTEPS}, the object at {_fmt(before)}): {err}"
                                + ("" if per_segment else "; the replay stops here"))
                break
        else:
            compare(i + 1, pose)
            continue
        if not per_segment:
            break
    if len(mismatches) > MAX_REPORTED:
        failures.append(f"replay: {len(mismatches) - MAX_REPORTED} more samples differ from the replay "
                        f"(the last one listed is sample {mismatches[MAX_REPORTED - 1]}, the last of all "
                        f"sample {mismatches[-1]})")
    return records, failures


def replay_plan(scene, plan):
    """Failures of the independent replay of `plan` (parsed plan.json) in `scene` (parsed YAML):
    see the module docstring. Empty: the plan replays."""
    return replay(scene, plan)[1]


def main(argv):
    import json
    import time

    import yaml
    args = [a for a in argv[1:] if not a.startswith("--")]
    flags = [a for a in argv[1:] if a.startswith("--")]
    if len(args) != 2 or set(flags) - {"--per-segment", "--all"}:
        print("usage: plan_replay.py SCENE.yaml PLAN.json [--per-segment] [--all]", file=sys.stderr)
        return 2
    scene = yaml.safe_load(pathlib.Path(args[0]).read_text())
    plan = json.loads(pathlib.Path(args[1]).read_text())
    t0 = time.monotonic()
    records, failures = replay(scene, plan, per_segment="--per-segment" in flags)
    for f in failures:
        print(f)
    if "--all" in flags:
        for i, pose, want, dpos, dang in records:
            print(f"sample {i}: replay {_fmt(pose)} plan {_fmt(want)} off {dpos:.3g}, {math.degrees(dang):.3g} deg")
    R = _Replayer(scene).R
    ok = [r for r in records if r[3] <= POS_TOL * R and r[4] <= ANGLE_TOL]
    if ok:
        print(f"agreement on the {len(ok)} samples within tolerance: position {max(r[3] for r in ok):.3g} "
              f"({max(r[3] for r in ok) / R:.3g} R), angle {max(r[4] for r in ok):.3g} rad")
    print(f"{len(records)} samples replayed in {time.monotonic() - t0:.2f} s, {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
