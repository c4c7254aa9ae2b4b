#!/usr/bin/env python3
"""An independent feasibility reference for edge-to-edge reconfigurations: does a dense set of
stable grasps, joined by small moves, connect a scene's start grasp to its goal grasp?

This is a *sufficient-condition heuristic* for a plan to exist, written from the physics
(docs/physics.md, docs/formats.md §1) with numpy only, not from the planner's code. It samples
the configurations a palm-resting object and closed fingers can take, keeps those in strictly
stable equilibrium, and joins samples that differ by a few planner steps and are in the same
contact mode, or make or break one contact between them. "Reachable" means the start and the
goal grasp are in one connected component: a sequence of stable states, each a small move from
the last that keeps its contacts or makes or breaks one of them, leads from one to the other. It
does not prove that a joint controller can drive the hand along that sequence, and
"unreachable" only means no such sequence exists among the states sampled here (a plan through
states outside the model below, such as a corner of a finger sliding over a corner of the
object, or at finer resolution, may exist).

The model (thesis hand and the like: single-link fingers; multi-link fingers are refused)
------------------------------------------------------------------------------------------
* The palm pose is the identity and gravity g_ext = (0, -|g|) acts at the object's centre of
  gravity (its frame origin); both are required (else the scene is refused).
* The object rests on the palm's top face (y = y_top), either on a vertex (its lowest vertex on
  the face, at object angle theta and object-centre x = X) or on an edge (two vertices on the
  face: theta is that edge's resting angle). The resting vertex (both, for an edge) must lie on
  the top face.
* Every finger is closed onto the object from its open side, as the engine places grasps
  (engine/mechanics/include/regrasp/mechanics/grasp.h): joint 0 sweeps from the limit farther in
  angle from the direction of the object's centre seen from the finger's base toward the other
  limit and stops at the first touch. The first touch is computed exactly: the earliest, over
  every object vertex against every link edge and every link vertex against every object edge,
  of the angle at which the vertex reaches the edge's segment (the entering root of
  r cos(phi - q - beta) = c; pairs farther apart than the edge's points from the joint are
  skipped). A finger that overlaps (or already touches) the object at its open limit, or sweeps
  its range without touching, leaves the configuration out.
* A closed finger touches at one vertex-edge contact, or lies flat: its inner face (the link edge
  whose outward normal is +y or -y of the link, whichever leads the sweep) collinear with an
  object edge, two contacts at the ends of the overlap. Lying flat fixes the finger angle by
  parallelism for a given theta, and then the object's X by the face's offset, so these are
  one-dimensional families in theta that a (theta, X) grid never hits; they are sampled
  explicitly, one X per theta, finger and object edge, and kept only if the flat touch is the
  first touch of the closing sweep (to 1e-6 rad). They matter: with three contacts (vertex on
  palm, one per finger) the balance angle, where gravity passes through the resting vertex, is a
  fold that no joint-driven motion crosses (the sheets, below); a flat finger's two contacts
  carry an internal force that lets the object cross. (The neighbour rule below does not step
  from one side to the other within a three-contact mode: the two sides are different modes,
  joined only through the flat samples.)
  Flat samples are taken at every vertex-rest level, and more densely where the family's X moves
  by more than FLAT_DX = 0.5 position bounds between two levels (X goes as 1 / sin of the
  finger angle), so that consecutive flat samples of one family are neighbours.
* Contacts are frictionless: force along the normal, non-negative. Wrench columns
  (n_x, n_y, (p - p_O) x n / R). A configuration is kept (a *sample*) when the contact wrenches
  span the plane's three dimensions and balance g_ext with every contact force at least
  MARGIN_REL |g| (1e-3 |g|, to 1e-12): strictly positive forces with full rank mean every motion
  the contacts allow raises the potential energy (first-order stable), and the margin keeps the
  samples off the boundary where a contact lets go. With three contacts the forces are unique
  (a 3x3 solve); with four or more, "forces >= m exist" is W c' = -g_ext - m W 1 with c' >= 0,
  decided exactly by enumerating the nonsingular 3-contact supports (Caratheodory: a point of a
  planar wrench cone lies in the cone of three of its columns). Every kept sample is checked for
  penetration: no finger link overlaps the object deeper than 1e-9 (1 + R) (separating axes);
  the object lies on or above the palm's top face by construction.
* The start and the goal grasp (object edge `palm_edge` on the palm, its midpoint at palm x =
  `x`, fingers closed as above: exactly what the scene's `start` and `goal` mean) are samples too
  when they are stable; an unstable start or goal is unreachable.

Resolution and neighbours
-------------------------
* theta: steps of THETA_STEP_DEG = 0.25 deg, anchored at the start's resting angle, over the arc
  from the start to the goal resting angle (the shorter one; ties, within 1e-9 rad, go forward
  through edge start+1), widened by ARC_MARGIN_DEG = 5 deg on both sides; every object edge
  whose resting angle lies in that window is a level of its own (an edge rest), and grid levels
  closer than a tenth of a step to one are dropped (so no grid level is a float tie between two
  lowest vertices). Anchoring at the start makes the rotated copies of one problem (the edge pairs
  of a regular polygon) sample identical states.
  Start and goal on the same edge (a slide along the palm): the arc is empty and the window is
  the 5 deg margin either side; the path runs along that edge's edge-rest family in X, through
  the vertex rests and flat samples beside it where a finger's contact has to change.
* X (the object centre's palm x): multiples of min(0.5, position bound / 1.5) over the top face
  widened by R on both sides (then filtered by the resting vertex being on the face).
* Every sample has a contact-mode signature: the set of its contact features, exactly as it was
  built. Palm: the object vertex it rests on (vertex rest) or both vertices of the resting edge
  (edge rest). Each finger: its touching pair, object vertex on link edge or link vertex on
  object edge (closed at a point), or "link face on object edge k" (flat; one feature whatever
  bounds the overlap: the contact is a segment whose ends move continuously along the family).
  A vertex rest with every finger at one point is a two-dimensional mode (theta and X free, the
  joints functions of them); with two fingers its signature also holds its *sheet*: the sign of
  det d(q_0, q_1) / d(theta, X / R), by central differences of SHEET_H = 1e-6 with the fingers
  re-closed. Where that determinant vanishes the three contact normals meet in one point, W is
  singular and the object is free to first order: a fold of the map from pose to joints, on
  whose two sides one hand configuration holds the object in two poses. A motion driven by the
  joints does not cross it predictably (the object is not held past it, or stays on its side:
  engine test MoveFingersTest.ThreeContactsDoNotCrossAFoldAtTheBalanceAngle), so the two sheets
  are two modes. A stable equilibrium at a balance angle needs exactly such concurrent normals
  (the finger forces' resultant vertical through the pivot), so the fold lies on the balance
  angle: the stable three-contact samples before it and after it are on different sheets, and
  only the flat-finger families cross it. Samples with |det| < FOLD_TOL = 1e-3 (at the fold) or
  whose touching pairs change within SHEET_H are left out.
* Two samples are close when theta differs by at most NEIGHBOUR_STEPS = 2 planner steps
  (2 x planner.step_deg, 3 deg by default), every joint angle by the same bound, and X by the
  position bound R x (that bound in radians) (0.052 R; 1.15 for R = 22); each bound to 1e-9.
  The object's y is a function of theta alone (it rests on the palm) with |dy| <= R |dtheta|, so
  it is within the position bound whenever theta is. Close samples are neighbours when
  (a) their signatures (with the sheet) are equal: both are stable with every force >= the
  margin, and the short motion between them, with the same contacts, is taken as stable. That
  assumes the contact forces, smooth functions of the pose within a mode, do not dip from
  >= MARGIN_REL |g| at both ends to below zero in between, i.e. that the neighbour bounds are
  small against the force gradient: no check is made between samples; the bounds are kept at 2
  planner steps (the engine's own step scale) and the margin at 1e-3 |g|;
  or (b) one sample passes to the other's signature by letting go of one contact (the other
  makes it): a palm vertex of an edge rest (the object tips onto the other vertex), or one end
  of a flat finger (the other end stays as a point contact: the finger turns off the edge onto
  the adjacent vertex, or its corner onto the edge). The sample with more contacts must balance
  g_ext with every force on the remaining contacts >= the margin and the letting-go contact's
  force zero: the smaller mode's equilibrium holds at that pose, which is where the contact
  breaks (or is made). (Non-negative forces on it would add nothing: every sample already has
  all its forces >= the margin.) Anything else, a finger touching with different features, a
  different resting vertex, two contacts changing at once, is not a neighbour. Two samples with
  the fingers at object vertices v3 and v4 of a short edge are thus joined only through the
  samples flat on edge v3-v4 between them; an edge rest is joined to the vertex rests tipping
  onto either of its vertices within the theta bound (edge rests are 1-D in X, sampled on the X
  grid; the vertex levels nearest a resting angle are within a theta step of it).
* Components come from a union-find over cells of half the bounds, one set of cells per mode:
  samples in cells at most one apart in every coordinate are neighbours for sure, cells two
  apart are compared sample by sample, cells farther apart never hold neighbours; the mode
  transitions (b) are found sample by sample over cells of the full bounds.
* The path length reported is the number of samples along a path found by breadth-first search
  over those cells (shortest in cell hops; an upper bound on the shortest path in samples).

Outputs (format `regrasp.feasibility/1`)
----------------------------------------
Per scene: scene, family, start_edge, goal_edge, direction (`forward`: rolling through edge
start+1, theta decreasing; `backward`), arc_deg, reachable, samples (stable samples), flat_samples
(of them, with a finger flat on an edge), modes (distinct signatures among them), transitions
(sample pairs joined by (b)), components, start_stable, goal_stable, path_samples
(reachable only, else null), start_component_size, goal_component_size, start_reach_deg (the
farthest the start's component gets toward the goal, degrees of theta progress from the start),
goal_reach_deg (the same from the goal toward the start), gap_deg (unreachable only: arc_deg
minus both reaches, the theta span neither side's component covers; negative when they overlap in
theta but still do not connect), error (a scene the reference cannot model, else null).

Command line
------------
  feasibility.py label SCENE.yaml [...] --json OUT.json [--jobs N]
  feasibility.py corpus --out DIR [--regrasp BINARY] [--seed S] [--jobs N]
      DIR/scenes/*.yaml (family regular-NN: regular N-gons, N = 4..12, circumradius 22, every
      edge pair i -> i+1 and i -> i+2, x = 0, the thesis hand; family random: `regrasp gen-scenes
      --count 100 --seed S`, default seed 1), DIR/labels.json and DIR/labels.csv.
  feasibility.py compare LABELS.json RESULTS_DIR [...] [--out REPORT.md]
      RESULTS_DIR holds RESULTS_DIR/<scene>/plan.json (as `regrasp plan SCENE --out
      RESULTS_DIR/<scene>` or `regrasp batch` write; a batch's summary.csv is read first), or is
      a `regrasp compare` output (compare.csv: one method per `<M>_status` column). Each method
      is labelled by its directory's name (parent/name when two share a name; `name:M` for a
      compare.csv). Prints (or writes) a markdown table with a row per family: pairs,
      reference-reachable, found by each method, found among the reference-reachable; then, per
      method, the pairs the reference marks reachable that it did not find, and those it found
      that the reference does not mark reachable (the reference is only sufficient).
Output is deterministic: scenes sorted by name, numbers rounded to 6 decimals.
"""
import argparse
import csv
import itertools
import json
import math
import multiprocessing
import pathlib
import re
import subprocess
import sys
import time

import numpy as np
import yaml

FORMAT = "regrasp.feasibility/1"
MARGIN_REL = 1e-3          # every contact force >= MARGIN_REL |g|
FORCE_TOL = 1e-12          # slack on the margin (and on the cone test's coefficients)
DET_TOL = 1e-9             # a 3-contact support with |det| below this is singular
THETA_STEP_DEG = 0.25
ARC_MARGIN_DEG = 5.0
X_STEP = 0.5
NEIGHBOUR_STEPS = 2
BOUND_TOL = 1e-9
FLAT_TOL = 1e-6            # rad: a flat touch must be the first touch to this
FLAT_DX = 0.5              # flat families: consecutive samples at most this x the position bound apart
TOUCH_TOL_REL = 1e-9       # touching at the open limit: within this x (1 + R + reach)
PEN_TOL_REL = 1e-9         # penetration tolerance x (1 + R)
ARC_TIE = 1e-9
CHUNK = 4096
SHEET_H = 1e-6             # rad, and x R: the central differences of the sheet test
FOLD_TOL = 1e-3            # |det dq/d(theta, X/R)| below this: the sample is at a fold
TWO_PI = 2.0 * math.pi

# Sample kinds.
VERTEX, EDGE, FLAT, START, GOAL = 0, 1, 2, 3, 4


class SceneError(ValueError):
    """A scene outside the reference's model (multi-link fingers, a rotated palm, ...)."""


def rotate(theta, pts):
    """Points pts (..., n, 2) rotated by theta (...,)."""
    c, s = np.cos(theta)[..., None], np.sin(theta)[..., None]
    x, y = pts[..., 0], pts[..., 1]
    return np.stack([c * x - s * y, s * x + c * y], -1)


def edge_frames(poly):
    """Per edge of a CCW polygon (n, 2): unit direction, unit outward normal, offset n.a,
    direction parameters of its two ends."""
    a, b = poly, np.roll(poly, -1, axis=0)
    d = b - a
    d = d / np.linalg.norm(d, axis=1)[:, None]
    n = np.stack([d[:, 1], -d[:, 0]], 1)
    return d, n, (n * a).sum(1), (d * a).sum(1), (d * b).sum(1)


def object_polygon(obj):
    """O-frame vertices of a scene `object`: its `polygon`, or the vertices of `regular`
    (vertex k at angle rotation + k 360/sides)."""
    if "polygon" in obj:
        return np.array(obj["polygon"], dtype=float)
    reg = obj["regular"]
    n, r = int(reg["sides"]), float(reg["circumradius"])
    rot0 = math.radians(float(reg.get("rotation_deg", 0.0)))
    return np.array([[r * math.cos(rot0 + 2 * math.pi * k / n), r * math.sin(rot0 + 2 * math.pi * k / n)]
                     for k in range(n)])


class Finger:
    def __init__(self, finger):
        if len(finger["links"]) != 1:
            raise SceneError(f"finger '{finger['name']}' has {len(finger['links'])} links; the reference "
                             "models single-link fingers only")
        self.name = finger["name"]
        self.base = np.array(finger["base"], dtype=float)
        self.lo, self.hi = (math.radians(float(v)) for v in finger["limits_deg"])
        self.poly = np.array(finger["links"][0]["polygon"], dtype=float)
        self.reach = float(np.linalg.norm(self.poly, axis=1).max())
        d, n, c, t0, t1 = edge_frames(self.poly)
        self.n, self.c, self.t0, self.t1 = n, c, t0, t1
        self.beta_e = np.arctan2(n[:, 1], n[:, 0])
        # Distance range of each edge's points from the joint (an object vertex reaches the edge
        # only at a distance within it).
        ends = np.stack([np.linalg.norm(self.poly, axis=1), np.linalg.norm(np.roll(self.poly, -1, axis=0), axis=1)], 1)
        self.edge_rmax = ends.max(1)
        self.edge_rmin = np.where((t0 <= 0) & (t1 >= 0), np.abs(c), ends.min(1))
        rho = np.linalg.norm(self.poly, axis=1)
        keep = rho > 1e-12
        self.u = self.poly[keep]
        self.u_index = np.nonzero(keep)[0]     # link vertex numbers (mode signatures)
        self.rho = rho[keep]
        self.beta_u = np.arctan2(self.u[:, 1], self.u[:, 0])
        # Inner faces: edge with outward normal (0, +1) leads a CCW sweep, (0, -1) a CW one.
        self.face = {}
        for direction, ny in ((1, 1.0), (-1, -1.0)):
            hit = [e for e in range(len(n)) if abs(n[e, 0]) < 1e-12 and abs(n[e, 1] - ny) < 1e-12]
            self.face[direction] = hit[0] if hit else None


class Model:
    """The scene as the reference sees it (see the module docstring for what is required)."""

    def __init__(self, scene):
        hand = scene["hand"]
        pose = hand["palm"].get("pose") or {}
        if any(float(pose.get(k, 0.0)) != 0.0 for k in ("x", "y", "theta_deg")):
            raise SceneError("the reference needs the palm pose to be the identity")
        g = [float(v) for v in scene.get("gravity", [0.0, -1.0])]
        if g[0] != 0.0 or g[1] >= 0.0:
            raise SceneError("the reference needs gravity (0, -|g|), perpendicular to the palm's top face")
        self.g = -g[1]
        palm = np.array(hand["palm"]["polygon"], dtype=float)
        _, n, _, _, _ = edge_frames(palm)
        top = [i for i in range(len(palm)) if abs(n[i, 0]) < 1e-9 and n[i, 1] > 0]
        if not top:
            raise SceneError("the palm has no top face")
        i = top[0]
        a, b = palm[i], palm[(i + 1) % len(palm)]
        self.y_top = float(a[1])
        self.top_lo, self.top_hi = float(min(a[0], b[0])), float(max(a[0], b[0]))
        self.fingers = [Finger(f) for f in hand["fingers"]]
        self.V = object_polygon(scene["object"])
        self.N = len(self.V)
        self.R = float(np.linalg.norm(self.V, axis=1).max())
        _, m0, _, _, _ = edge_frames(self.V)
        self.mu0 = np.arctan2(m0[:, 1], m0[:, 0])
        planner = scene.get("planner") or {}
        self.step = math.radians(float(planner.get("step_deg", 1.5)))
        self.bound_angle = NEIGHBOUR_STEPS * self.step
        self.bound_x = self.R * self.bound_angle
        self.x_step = min(X_STEP, self.bound_x / 1.5)
        self.margin = MARGIN_REL * self.g

    def rest_angle(self, edge):
        """Object angle at which edge `edge` faces straight down (rests on the palm)."""
        return -math.pi / 2.0 - float(self.mu0[edge])


# ----------------------------------------------------------------------------------------------
# Geometry, vectorised over poses.

def separation(A, B):
    """Separating-axis value of convex CCW polygons A (P, n, 2) and B (P, m, 2): > 0 apart,
    <= 0 minus the penetration depth. (Loops over the few edges, vectorised over the poses.)"""
    best = np.full(A.shape[0], -np.inf)
    for X, Y in ((A, B), (B, A)):
        Xx, Xy = np.ascontiguousarray(X[..., 0].T), np.ascontiguousarray(X[..., 1].T)   # (n, P)
        Yx, Yy = np.ascontiguousarray(Y[..., 0].T), np.ascontiguousarray(Y[..., 1].T)
        n = Xx.shape[0]
        for i in range(n):
            j = (i + 1) % n
            dx, dy = Xx[j] - Xx[i], Xy[j] - Xy[i]
            inv = 1.0 / np.sqrt(dx * dx + dy * dy)
            nx, ny = dy * inv, -dx * inv
            gap = (Yx * nx + Yy * ny).min(axis=0) - (Xx[i] * nx + Xy[i] * ny)
            np.maximum(best, gap, out=best)
    return best


def link_world(finger, q):
    """The finger's link polygon in the world at joint angles q (P,)."""
    return rotate(q, np.broadcast_to(finger.poly, q.shape + finger.poly.shape)) + finger.base


def close_finger(model, finger, theta, Wv, C, features=False):
    """Closes `finger` onto the object at poses with angle theta (P,), world vertices Wv (P, N, 2)
    and centre C (P, 2). Returns (ok, q, direction, point, normal): ok (P,) where the finger
    touches within its range without overlapping (or touching) at its open limit; q the touching
    joint angle; direction +1 (sweep from the lower limit) or -1; the contact point and its normal
    (the force on the object is along it). With features, also the touching pair (P, 3):
    (0, object vertex, link edge) or (1, link vertex, object edge)."""
    P = len(theta)
    cvec = C - finger.base
    phi_c = np.arctan2(cvec[:, 1], cvec[:, 0])
    wrap = lambda a: np.remainder(a + math.pi, TWO_PI) - math.pi  # noqa: E731
    from_lower = np.abs(wrap(phi_c - finger.lo)) >= np.abs(wrap(phi_c - finger.hi))
    direction = np.where(from_lower, 1.0, -1.0)
    ok = np.zeros(P, dtype=bool)
    q = np.zeros(P)
    point = np.zeros((P, 2))
    normal = np.zeros((P, 2))
    feat = np.full((P, 3), -1, dtype=np.int64)
    for d in (1.0, -1.0):
        idx = np.nonzero(direction == d)[0]
        if len(idx):
            ok[idx], q[idx], point[idx], normal[idx], feat[idx] = _close(model, finger, d, theta[idx], Wv[idx],
                                                                         C[idx])
    if features:
        return ok, q, direction, point, normal, feat
    return ok, q, direction, point, normal


def _close(model, finger, d, theta, Wv, C):
    """close_finger for poses that all sweep in direction d. Arrays are laid out (object vertex,
    pose) so that every operation runs along the poses."""
    P = len(theta)
    N = model.N
    q_open = finger.lo if d > 0 else finger.hi
    span = finger.hi - finger.lo
    lim = span + 1e-12
    tol_t = 1e-9 * (1.0 + model.R + finger.reach)
    bx, by = finger.base
    wx = np.ascontiguousarray(Wv[..., 0].T) - bx          # (N, P)
    wy = np.ascontiguousarray(Wv[..., 1].T) - by

    # Overlap or touch at the open limit: left out. Separating axes only where the object's
    # bounding circle comes near the link's bounding capsule.
    axis = np.array([math.cos(q_open), math.sin(q_open)])
    half = float(np.abs(finger.poly[:, 1]).max())
    length = float(finger.poly[:, 0].max())
    lo_x = min(0.0, float(finger.poly[:, 0].min()))
    cw = C - finger.base
    along = np.clip(cw @ axis, lo_x, length)
    dist = np.linalg.norm(cw - along[:, None] * axis[None, :], axis=1)
    ok_open = np.ones(P, dtype=bool)
    near = dist <= model.R + half + 1e-6
    if near.any():
        ii = np.nonzero(near)[0]
        sep = separation(Wv[ii], link_world(finger, np.full(len(ii), q_open)))
        ok_open[ii] = sep > TOUCH_TOL_REL * (1.0 + model.R + finger.reach)

    best_s = np.full(P, np.inf)
    best_code = np.full(P, -1)        # block * N + object index
    blocks = []                       # ("A", link edge) or ("B", link vertex)

    def take(s, cols, block):
        """Keeps, per pose, the earliest event of this block if it beats the earlier blocks."""
        bmin = s.min(axis=0)
        barg = s.argmin(axis=0)
        better = bmin < best_s[cols]
        c = cols[better]
        best_s[c] = bmin[better]
        best_code[c] = block * N + barg[better]

    # (A) object vertex j reaches link edge e: r cos(phi - q - beta_e) = c_e, q = phi - beta_e -
    # sigma psi. Entering the edge from outside needs sigma = -d (the other root is an exit).
    # Each block is computed on the poses with a vertex as far from the joint as the edge's points.
    sigma = -d
    r = np.sqrt(wx * wx + wy * wy)
    phi = np.arctan2(wy, wx)
    for e in range(len(finger.c)):
        c = finger.c[e]
        t_lo, t_hi = finger.t0[e] - tol_t, finger.t1[e] + tol_t
        if (sigma > 0 and finger.t1[e] <= 0) or (sigma < 0 and finger.t0[e] >= 0):
            continue     # t = sigma r sin(psi) has the wrong sign (t = 0 is the corner: a vertex event)
        inband = (r >= finger.edge_rmin[e] - tol_t) & (r <= finger.edge_rmax[e] + tol_t)
        cols = np.nonzero(inband.any(axis=0))[0]
        if not len(cols):
            continue
        everything = len(cols) == P
        rr = r if everything else r[:, cols]
        ratio = c / np.maximum(rr, 1e-300)
        okr = np.abs(ratio) <= 1.0
        psi = np.arccos(np.clip(ratio, -1.0, 1.0))
        qe = (phi if everything else phi[:, cols]) - finger.beta_e[e] - sigma * psi
        t = sigma * np.sqrt(np.maximum(rr * rr - c * c, 0.0))
        s = np.remainder(d * (qe - q_open), TWO_PI)
        s[~(okr & (t >= t_lo) & (t <= t_hi) & (s <= lim))] = np.inf
        take(s, cols, len(blocks))
        blocks.append(("A", e))

    # (B) link vertex i reaches object edge k: rho cos(q + beta_u - mu_k) = e_k, q = mu_k - beta_u
    # + sigma psi; entering the object needs sigma = d. Computed on the poses whose object spans
    # the vertex's distance from the joint.
    sigma = d
    mu = theta[None, :] + model.mu0[:, None]               # (N, P)
    mx, my = np.cos(mu), np.sin(mu)
    wx1, wy1 = np.roll(wx, -1, axis=0), np.roll(wy, -1, axis=0)
    ek = mx * wx + my * wy
    tk0 = -my * wx + mx * wy - tol_t
    tk1 = -my * wx1 + mx * wy1 + tol_t
    d_lo = np.hypot(cw[:, 0], cw[:, 1]) - model.R
    d_hi = r.max(axis=0)
    for i in range(len(finger.rho)):
        rho = finger.rho[i]
        cols = np.nonzero((d_lo <= rho + tol_t) & (d_hi >= rho - tol_t))[0]
        if not len(cols):
            continue
        everything = len(cols) == P
        ratio = (ek if everything else ek[:, cols]) / rho
        okr = np.abs(ratio) <= 1.0
        psi = np.arccos(np.clip(ratio, -1.0, 1.0))
        qi = (mu if everything else mu[:, cols]) - finger.beta_u[i] + sigma * psi
        t = sigma * rho * np.sin(psi)
        s = np.remainder(d * (qi - q_open), TWO_PI)
        good = okr & (t >= (tk0 if everything else tk0[:, cols])) & (t <= (tk1 if everything else tk1[:, cols]))
        s[~(good & (s <= lim))] = np.inf
        take(s, cols, len(blocks))
        blocks.append(("B", i))

    ok = ok_open & np.isfinite(best_s)
    smin = np.where(ok, best_s, 0.0)
    q = q_open + d * smin
    point = np.zeros((P, 2))
    normal = np.zeros((P, 2))
    feat = np.full((P, 3), -1, dtype=np.int64)
    block, j = np.divmod(np.maximum(best_code, 0), N)
    rows = np.arange(P)
    for b, (kind, idx) in enumerate(blocks):
        sel = ok & (block == b)
        if not sel.any():
            continue
        if kind == "A":
            feat[sel] = np.stack([np.zeros_like(j[sel]), j[sel], np.full_like(j[sel], idx)], 1)
            point[sel] = Wv[rows[sel], j[sel]]
            normal[sel] = rotate(q[sel], np.broadcast_to(finger.n[idx], (int(sel.sum()), 1, 2)))[:, 0, :]
        else:
            point[sel] = finger.base + rotate(q[sel], np.broadcast_to(finger.u[idx], (int(sel.sum()), 1, 2)))[:, 0, :]
            k = j[sel]
            feat[sel] = np.stack([np.ones_like(k), np.full_like(k, finger.u_index[idx]), k], 1)
            normal[sel] = -np.stack([mx[k, rows[sel]], my[k, rows[sel]]], -1)
    return ok, q, point, normal, feat


# ----------------------------------------------------------------------------------------------
# Equilibrium.

_SUBSETS = {}


def _subsets(k):
    if k not in _SUBSETS:
        _SUBSETS[k] = np.array(list(itertools.combinations(range(k), 3)), dtype=int)
    return _SUBSETS[k]


def wrenches(points, normals, centres, R):
    """Wrench matrices (P, 3, K): columns (n_x, n_y, (p - c) x n / R)."""
    rel = points - centres[:, None, :]
    moment = (rel[..., 0] * normals[..., 1] - rel[..., 1] * normals[..., 0]) / R
    return np.stack([normals[..., 0], normals[..., 1], moment], 1)


def stable_with_margin(W, g, margin):
    """(P,) bool: non-negative contact forces c >= margin (to FORCE_TOL) with W c = (0, g, 0),
    W (P, 3, K) of rank 3. Exact: for K = 3 the unique solution; for K > 3 the cone test
    W c' = b - margin W 1, c' >= 0 over every nonsingular 3-column support."""
    P, _, K = W.shape
    b = np.zeros((P, 3))
    b[:, 1] = g
    if K < 3:
        return np.zeros(P, dtype=bool)
    if K == 3:
        det = np.linalg.det(W)
        good = np.abs(det) > DET_TOL
        c = np.zeros((P, 3))
        if good.any():
            c[good] = np.linalg.solve(W[good], b[good][..., None])[..., 0]
        return good & np.all(c >= margin - FORCE_TOL, axis=1)
    bp = b - margin * W.sum(axis=2)
    out = np.zeros(P, dtype=bool)
    for sub in _subsets(K):
        Ws = W[:, :, sub]
        det = np.linalg.det(Ws)
        good = (np.abs(det) > DET_TOL) & ~out
        if not good.any():
            continue
        c = np.linalg.solve(Ws[good], bp[good][..., None])[..., 0]
        hit = np.all(c >= -FORCE_TOL, axis=1)
        idx = np.nonzero(good)[0]
        out[idx[hit]] = True
    return out


def max_min_force(points, normals, centre, g, R, cap=1e3):
    """The largest m (up to cap |g|) such that forces >= m balance g_ext, by bisection on the exact
    margin test; -1 when no non-negative forces (rank 3) balance it. For reports and tests."""
    W = wrenches(np.asarray(points, float)[None], np.asarray(normals, float)[None],
                 np.asarray(centre, float)[None], R)
    if not stable_with_margin(W, g, 0.0)[0]:
        return -1.0
    lo, hi = 0.0, cap * g
    if stable_with_margin(W, g, hi)[0]:
        return hi
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if stable_with_margin(W, g, mid)[0]:
            lo = mid
        else:
            hi = mid
    return lo


def contact_forces(points, normals, centre, g, R):
    """The unique balancing forces of exactly three contacts (or None if singular)."""
    W = wrenches(np.asarray(points, float)[None], np.asarray(normals, float)[None],
                 np.asarray(centre, float)[None], R)[0]
    if abs(np.linalg.det(W)) <= DET_TOL:
        return None
    return np.linalg.solve(W, np.array([0.0, g, 0.0]))


# ----------------------------------------------------------------------------------------------
# Configurations.

CODE_M = 4096      # feature codes: a palm vertex j is j; finger f's feature (t, a, b) is
                   # (1 + 3 f + t) CODE_M^2 + a CODE_M + b: t = 0 object vertex a on link edge b,
                   # 1 link vertex a on object edge b, 2 link face a flat on object edge b


def feature_code(f, feat):
    """Integer codes (P,) of finger f's features feat (P, 3) (see close_finger)."""
    feat = np.asarray(feat, dtype=np.int64)
    return (1 + 3 * f + feat[:, 0]) * CODE_M * CODE_M + feat[:, 1] * CODE_M + feat[:, 2]


# The mode feature that tells the two sheets of a vertex rest with point fingers apart (see
# sheets()): SHEET_CODE for det > 0, SHEET_CODE + 1 for det < 0. Above every contact code.
SHEET_CODE = 8 * CODE_M ** 3


def sheets(model, theta, X, pidx, codes):
    """The sheet of vertex-rest samples (theta, X) (P,) resting on palm vertex pidx (P,) with
    every finger closed at a point (touching pairs codes (P, 1 + F)): with two fingers, the
    sign of det d(q_0, q_1) / d(theta, X / R) (central differences of SHEET_H, the fingers
    re-closed onto the moved object resting on the same vertex); 0 where |det| < FOLD_TOL or a
    finger's touching pair changes within SHEET_H. Samples on opposite sheets with equal joint
    angles are two poses of one hand configuration: between them lies a fold of the map from
    object pose to joints, where the contacts' normals are concurrent and the object's motion
    under the fingers is not determined (docs/physics.md). With another number of fingers, 1
    everywhere (no fold to tell apart)."""
    P = len(theta)
    if len(model.fingers) != 2:
        return np.ones(P, dtype=np.int64)
    rows = np.arange(P)

    def close_all(th, x):
        U = rotate(th, np.broadcast_to(model.V, th.shape + model.V.shape))
        Y = model.y_top - U[rows, pidx, 1]
        Wv = U + np.stack([x, Y], -1)[:, None, :]
        C = np.stack([x, Y], -1)
        ok = np.ones(P, dtype=bool)
        q = np.zeros((P, 2))
        same = np.ones(P, dtype=bool)
        for f, finger in enumerate(model.fingers):
            okf, qf, _, _, _, feat = close_finger(model, finger, th, Wv, C, features=True)
            ok &= okf
            q[:, f] = qf
            same &= feature_code(f, feat) == codes[:, 1 + f]
        return ok & same, q

    h, hx = SHEET_H, SHEET_H * model.R
    ok = np.ones(P, dtype=bool)
    qs = []
    for dth, dx in ((h, 0.0), (-h, 0.0), (0.0, hx), (0.0, -hx)):
        okp, q = close_all(theta + dth, X + dx)
        ok &= okp
        qs.append(q)
    j_th = (qs[0] - qs[1]) / (2.0 * h)
    j_x = (qs[2] - qs[3]) / (2.0 * SHEET_H)      # per X / R
    det = j_th[:, 0] * j_x[:, 1] - j_th[:, 1] * j_x[:, 0]
    sheet = np.where(det > 0.0, 1, -1).astype(np.int64)
    sheet[~ok | (np.abs(det) < FOLD_TOL)] = 0
    return sheet


def describe_code(model, code):
    """A readable name of a feature code: 'palm v3', 'right v4/link e2', 'right link v2/e5',
    'right flat e2/e3'."""
    code = int(code)
    if code >= SHEET_CODE:
        return f"sheet {'+' if code == SHEET_CODE else '-'}"
    if code < CODE_M * CODE_M:
        return f"palm v{code}"
    hi, rest = divmod(code, CODE_M * CODE_M)
    f, t = divmod(hi - 1, 3)
    a, b = divmod(rest, CODE_M)
    name = model.fingers[f].name
    return [f"{name} v{a}/link e{b}", f"{name} link v{a}/e{b}", f"{name} flat e{a}/e{b}"][t]

def evaluate(model, theta, X, Y, palm_idx, flat=None):
    """Closes every finger onto the object at poses (theta, X, Y) (P,), resting on the palm at the
    object vertices palm_idx (P, 1 or 2), and tests stability. flat, if given, is
    (finger index, expected q (P,), face contact points (P, 2, 2), sweep direction, their touching
    pairs (P, 2, 3), (link face, object edge)) for samples with that finger lying flat: it must
    close in that direction and touch first at q (to FLAT_TOL), and its two face contacts replace
    the single one. Returns (stable (P,), q (P, F), codes (P, K), mcodes (P, K), drop (P, K)): per
    wrench column the touching pair (feature_code), the mode feature it belongs to (the pair;
    the flat feature for both columns of a flat finger), and whether the other columns alone
    balance g_ext with every force >= the margin (the column's contact can let go there;
    computed on stable samples only)."""
    P = len(theta)
    F = len(model.fingers)
    Wv = rotate(theta, np.broadcast_to(model.V, (P,) + model.V.shape)) + np.stack([X, Y], -1)[:, None, :]
    C = np.stack([X, Y], -1)
    ok = np.ones(P, dtype=bool)
    qs = np.zeros((P, F))
    pts, nrms, codes, mcodes = [], [], [], []
    rows = np.arange(P)
    for j in range(palm_idx.shape[1]):
        pts.append(Wv[rows, palm_idx[:, j]])
        nrms.append(np.broadcast_to(np.array([0.0, 1.0]), (P, 2)))
        codes.append(palm_idx[:, j].astype(np.int64))
        mcodes.append(codes[-1])
    for f, finger in enumerate(model.fingers):
        # Only where every earlier finger closed.
        ii = np.nonzero(ok)[0]
        q = np.zeros(P)
        direction = np.zeros(P)
        p = np.zeros((P, 2))
        n = np.zeros((P, 2))
        okf = np.zeros(P, dtype=bool)
        feat = np.full((P, 3), -1, dtype=np.int64)
        if len(ii):
            okf[ii], q[ii], direction[ii], p[ii], n[ii], feat[ii] = close_finger(model, finger, theta[ii], Wv[ii],
                                                                                 C[ii], features=True)
        ok &= okf
        qs[:, f] = q
        if flat is not None and flat[0] == f:
            fq, fpts, fdir = flat[1], flat[2], flat[3]
            ok &= (np.abs(q - fq) <= FLAT_TOL) & (direction == fdir)
            fn = np.stack([np.cos(fq + fdir * math.pi / 2), np.sin(fq + fdir * math.pi / 2)], -1)
            for j in range(2):
                pts.append(fpts[:, j])
                nrms.append(fn)
                codes.append(feature_code(f, flat[4][:, j]))
                mcodes.append(feature_code(f, np.tile(np.array([[2, flat[5][0], flat[5][1]]]), (P, 1))))
            qs[:, f] = fq
        else:
            pts.append(p)
            nrms.append(n)
            codes.append(feature_code(f, feat))
            mcodes.append(codes[-1])
    # Resting vertices on the top face.
    for j in range(palm_idx.shape[1]):
        px = Wv[rows, palm_idx[:, j], 0]
        ok &= (px >= model.top_lo - 1e-9) & (px <= model.top_hi + 1e-9)
    stable = np.zeros(P, dtype=bool)
    if ok.any():
        idx = np.nonzero(ok)[0]
        W = wrenches(np.stack(pts, 1)[idx], np.stack(nrms, 1)[idx], C[idx], model.R)
        stable[idx] = stable_with_margin(W, model.g, model.margin)
    if stable.any():
        idx = np.nonzero(stable)[0]
        pen_tol = PEN_TOL_REL * (1.0 + model.R)
        for f, finger in enumerate(model.fingers):
            sep = separation(Wv[idx], link_world(finger, qs[idx, f]))
            bad = sep < -pen_tol
            stable[idx[bad]] = False
    codes, mcodes = np.stack(codes, 1), np.stack(mcodes, 1)
    K = codes.shape[1]
    drop = np.zeros((P, K), dtype=bool)
    if stable.any():
        idx = np.nonzero(stable)[0]
        W = wrenches(np.stack(pts, 1)[idx], np.stack(nrms, 1)[idx], C[idx], model.R)
        for c in range(K):
            drop[idx, c] = stable_with_margin(W[:, :, np.arange(K) != c], model.g, model.margin)
    return stable, qs, codes, mcodes, drop


def rest_pose(model, theta, edge=None):
    """For angles theta (L,): (Y (L,), palm vertex indices (L, 1 or 2)) resting on the lowest
    vertex, or on edge `edge` (its two vertices) when given."""
    U = rotate(theta, np.broadcast_to(model.V, theta.shape + model.V.shape))
    if edge is None:
        i = np.argmin(U[..., 1], axis=1)
        Y = model.y_top - U[np.arange(len(theta)), i, 1]
        return Y, i[:, None]
    k1 = (edge + 1) % model.N
    Y = model.y_top - 0.5 * (U[:, edge, 1] + U[:, k1, 1])
    return Y, np.tile(np.array([[edge, k1]]), (len(theta), 1))


def grasp_pose(model, edge, x):
    """(theta, X, Y) of the scene grasp {palm_edge: edge, x}: the edge faces down, its midpoint at
    palm (x, y_top)."""
    theta = model.rest_angle(edge)
    mid = 0.5 * (model.V[edge] + model.V[(edge + 1) % model.N])
    c, s = math.cos(theta), math.sin(theta)
    mid_w = np.array([c * mid[0] - s * mid[1], s * mid[0] + c * mid[1]])
    return theta, x - mid_w[0], model.y_top - mid_w[1]


def grasp_sample(model, edge, x, full=False):
    """(stable, q (F,), (theta, X, Y)) of the scene grasp {palm_edge: edge, x}; with full, also
    its codes (K,), mcodes (K,) and drop (K,) (see evaluate)."""
    theta, X, Y = grasp_pose(model, edge, x)
    st, q, codes, mcodes, drop = evaluate(model, np.array([theta]), np.array([X]), np.array([Y]),
                                  np.array([[edge, (edge + 1) % model.N]]))
    if full:
        return bool(st[0]), q[0], (theta, X, Y), codes[0], mcodes[0], drop[0]
    return bool(st[0]), q[0], (theta, X, Y)


def flat_poses(model, theta, Y, f, k, direction, features=False):
    """Finger f lying flat on object edge k with its inner face for `direction`, at angles theta
    (L,) with the object's y = Y (L,): (valid (L,), q (L,), X (L,), face contact points (L, 2, 2)).
    q makes the face antiparallel to the edge's outward normal; X puts the edge on the face's
    line; the contacts are the ends of the overlap of face and edge (valid needs an overlap).
    With features, also the touching pair of each end (L, 2, 3), as close_finger names them: an
    end of the edge on the face is (0, object vertex, face), an end of the face on the edge
    (1, link vertex, k) (where both ends coincide, the object vertex)."""
    finger = model.fingers[f]
    e = finger.face[direction]
    L = len(theta)
    if e is None:
        return np.zeros(L, bool), np.zeros(L), np.zeros(L), np.zeros((L, 2, 2))
    mu = theta + model.mu0[k]
    beta = finger.beta_e[e]                  # +pi/2 or -pi/2
    q = (mu + math.pi) - beta
    # Into [lo, lo + 2 pi), robust to a q within 1e-9 of a limit (kept, then left to the sweep).
    q = finger.lo - 1e-9 + np.remainder(q - finger.lo + 1e-9, TWO_PI)
    valid = q <= finger.hi + 1e-9
    nW = np.stack([np.cos(q + beta), np.sin(q + beta)], -1)   # = -m_k
    Uk = rotate(theta, np.broadcast_to(model.V[k], (L, 2))[:, None, :])[:, 0, :]
    Uk1 = rotate(theta, np.broadcast_to(model.V[(k + 1) % model.N], (L, 2))[:, None, :])[:, 0, :]
    rel = np.stack([Uk[:, 0] - finger.base[0], Uk[:, 1] + Y - finger.base[1]], -1)
    nx = nW[:, 0]
    valid &= np.abs(nx) > 1e-6
    X = (finger.c[e] - (nW[:, 1] * rel[:, 1]) - nx * rel[:, 0]) / np.where(np.abs(nx) > 1e-6, nx, 1.0)
    # Overlap of the face segment and the edge along the face direction.
    a, b = finger.poly[e], finger.poly[(e + 1) % len(finger.poly)]
    Fa = finger.base + rotate(q, np.broadcast_to(a, (L, 2))[:, None, :])[:, 0, :]
    Fb = finger.base + rotate(q, np.broadcast_to(b, (L, 2))[:, None, :])[:, 0, :]
    Ea = Uk + np.stack([X, Y], -1)
    Eb = Uk1 + np.stack([X, Y], -1)
    u = np.stack([-nW[:, 1], nW[:, 0]], -1)
    tf = np.stack([(Fa * u).sum(1), (Fb * u).sum(1)], 1)
    te = np.stack([(Ea * u).sum(1), (Eb * u).sum(1)], 1)
    lo = np.maximum(tf.min(1), te.min(1))
    hi = np.minimum(tf.max(1), te.max(1))
    valid &= hi - lo > 1e-9 * (1.0 + model.R)
    off = (Fa * nW).sum(1)
    pts = np.stack([u * lo[:, None] + nW * off[:, None], u * hi[:, None] + nW * off[:, None]], 1)
    if not features:
        return valid, q, X, pts
    kv = np.array([k, (k + 1) % model.N])
    fv = np.array([e, (e + 1) % len(finger.poly)])
    ends = []
    for pick, obj_end in ((np.argmin, te.min(1) >= tf.min(1)), (np.argmax, te.max(1) <= tf.max(1))):
        ov, lv = kv[pick(te, axis=1)], fv[pick(tf, axis=1)]
        ends.append(np.where(obj_end[:, None], np.stack([np.zeros(L, np.int64), ov, np.full(L, e)], 1),
                             np.stack([np.ones(L, np.int64), lv, np.full(L, k)], 1)))
    return valid, q, X, pts, np.stack(ends, 1)


# ----------------------------------------------------------------------------------------------
# Sampling one pair.

def arc(model, start_edge, goal_edge):
    """(sigma, arc length rad, direction name): theta = theta_start + sigma s for s in [0, arc]."""
    ts, tg = model.rest_angle(start_edge), model.rest_angle(goal_edge)
    fwd = float(np.remainder(ts - tg, TWO_PI))
    bwd = float(np.remainder(tg - ts, TWO_PI))
    if start_edge == goal_edge:
        return -1.0, 0.0, "forward"
    if fwd <= bwd + ARC_TIE:
        return -1.0, fwd, "forward"
    return 1.0, bwd, "backward"


def levels(model, start_edge, goal_edge):
    """(s (L,), edge (L,), sigma, arc, direction): progress levels; edge >= 0 marks an edge rest."""
    sigma, A, direction = arc(model, start_edge, goal_edge)
    ts = model.rest_angle(start_edge)
    step = math.radians(THETA_STEP_DEG)
    margin = math.radians(ARC_MARGIN_DEG)
    edge_s, edge_k = [], []
    for k in range(model.N):
        if k == start_edge:
            s0 = 0.0
        elif k == goal_edge:
            s0 = A
        else:
            s0 = float(np.remainder(sigma * (model.rest_angle(k) - ts), TWO_PI))
        for s in (s0, s0 - TWO_PI, s0 + TWO_PI):
            if -margin <= s <= A + margin:
                edge_s.append(s)
                edge_k.append(k)
    # The window's ends, robust to the last bits of A (rotated copies of one problem differ there).
    k_lo = -int(math.floor(margin / step + 1e-9))
    k_hi = int(math.floor((A + margin) / step + 1e-9))
    grid = np.arange(k_lo, k_hi + 1) * step
    es = np.array(edge_s)
    if len(es):
        near = np.abs(grid[:, None] - es[None, :]).min(axis=1) < 0.1 * step
        grid = grid[~near]
    s = np.concatenate([grid, es])
    kind = np.concatenate([np.full(len(grid), -1), np.array(edge_k, dtype=int)])
    order = np.lexsort((kind, s))
    return s[order], kind[order], sigma, A, direction


def sample_pair(model, start, goal):
    """Every sample of the pair (start, goal) = ((edge, x), (edge, x)). Returns a dict of arrays:
    s, theta, X, q (n, F), kind, stable, codes, mcodes and drop (n, 2 + 2 F; see evaluate;
    padded with -1 and False); plus sigma, arc, direction."""
    s_lv, edge_lv, sigma, A, direction = levels(model, start[0], goal[0])
    ts = model.rest_angle(start[0])
    theta_lv = ts + sigma * s_lv
    xs = np.arange(math.ceil((model.top_lo - model.R) / model.x_step),
                   math.floor((model.top_hi + model.R) / model.x_step) + 1) * model.x_step
    out = {"s": [], "theta": [], "X": [], "q": [], "kind": [], "stable": [], "codes": [], "mcodes": [],
           "drop": []}
    kmax = 2 + 2 * len(model.fingers)

    def add(s, theta, X, q, kind, stable, codes, mcodes, drop):
        pad = kmax - codes.shape[1]
        out["codes"].append(np.pad(codes, ((0, 0), (0, pad)), constant_values=-1))
        out["mcodes"].append(np.pad(mcodes, ((0, 0), (0, pad)), constant_values=-1))
        out["drop"].append(np.pad(drop, ((0, 0), (0, pad)), constant_values=False))
        out["s"].append(s)
        out["theta"].append(theta)
        out["X"].append(X)
        out["q"].append(q)
        out["kind"].append(np.full(len(s), kind))
        out["stable"].append(stable)

    # Palm samples: grid levels (vertex rests) and edge levels (edge rests), every X.
    groups = [(edge_lv < 0, None)] + [(edge_lv == k, k) for k in sorted(set(edge_lv[edge_lv >= 0].tolist()))]
    for mask, edge in groups:
        if not mask.any():
            continue
        th = theta_lv[mask]
        Y, pidx = rest_pose(model, th, edge)
        sl = s_lv[mask]
        # Keep only X whose resting vertices can be on the face (cheap filter before closing).
        U = rotate(th, np.broadcast_to(model.V, th.shape + model.V.shape))
        pxs = np.stack([U[np.arange(len(th)), pidx[:, j], 0] for j in range(pidx.shape[1])], 1)
        Lg, Xg = np.meshgrid(np.arange(len(th)), xs, indexing="ij")
        Lg, Xg = Lg.ravel(), Xg.ravel()
        px = pxs[Lg] + Xg[:, None]
        keep = np.all((px >= model.top_lo - 1e-9) & (px <= model.top_hi + 1e-9), axis=1)
        Lg, Xg = Lg[keep], Xg[keep]
        for c0 in range(0, len(Lg), CHUNK):
            li, xv = Lg[c0:c0 + CHUNK], Xg[c0:c0 + CHUNK]
            st, q, codes, mcodes, drop = evaluate(model, th[li], xv, Y[li], pidx[li])
            if edge is None:
                # A vertex rest with point fingers is a two-dimensional mode: its sheet is part
                # of the signature, and a sample at a fold is left out.
                sheet = np.zeros(len(li), dtype=np.int64)
                ii = np.nonzero(st)[0]
                if len(ii):
                    sheet[ii] = sheets(model, th[li][ii], xv[ii], pidx[li][ii, 0], codes[ii])
                st &= sheet != 0
                codes = np.column_stack([codes, np.full(len(li), -1, dtype=np.int64)])
                mcodes = np.column_stack([mcodes, np.where(sheet < 0, SHEET_CODE + 1, SHEET_CODE)])
                drop = np.column_stack([drop, np.zeros(len(li), dtype=bool)])
            add(sl[li], th[li], xv, q, VERTEX if edge is None else EDGE, st, codes, mcodes, drop)

    # Flat-finger families: one X per level, finger, object edge and sweep direction; on the
    # vertex-rest levels refined in theta wherever X moves by more than FLAT_DX x the position
    # bound between two levels with the same resting vertex (X varies as 1 / sin of the finger
    # angle), so that consecutive flat samples are neighbours.
    for mask, edge in groups:
        if not mask.any():
            continue
        th0 = theta_lv[mask]
        Y0, pidx0 = rest_pose(model, th0, edge)
        sl0 = s_lv[mask]
        for f in range(len(model.fingers)):
            for k in range(model.N):
                for d in (1, -1):
                    valid0, _, X0, _ = flat_poses(model, th0, Y0, f, k, d)
                    if not valid0.any():
                        continue
                    sl = sl0
                    if edge is None and len(sl0) > 1:
                        dx = np.abs(np.diff(X0))
                        pair = valid0[:-1] & valid0[1:] & (pidx0[:-1, 0] == pidx0[1:, 0])
                        n_sub = np.where(pair, np.ceil(dx / (FLAT_DX * model.bound_x) - 1e-9), 1).astype(int)
                        n_sub = np.clip(n_sub, 1, 64)
                        if (n_sub > 1).any():
                            extra = [sl0[j] + (sl0[j + 1] - sl0[j]) * np.arange(1, n_sub[j]) / n_sub[j]
                                     for j in np.nonzero(n_sub > 1)[0]]
                            sl = np.sort(np.concatenate([sl0] + extra))
                    th = ts + sigma * sl
                    Y, pidx = rest_pose(model, th, edge)
                    valid, q, X, pts, ends = flat_poses(model, th, Y, f, k, d, features=True)
                    if not valid.any():
                        continue
                    i = np.nonzero(valid)[0]
                    st, qq, codes, mcodes, drop = evaluate(
                        model, th[i], X[i], Y[i], pidx[i],
                        flat=(f, q[i], pts[i], float(d), ends[i], (model.fingers[f].face[d], k)))
                    add(sl[i], th[i], X[i], qq, FLAT, st, codes, mcodes, drop)

    # Start and goal.
    for kind, (edge, x), s in ((START, start, 0.0), (GOAL, goal, A)):
        st, q, (theta, X, _), codes, mcodes, drop = grasp_sample(model, edge, x, full=True)
        add(np.array([s]), np.array([theta]), np.array([X]), q[None, :], kind, np.array([st]), codes[None],
            mcodes[None], drop[None])

    res = {k: np.concatenate(v) for k, v in out.items()}
    res.update(sigma=sigma, arc=A, direction=direction)
    return res


# ----------------------------------------------------------------------------------------------
# Connectivity.

def _roots(parent):
    while True:
        pp = parent[parent]
        if np.array_equal(pp, parent):
            return parent
        parent = pp


def _union(parent, a, b):
    while len(a):
        parent = _roots(parent)
        ra, rb = parent[a], parent[b]
        m = ra != rb
        if not m.any():
            break
        ra, rb, a, b = ra[m], rb[m], a[m], b[m]
        np.minimum.at(parent, np.maximum(ra, rb), np.minimum(ra, rb))
    return _roots(parent)


def modes(codes, mcodes, drop):
    """Contact-mode signatures of samples with touching pairs codes, mode features mcodes (n, K)
    (-1: no column) and drop flags (see evaluate). A signature is the set of mode features.
    Returns (mode (n,): ids numbered in order of first appearance, so that a relabelling of the
    object's vertices that keeps the sample order keeps the ids; links (sample (m,), mode (m,)):
    letting go of one contact of sample i whose column may let go there (drop) leaves the
    signature of the given mode (some sample has it): a palm vertex or a point contact is
    removed, one end of a flat finger leaves the other end's point contact; signatures (list of
    sorted code tuples, by id))."""
    ids, sigs, mode = {}, [], np.zeros(len(codes), dtype=np.int64)
    rows = [signature(r) for r in mcodes]
    for i, sig in enumerate(rows):
        if sig not in ids:
            ids[sig] = len(sigs)
            sigs.append(sig)
        mode[i] = ids[sig]
    li, lm = [], []
    for i in range(len(codes)):
        for sub in let_go(codes[i], mcodes[i], drop[i]):
            # Into a two-dimensional mode on either sheet (the close samples are on one).
            for sig in (sub, tuple(sorted(sub + (SHEET_CODE,))), tuple(sorted(sub + (SHEET_CODE + 1,)))):
                m = ids.get(sig)
                if m is not None:
                    li.append(i)
                    lm.append(m)
    return mode, (np.array(li, dtype=np.int64), np.array(lm, dtype=np.int64)), sigs


def signature(mcodes):
    """The contact-mode signature (sorted tuple of mode features) of one sample's mcodes."""
    return tuple(sorted({int(c) for c in mcodes if c >= 0}))


def let_go(codes, mcodes, drop):
    """The signatures one sample passes to by letting go of one contact whose column may let go
    (drop): a palm vertex or a point contact is removed; one end of a flat finger leaves the
    other end's touching pair as a point contact."""
    out = []
    for c in np.nonzero(np.asarray(drop) & (np.asarray(codes) >= 0))[0]:
        keep = [int(v) for k, v in enumerate(mcodes) if k != c and 0 <= v < SHEET_CODE]
        if mcodes[c] != codes[c]:
            other = [k for k in range(len(mcodes)) if k != c and mcodes[k] == mcodes[c]]
            keep.remove(int(mcodes[c]))
            keep.append(int(codes[other[0]]))
        out.append(tuple(sorted(set(keep))))
    return out


def neighbour_rule(model, a, b):
    """The neighbour rule for two samples a, b (dicts with theta, X, q (F,), codes, mcodes, drop;
    see evaluate), written out pair by pair (the graph applies it by cells): close (every bound,
    to BOUND_TOL) and either the same signature, or one passes to the other's by letting go of
    one contact (let_go)."""
    d = np.concatenate([[a["theta"] - b["theta"], a["X"] - b["X"]], np.asarray(a["q"]) - np.asarray(b["q"])])
    bounds = np.array([model.bound_angle, model.bound_x] + [model.bound_angle] * len(model.fingers))
    if not np.all(np.abs(d) <= bounds + BOUND_TOL):
        return False
    sa, sb = signature(a["mcodes"]), signature(b["mcodes"])
    return sa == sb or strip_sheet(sa) in let_go(b["codes"], b["mcodes"], b["drop"]) or \
        strip_sheet(sb) in let_go(a["codes"], a["mcodes"], a["drop"])


def strip_sheet(sig):
    """A signature without its sheet feature."""
    return tuple(c for c in sig if c < SHEET_CODE)


def close_pairs(coords, bounds, group, who, target):
    """Sample pairs (i, j) with i = who[e], group[j] = target[e] and |coords_i - coords_j| <=
    bounds + BOUND_TOL in every coordinate (cells of the full bounds, neighbouring cells
    compared sample by sample)."""
    n, D = coords.shape
    if not len(who) or n == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    tb = bounds + BOUND_TOL
    cell = np.floor(coords / tb).astype(np.int64)
    cell -= cell.min(axis=0) - 1
    size = cell.max(axis=0) + 2
    radix = np.cumprod(np.concatenate([[1], size[:-1]])).astype(np.int64)
    total = int(np.prod(size))
    base = (cell * radix).sum(1)
    key = base + group * total
    order = np.argsort(key, kind="stable")
    sk = key[order]
    ekey = base[who] + target * total
    out_i, out_j = [], []
    for o in itertools.product((-1, 0, 1), repeat=D):
        nk = ekey + int((np.array(o) * radix).sum())
        lo, hi = np.searchsorted(sk, nk, "left"), np.searchsorted(sk, nk, "right")
        cnt = hi - lo
        if not cnt.any():
            continue
        e = np.repeat(np.arange(len(who)), cnt)
        j = order[np.repeat(lo - np.cumsum(cnt) + cnt, cnt) + np.arange(cnt.sum())]
        i = who[e]
        close = np.all(np.abs(coords[i] - coords[j]) <= tb, axis=1)
        out_i.append(i[close])
        out_j.append(j[close])
    return np.concatenate(out_i), np.concatenate(out_j)


def connect(coords, bounds, group=None, pairs=None):
    """Components of the samples coords (n, D) under |coord_d - coord'_d| <= bounds_d + BOUND_TOL
    for every d, among samples of one group (default: one group), plus the sample pairs `pairs`
    ((i, j) arrays; mode transitions). Returns (component label per sample (the smallest cell
    id of the component, as an index into cells), cell id per sample, cell edges (a, b, kind, i,
    j)): kind 0 for cells at most one apart (any samples are neighbours), 1 for a sample pair
    (i, j) compared or given."""
    n, D = coords.shape
    if n == 0:
        return np.zeros(0, int), np.zeros(0, int), []
    if group is None:
        group = np.zeros(n, dtype=np.int64)
    tb = bounds + BOUND_TOL
    h = tb / 2.0
    # Cells are centred on 0 (not bounded there): the start and goal sit at X = 0 up to rounding,
    # and the grids' values are multiples of their steps; none falls on a cell boundary.
    cell = np.floor(coords / h + 0.5).astype(np.int64)
    cell -= cell.min(axis=0) - 2
    size = cell.max(axis=0) + 3
    radix = np.cumprod(np.concatenate([[1], size[:-1]])).astype(np.int64)
    # A cell per (group, cell): offsets of at most 2 cells never leave a group's block.
    key = (cell * radix).sum(1) + group * int(np.prod(size))
    ukey, inv = np.unique(key, return_inverse=True)
    C = len(ukey)
    parent = np.arange(C)
    order = np.argsort(inv, kind="stable")
    counts = np.bincount(inv, minlength=C)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    edges = []

    def offsets(r):
        for o in itertools.product(range(-r, r + 1), repeat=D):
            o = np.array(o)
            nz = np.nonzero(o)[0]
            if len(nz) and o[nz[0]] > 0 and np.abs(o).max() == r:
                yield o

    for o in offsets(1):
        nk = ukey + int((o * radix).sum())
        j = np.searchsorted(ukey, nk)
        j = np.minimum(j, C - 1)
        hit = ukey[j] == nk
        a, b = np.nonzero(hit)[0], j[hit]
        if len(a):
            parent = _union(parent, a, b)
            edges.append((a, b, np.zeros(len(a), int), -np.ones(len(a), int), -np.ones(len(a), int)))
    for o in offsets(2):
        nk = ukey + int((o * radix).sum())
        j = np.searchsorted(ukey, nk)
        j = np.minimum(j, C - 1)
        hit = ukey[j] == nk
        a, b = np.nonzero(hit)[0], j[hit]
        if not len(a):
            continue
        parent = _roots(parent)
        diff = parent[a] != parent[b]
        a, b = a[diff], b[diff]
        if not len(a):
            continue
        # Every sample pair of the cell pairs.
        na, nb = counts[a], counts[b]
        tot = na * nb
        pair = np.repeat(np.arange(len(a)), tot)
        local = np.arange(tot.sum()) - np.repeat(np.cumsum(tot) - tot, tot)
        ia = order[starts[a][pair] + local // nb[pair]]
        ib = order[starts[b][pair] + local % nb[pair]]
        close = np.all(np.abs(coords[ia] - coords[ib]) <= tb, axis=1)
        if close.any():
            pa, ia, ib = pair[close], ia[close], ib[close]
            # One linking pair per cell pair: the first in order.
            first = np.unique(pa, return_index=True)[1]
            pa, ia, ib = pa[first], ia[first], ib[first]
            parent = _union(parent, a[pa], b[pa])
            edges.append((a[pa], b[pa], np.ones(len(pa), int), ia, ib))
    if pairs is not None and len(pairs[0]):
        ia, ib = pairs
        a, b = inv[ia], inv[ib]
        # One linking pair per cell pair: the first given.
        first = np.unique(a * C + b, return_index=True)[1]
        first.sort()
        ia, ib, a, b = ia[first], ib[first], a[first], b[first]
        parent = _union(parent, a, b)
        edges.append((a, b, np.ones(len(a), int), ia, ib))
    parent = _roots(parent)
    return parent[inv], inv, edges


def cell_path(n_cells, edges, start_cell, goal_cell, inv, start_sample, goal_sample):
    """Samples along a shortest path in cell hops from the start's cell to the goal's (list of
    sample indices, start and goal included), or None."""
    if start_cell == goal_cell:
        return [start_sample] if start_sample == goal_sample else [start_sample, goal_sample]
    if not edges:
        return None
    a = np.concatenate([e[0] for e in edges])
    b = np.concatenate([e[1] for e in edges])
    kind = np.concatenate([e[2] for e in edges])
    ia = np.concatenate([e[3] for e in edges])
    ib = np.concatenate([e[4] for e in edges])
    # Both directions.
    src = np.concatenate([a, b])
    dst = np.concatenate([b, a])
    ekind = np.concatenate([kind, kind])
    ei = np.concatenate([ia, ib])
    ej = np.concatenate([ib, ia])
    order = np.lexsort((dst, src))
    src, dst, ekind, ei, ej = src[order], dst[order], ekind[order], ei[order], ej[order]
    ptr = np.searchsorted(src, np.arange(n_cells + 1))
    prev_edge = np.full(n_cells, -1)
    seen = np.zeros(n_cells, bool)
    seen[start_cell] = True
    frontier = np.array([start_cell])
    while len(frontier) and not seen[goal_cell]:
        lo, hi = ptr[frontier], ptr[frontier + 1]
        cnt = hi - lo
        eidx = np.repeat(lo - np.cumsum(cnt) + cnt, cnt) + np.arange(cnt.sum())
        nxt = dst[eidx]
        fresh = ~seen[nxt]
        eidx, nxt = eidx[fresh], nxt[fresh]
        if not len(nxt):
            break
        # Deterministic: the smallest edge index reaching each new cell.
        uniq, first = np.unique(nxt, return_index=True)
        o = np.lexsort((eidx, nxt))
        eidx_sorted, nxt_sorted = eidx[o], nxt[o]
        _, first = np.unique(nxt_sorted, return_index=True)
        prev_edge[uniq] = eidx_sorted[first]
        seen[uniq] = True
        frontier = uniq
    if not seen[goal_cell]:
        return None
    hops = []
    c = goal_cell
    while c != start_cell:
        e = prev_edge[c]
        hops.append(e)
        c = src[e]
    hops.reverse()
    members = np.argsort(inv, kind="stable")
    counts = np.bincount(inv, minlength=n_cells)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    path = [start_sample]
    for h_i, e in enumerate(hops):
        if ekind[e] == 1:
            if path[-1] != ei[e]:
                path.append(int(ei[e]))
            path.append(int(ej[e]))
        else:
            last = h_i == len(hops) - 1
            if last:
                path.append(goal_sample)
            elif ekind[hops[h_i + 1]] == 1:
                path.append(int(ei[hops[h_i + 1]]))
            else:
                path.append(int(members[starts[dst[e]]]))
    if path[-1] != goal_sample:
        path.append(goal_sample)
    return path


# ----------------------------------------------------------------------------------------------
# Labels.

def family_of(name):
    m = re.match(r"(regular-\d+)-", name)
    if m:
        return m.group(1)
    if name.startswith("gen-"):
        return "random"
    return "other"


def label_scene_dict(scene, detail=False):
    """The label of one parsed scene (see the module docstring for its keys). With detail, also
    a dict of the stable samples (canonical order; None when the scene is refused or has none):
    model, theta, X, q, kind, codes, mcodes (with the sheet feature), drop, mode, sigs, comp,
    path (sample indices, or None)."""
    out, info = _label(scene)
    return (out, info) if detail else out


def _label(scene):
    name = scene["name"]
    start, goal = scene["start"], scene["goal"]
    se, ge = int(start["palm_edge"]), int(goal["palm_edge"])
    out = {"scene": name, "family": family_of(name), "start_edge": se, "goal_edge": ge,
           "direction": None, "arc_deg": None, "reachable": False, "samples": 0, "flat_samples": 0,
           "modes": 0, "transitions": 0, "components": 0, "start_stable": False, "goal_stable": False,
           "path_samples": None,
           "start_component_size": 0, "goal_component_size": 0, "start_reach_deg": None,
           "goal_reach_deg": None, "gap_deg": None, "error": None}
    try:
        model = Model(scene)
    except SceneError as err:
        out["error"] = str(err)
        return out, None
    res = sample_pair(model, (se, float(start.get("x", 0.0))), (ge, float(goal.get("x", 0.0))))
    A = res["arc"]
    out["direction"] = res["direction"]
    out["arc_deg"] = round(math.degrees(A), 6)
    st = res["stable"]
    idx = np.nonzero(st)[0]
    # A canonical order (progress, kind, X, joints), so that tie-breaks (and mode ids) do not
    # depend on edge numbering.
    qcols = tuple(res["q"][idx, f] for f in range(res["q"].shape[1]))
    idx = idx[np.lexsort(qcols[::-1] + (res["X"][idx], res["kind"][idx], res["s"][idx]))]
    kinds = res["kind"][idx]
    out["samples"] = int(len(idx))
    out["flat_samples"] = int((kinds == FLAT).sum())
    si = np.nonzero(kinds == START)[0]
    gi = np.nonzero(kinds == GOAL)[0]
    out["start_stable"] = bool(len(si))
    out["goal_stable"] = bool(len(gi))
    if not len(idx):
        return out, None
    coords = np.column_stack([res["s"][idx], res["X"][idx], res["q"][idx]])
    bounds = np.array([model.bound_angle, model.bound_x] + [model.bound_angle] * len(model.fingers))
    mode, (who, target), sigs = modes(res["codes"][idx], res["mcodes"][idx], res["drop"][idx])
    out["modes"] = len(sigs)
    pi, pj = close_pairs(coords, bounds, mode, who, target)
    out["transitions"] = int(len(pi))
    comp, inv, edges = connect(coords, bounds, mode, (pi, pj))
    out["components"] = int(len(np.unique(comp)))
    info = {"model": model, "theta": res["theta"][idx], "X": res["X"][idx], "q": res["q"][idx],
            "kind": kinds, "codes": res["codes"][idx], "mcodes": res["mcodes"][idx], "drop": res["drop"][idx],
            "mode": mode, "sigs": sigs,
            "comp": comp, "path": None}
    s_deg = np.degrees(res["s"][idx])
    if len(si):
        cs = comp[si[0]]
        members = comp == cs
        out["start_component_size"] = int(members.sum())
        out["start_reach_deg"] = round(float(s_deg[members].max()), 6)
    if len(gi):
        cg = comp[gi[0]]
        members = comp == cg
        out["goal_component_size"] = int(members.sum())
        out["goal_reach_deg"] = round(float(math.degrees(A) - s_deg[members].min()), 6)
    if len(si) and len(gi) and comp[si[0]] == comp[gi[0]]:
        out["reachable"] = True
        path = cell_path(int(inv.max()) + 1, edges, int(inv[si[0]]), int(inv[gi[0]]), inv,
                         int(si[0]), int(gi[0]))
        out["path_samples"] = None if path is None else len(path)
        info["path"] = path
    else:
        reach_s = out["start_reach_deg"] if out["start_reach_deg"] is not None else 0.0
        reach_g = out["goal_reach_deg"] if out["goal_reach_deg"] is not None else 0.0
        out["gap_deg"] = round(math.degrees(A) - reach_s - reach_g, 6)
    return out, info


def label_scene_file(path):
    with open(path) as fh:
        scene = yaml.safe_load(fh)
    return label_scene_dict(scene)


def parameters():
    return {"margin_rel": MARGIN_REL, "theta_step_deg": THETA_STEP_DEG, "arc_margin_deg": ARC_MARGIN_DEG,
            "x_step": X_STEP, "neighbour_steps": NEIGHBOUR_STEPS, "flat_tol_rad": FLAT_TOL,
            "penetration_tol_rel": PEN_TOL_REL}


def label_files(paths, jobs):
    paths = [str(p) for p in paths]
    if jobs > 1 and len(paths) > 1:
        with multiprocessing.Pool(jobs) as pool:
            labels = pool.map(label_scene_file, paths, chunksize=1)
    else:
        labels = [label_scene_file(p) for p in paths]
    return sorted(labels, key=lambda d: d["scene"])


def dump_json(obj, path):
    text = json.dumps(obj, indent=2) + "\n"
    pathlib.Path(path).write_text(text)


CSV_COLUMNS = ("scene", "family", "start_edge", "goal_edge", "direction", "arc_deg", "reachable", "samples",
               "flat_samples", "modes", "transitions", "components", "start_stable", "goal_stable", "path_samples",
               "start_reach_deg", "goal_reach_deg", "gap_deg", "error")


def dump_csv(labels, path):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(CSV_COLUMNS)
        for lab in labels:
            w.writerow(["" if lab[c] is None else (str(lab[c]).lower() if isinstance(lab[c], bool) else lab[c])
                        for c in CSV_COLUMNS])


# ----------------------------------------------------------------------------------------------
# Corpus.

THESIS_SCENE = """format: regrasp.scene/1
name: {name}
description: "{description}"
gravity: [0.0, -1.0]
hand:
  palm:
    pose: {{x: 0, y: 0, theta_deg: 0}}
    polygon: [[-50, -10], [50, -10], [50, 0], [-50, 0]]
  fingers:
    - name: right
      base: [35, 0]
      limits_deg: [20, 170]
      links:
        - length: 60
          polygon: [[0, -3], [60, -3], [60, 3], [0, 3]]
    - name: left
      base: [-35, 0]
      limits_deg: [10, 160]
      links:
        - length: 60
          polygon: [[0, -3], [60, -3], [60, 3], [0, 3]]
object:
  regular: {{sides: {sides}, circumradius: 22, rotation_deg: 0}}
start: {{palm_edge: {start}, x: 0}}
goal:  {{palm_edge: {goal}, x: 0}}
planner:
  spokes: 12
  contact_epsilon: 0.05
  step_deg: 1.5
  min_step_deg: 0.005
  max_nodes: 20000
  time_limit_s: 60
  joint_speed_deg_s: 10
"""


def regular_scenes():
    """(name, text) of family regular-NN: N = 4..12, pairs i -> i+1 and i -> i+2 (mod N)."""
    out = []
    for n in range(4, 13):
        for step in (1, 2):
            for i in range(n):
                j = (i + step) % n
                name = f"regular-{n:02d}-e{i}-e{j}"
                desc = (f"Regular {n}-gon (circumradius 22), edge {i} to edge {j} on the palm; "
                        "feasibility corpus.")
                out.append((name, THESIS_SCENE.format(name=name, description=desc, sides=n, start=i, goal=j)))
    return out


def default_regrasp():
    return str(pathlib.Path(__file__).resolve().parents[2] / "build" / "bin" / "regrasp")


def corpus(out_dir, regrasp, seed, jobs):
    out_dir = pathlib.Path(out_dir)
    scenes = out_dir / "scenes"
    scenes.mkdir(parents=True, exist_ok=True)
    files = []
    for name, text in regular_scenes():
        p = scenes / f"{name}.yaml"
        p.write_text(text)
        files.append(p)
    gen = subprocess.run([regrasp, "gen-scenes", "--count", "100", "--seed", str(seed), "--out", str(scenes),
                          "--force"], capture_output=True, text=True)
    if gen.returncode != 0:
        raise SystemExit(f"feasibility.py: error: gen-scenes failed: {gen.stderr.strip()}")
    version = subprocess.run([regrasp, "--version"], capture_output=True, text=True).stdout.strip()
    files += sorted(scenes.glob(f"gen-{seed}-*.yaml"))
    t0 = time.monotonic()
    labels = label_files(files, jobs)
    elapsed = time.monotonic() - t0
    doc = {"format": FORMAT, "parameters": parameters(),
           "random": {"command": f"regrasp gen-scenes --count 100 --seed {seed}", "seed": seed,
                      "engine_version": version},
           "labels": labels}
    dump_json(doc, out_dir / "labels.json")
    dump_csv(labels, out_dir / "labels.csv")
    return labels, elapsed


# ----------------------------------------------------------------------------------------------
# Compare.

def read_results(directory, scenes):
    """[(label suffix, {scene: status})] of one results directory: the methods' `<M>_status`
    columns of a `regrasp compare` compare.csv (one entry per method), else the rows of a batch
    summary.csv, completed by <dir>/<scene>/plan.json; 'missing' where nothing says."""
    directory = pathlib.Path(directory)
    compare_csv = directory / "compare.csv"
    if compare_csv.exists():
        with open(compare_csv, newline="") as fh:
            rows = list(csv.DictReader(fh))
        methods = [c[:-len("_status")] for c in (rows[0].keys() if rows else []) if c.endswith("_status")]
        out = []
        for m in methods:
            status = {row["scene"]: row[f"{m}_status"] for row in rows}
            out.append((m, {s: status.get(s, "missing") for s in scenes}))
        return out
    status = {}
    summary = directory / "summary.csv"
    if summary.exists():
        with open(summary, newline="") as fh:
            for row in csv.DictReader(fh):
                status[row["scene"]] = row["status"]
    for s in scenes:
        if s in status:
            continue
        plan = directory / s / "plan.json"
        if plan.exists():
            try:
                status[s] = json.loads(plan.read_text()).get("status", "unreadable")
            except ValueError:
                status[s] = "unreadable"
        else:
            status[s] = "missing"
    return [(None, status)]


def compare(labels_path, dirs):
    """The markdown report of `compare` (see the module docstring)."""
    doc = json.loads(pathlib.Path(labels_path).read_text())
    labels = doc["labels"]
    names = [lab["scene"] for lab in labels]
    paths = [pathlib.Path(d).resolve() for d in dirs]
    bases = [p.name for p in paths]
    methods = []
    for p in paths:
        base = p.name if bases.count(p.name) == 1 else f"{p.parent.name}/{p.name}"
        for suffix, st in read_results(p, names):
            methods.append((base if suffix is None else f"{base}:{suffix}", st))
    families = sorted({lab["family"] for lab in labels})
    lines = [f"Reference: {labels_path} ({doc.get('format')}; a sufficient-condition heuristic: "
             "reachable means dense stable states connected by small moves join start and goal).", "",
             "| family | pairs | reference-reachable | " + " | ".join(f"found by {m}" for m, _ in methods) +
             " | " + " | ".join(f"{m}: found and reachable" for m, _ in methods) + " |",
             "|---|---|---|" + "---|" * (2 * len(methods))]
    for fam in families + ["all"]:
        labs = [lab for lab in labels if fam == "all" or lab["family"] == fam]
        reach = [lab for lab in labs if lab["reachable"]]
        found = [sum(st[lab["scene"]] == "found" for lab in labs) for _, st in methods]
        both = [sum(st[lab["scene"]] == "found" for lab in reach) for _, st in methods]
        name = f"**{fam}**" if fam == "all" else fam
        lines.append(f"| {name} | {len(labs)} | {len(reach)} | " + " | ".join(map(str, found)) + " | " +
                     " | ".join(map(str, both)) + " |")
    lines.append("")
    for m, st in methods:
        missed = [lab["scene"] for lab in labels if lab["reachable"] and st[lab["scene"]] != "found"]
        extra = [lab["scene"] for lab in labels if not lab["reachable"] and st[lab["scene"]] == "found"]
        lines.append(f"### {m}: reference-reachable, not found ({len(missed)})")
        lines.append("")
        lines.extend(f"- {s} ({st[s]})" for s in missed)
        lines.append("")
        lines.append(f"### {m}: found, not reference-reachable ({len(extra)})")
        lines.append("")
        lines.extend(f"- {s}" for s in extra)
        lines.append("")
    return "\n".join(lines)


# ----------------------------------------------------------------------------------------------

def main(argv=None):
    ap = argparse.ArgumentParser(prog="feasibility.py", description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("label", help="label scene files")
    p.add_argument("scenes", nargs="+")
    p.add_argument("--json", required=True)
    p.add_argument("--jobs", type=int, default=1)
    p = sub.add_parser("corpus", help="write and label the feasibility corpus")
    p.add_argument("--out", required=True)
    p.add_argument("--regrasp", default=default_regrasp())
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--jobs", type=int, default=2)
    p = sub.add_parser("compare", help="compare labels with plan results")
    p.add_argument("labels")
    p.add_argument("results", nargs="+")
    p.add_argument("--out")
    args = ap.parse_args(argv)
    if args.cmd == "label":
        labels = label_files(args.scenes, args.jobs)
        dump_json({"format": FORMAT, "parameters": parameters(), "labels": labels}, args.json)
        for lab in labels:
            print(f"{lab['scene']}: {'reachable' if lab['reachable'] else 'unreachable'}, "
                  f"{lab['samples']} samples, {lab['components']} components")
        return 0
    if args.cmd == "corpus":
        labels, elapsed = corpus(args.out, args.regrasp, args.seed, args.jobs)
        fams = sorted({lab["family"] for lab in labels})
        for fam in fams:
            labs = [lab for lab in labels if lab["family"] == fam]
            print(f"{fam}: {len(labs)} pairs, {sum(lab['reachable'] for lab in labs)} reachable")
        print(f"labelled {len(labels)} scenes in {elapsed:.1f} s; wrote {args.out}/labels.json, labels.csv")
        return 0
    text = compare(args.labels, args.results)
    if args.out:
        pathlib.Path(args.out).write_text(text + "\n")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
