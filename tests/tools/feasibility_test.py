#!/usr/bin/env python3
"""Checks of the feasibility reference (tests/tools/feasibility.py) against expectations worked
out by hand, not taken from the reference itself:

* equilibrium: a square resting flat on the palm pushed by two horizontal side contacts carries
  0.5 |g| on each palm contact whatever the squeeze, so the largest smallest force is 0.5 |g|;
  three contacts (a palm vertex off-centre, two horizontal pushes) have the unique forces
  (1, 0.5, 0.5) |g| worked out from the force and moment balance, and the mirrored pushes
  (-0.5 each) are not stable; contacts whose wrenches span only two dimensions are not stable;
* closing a finger: the square of scenes/square.yaml lying on edge 0 is touched first by the
  finger's inner face at its top corner, at phi - asin(3 / r) (r, phi: the corner seen from the
  base), and the left finger at the mirror angle; a tall thin bar is touched by the finger's tip
  corner on its side face, at acos(-30 / rho) - beta (rho, beta: the tip corner's polar
  coordinates in the link), with the side's inward normal;
* a flat finger: a square of side 30 turned 30 deg onto a vertex has the right finger flat on its
  edge 1 at q = 120 deg and object x = 35 - v1_x - (3 + v1_y / 2) / (sqrt(3) / 2) (the edge's
  line at the face's distance 3 from the base), which is also the first touch of the sweep;
* the closed-form first touch agrees (1e-9 rad) with a plain sweep of the finger in 0.02 deg steps
  until the separating axes report an overlap, then bisection, on random heptagon poses;
* the start grasp of scenes/square.yaml is a stable sample, and the start and goal joint angles
  of every shipped thesis-hand scene match `regrasp inspect` (1e-9 rad): the reference places
  grasps exactly as the scene format says;
* unreachable by hand: the triangle of scenes/triangle.yaml held by one finger only. Every
  contact but the finger's is on the palm with normal +y, and the finger's contact normal
  either has an x component (it alone would have to balance it: its force is 0, below the
  margin) or is vertical (the wrenches then have rank 2): no stable sample, not reachable;
* the rotated copies of one problem (edge pairs 0 -> 1 and 2 -> 3 of a regular pentagon) get the
  same label, sample for sample;
* the sheets of a two-dimensional mode: the octagon's stable samples on one palm vertex with
  point fingers lie on one sheet before its balance angle and on the other after it (a stable
  equilibrium at the balance needs concurrent normals, a singular W); samples across it are not
  neighbours; at the balance angle itself a three-contact grasp's finger forces are zero for any
  X (the palm's force through the centre balances gravity alone, and W is non-singular), and at
  X = 0 the grasp is its own mirror image, so its three normals meet on the vertical through the
  pivot and W is singular;
* `label` twice gives the same JSON bytes; `compare` counts found plans from a directory of plan
  files, from a batch summary.csv and from each method of a `regrasp compare` compare.csv, labels
  them by their directories, and lists the reference-reachable pairs a method missed.

Usage: feasibility_test.py REGRASP_BINARY PROJECT_ROOT
"""
import json
import math
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
import yaml

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import feasibility as fz  # noqa: E402
from tool_test_support import check, finish, run_program  # noqa: E402

REGRASP, ROOT = pathlib.Path(sys.argv[1]).resolve(), pathlib.Path(sys.argv[2]).resolve()
SCRIPT = pathlib.Path(__file__).resolve().parent / "feasibility.py"
PYTHON = sys.executable


def load(name):
    return yaml.safe_load((ROOT / "scenes" / name).read_text())


def near(a, b, tol):
    return bool(np.all(np.abs(np.asarray(a, float) - np.asarray(b, float)) <= tol))


def check_equilibrium():
    up = [0.0, 1.0]
    # Square of side 20 on the palm (centre (0, 10)), squeezed by two side contacts.
    pts = [[-10, 0], [10, 0], [-10, 10], [10, 10]]
    nrm = [up, up, [1, 0], [-1, 0]]
    m = fz.max_min_force(pts, nrm, [0, 10], 1.0, 10.0)
    check(abs(m - 0.5) < 1e-9, f"square on the palm, two side contacts: max-min force {m}, expected 0.5")
    W = fz.wrenches(np.array([pts], float), np.array([nrm], float), np.array([[0.0, 10.0]]), 10.0)
    check(bool(fz.stable_with_margin(W, 1.0, 1e-3)[0]), "square with side contacts: not stable at the margin")
    check(not fz.stable_with_margin(W, 1.0, 0.6)[0], "square with side contacts: stable with every force >= 0.6")
    # Three contacts: palm vertex at (-5, 0), pushes at (-10, 5) to the right and (10, 15) to the left.
    c = fz.contact_forces([[-5, 0], [-10, 5], [10, 15]], [up, [1, 0], [-1, 0]], [0, 10], 1.0, 10.0)
    check(c is not None and near(c, [1.0, 0.5, 0.5], 1e-12), f"three contacts: forces {c}, expected (1, 0.5, 0.5)")
    W = fz.wrenches(np.array([[[-5, 0], [-10, 5], [10, 15]]], float), np.array([[up, [1, 0], [-1, 0]]], float),
                    np.array([[0.0, 10.0]]), 10.0)
    check(bool(fz.stable_with_margin(W, 1.0, 1e-3)[0]), "three contacts (1, 0.5, 0.5): not stable")
    c = fz.contact_forces([[-5, 0], [-10, 15], [10, 5]], [up, [1, 0], [-1, 0]], [0, 10], 1.0, 10.0)
    check(c is not None and near(c, [1.0, -0.5, -0.5], 1e-12), f"mirrored pushes: forces {c}, expected (1, -0.5, -0.5)")
    check(fz.max_min_force([[-5, 0], [-10, 15], [10, 5]], [up, [1, 0], [-1, 0]], [0, 10], 1.0, 10.0) < 0,
          "mirrored pushes: balanced by non-negative forces")
    # Rank 2: a pivot under the centre and two horizontal pushes at its height.
    check(fz.max_min_force([[0, 0], [-10, 10], [10, 10]], [up, [1, 0], [-1, 0]], [0, 10], 1.0, 10.0) < 0,
          "pivot under the centre with horizontal pushes (rank 2): stable")


def check_closing():
    scene = load("square.yaml")
    model = fz.Model(scene)
    stable, q, (theta, X, Y) = fz.grasp_sample(model, 0, 0.0)
    half = 21.0 / math.sqrt(2.0)
    # Top-right corner (half, 2 half) seen from the right base (35, 0).
    dx, dy = half - 35.0, 2 * half
    expected = math.atan2(dy, dx) - math.asin(3.0 / math.hypot(dx, dy))
    check(abs(q[0] - expected) < 1e-9, f"square: right finger at {math.degrees(q[0])} deg, "
          f"expected {math.degrees(expected)} (face on the top corner)")
    check(abs(q[1] - (math.pi - expected)) < 1e-9, f"square: left finger at {math.degrees(q[1])} deg, "
          f"expected the mirror {180 - math.degrees(expected)}")
    check(stable, "square.yaml start grasp: not a stable sample")
    check(abs(X) < 1e-9 and abs(Y - half) < 1e-9, f"square start pose ({X}, {Y}), expected (0, {half})")

    # A bar 10 wide and 80 tall on the palm: the right finger's tip corner (60, 3) meets its side
    # x = 5 where 35 + rho cos(q + beta) = 5.
    bar = dict(scene, object={"polygon": [[-5, -40], [5, -40], [5, 40], [-5, 40]]})
    model = fz.Model(bar)
    theta, X, Y = fz.grasp_pose(model, 0, 0.0)
    Wv = fz.rotate(np.array([theta]), model.V[None]) + np.array([X, Y])
    ok, qq, direction, point, normal = fz.close_finger(model, model.fingers[0], np.array([theta]), Wv,
                                                       np.array([[X, Y]]))
    rho, beta = math.hypot(60, 3), math.atan2(3, 60)
    expected = math.acos(-30.0 / rho) - beta
    tip_y = rho * math.sin(expected + beta)
    check(bool(ok[0]) and direction[0] == 1 and abs(qq[0] - expected) < 1e-9,
          f"bar: right finger touches at {math.degrees(qq[0])} deg, expected {math.degrees(expected)} (tip corner)")
    check(near(point[0], [5.0, tip_y], 1e-9) and near(normal[0], [-1.0, 0.0], 1e-12),
          f"bar: contact {point[0]} normal {normal[0]}, expected (5, {tip_y}) normal (-1, 0)")


def check_flat():
    scene = load("square.yaml")
    flat = dict(scene, object={"polygon": [[-15, -15], [15, -15], [15, 15], [-15, 15]]})
    model = fz.Model(flat)
    theta = math.radians(30.0)
    c, s = math.cos(theta), math.sin(theta)
    v0 = (-15 * c + 15 * s, -15 * s - 15 * c)      # the lowest vertex
    v1 = (15 * c + 15 * s, 15 * s - 15 * c)
    Y = -v0[1]
    # Face normal (cos 210, sin 210); v1 + (X, Y) on the line n . (p - (35, 0)) = 3.
    X_hand = 35.0 - v1[0] - (3.0 + 0.5 * (v1[1] + Y)) / (math.sqrt(3.0) / 2.0)
    valid, q, X, pts = fz.flat_poses(model, np.array([theta]), np.array([Y]), 0, 1, 1)
    check(bool(valid[0]) and abs(q[0] - math.radians(120.0)) < 1e-12,
          f"flat: right finger at {math.degrees(q[0])} deg on edge 1, expected 120")
    check(abs(X[0] - X_hand) < 1e-9, f"flat: object x {X[0]}, expected {X_hand} by hand")
    # The flat touch is the sweep's first touch; its contacts are v1 and v2.
    Wv = fz.rotate(np.array([theta]), model.V[None]) + np.array([X[0], Y])
    ok, qq, _, _, _ = fz.close_finger(model, model.fingers[0], np.array([theta]), Wv, np.array([[X[0], Y]]))
    check(bool(ok[0]) and abs(qq[0] - math.radians(120.0)) < 1e-9,
          f"flat: the closing sweep touches first at {math.degrees(qq[0])} deg, expected 120")
    v2 = Wv[0, 2]
    got = sorted(map(tuple, np.round(pts[0], 9)))
    want = sorted(map(tuple, np.round([Wv[0, 1], v2], 9)))
    check(got == want, f"flat: contacts {got}, expected the edge's ends {want}")


def check_against_inspect():
    for name in ("square.yaml", "heptagon.yaml", "triangle.yaml", "pentagon.yaml", "dodecagon.yaml",
                 "irregular.yaml", "hexagon-roll.yaml", "heptagon-slide.yaml"):
        scene = load(name)
        model = fz.Model(scene)
        res = run_program(REGRASP, "inspect", ROOT / "scenes" / name, "--json")
        if not check(res.returncode == 0, f"inspect {name}: exit {res.returncode}"):
            continue
        grasps = json.loads(res.stdout)["grasps"]
        for which in ("start", "goal"):
            g = scene[which]
            _, q, (theta, X, Y) = fz.grasp_sample(model, int(g["palm_edge"]), float(g.get("x", 0.0)))
            eng = grasps[which]
            dtheta = math.remainder(theta - eng["object"]["theta_rad"], 2 * math.pi)
            check(near(q, eng["joints_rad"], 1e-9) and abs(dtheta) < 1e-12 and
                  near([X, Y], [eng["object"]["x"], eng["object"]["y"]], 1e-9),
                  f"{name} {which}: reference joints {q.tolist()} pose ({X}, {Y}, {theta}), inspect "
                  f"{eng['joints_rad']} {eng['object']}")


def check_one_finger():
    scene = load("triangle.yaml")
    one = dict(scene, hand=dict(scene["hand"], fingers=scene["hand"]["fingers"][:1]))
    lab = fz.label_scene_dict(one)
    check(lab["error"] is None and not lab["reachable"] and lab["samples"] == 0 and not lab["start_stable"],
          f"triangle held by one finger: {lab}, expected unreachable with no stable sample")


def check_sweep():
    """The closed-form first touch against a plain sweep: joint 0 stepped by 0.02 deg from the open
    limit until the separating axes report an overlap, then bisected (random resting poses of the
    heptagon; both fingers)."""
    model = fz.Model(load("heptagon.yaml"))
    rng = np.random.default_rng(7)
    P = 120
    theta = rng.uniform(-math.pi, math.pi, P)
    X = rng.uniform(-30.0, 30.0, P)
    Y, _ = fz.rest_pose(model, theta)
    Wv = fz.rotate(theta, np.broadcast_to(model.V, (P,) + model.V.shape)) + np.stack([X, Y], -1)[:, None, :]
    for f, finger in enumerate(model.fingers):
        ok, q, direction, _, _ = fz.close_finger(model, finger, theta, Wv, np.stack([X, Y], -1))
        sep = lambda a: fz.separation(Wv, fz.link_world(finger, a))  # noqa: E731
        q_open = np.where(direction > 0, finger.lo, finger.hi)
        span, step = finger.hi - finger.lo, math.radians(0.02)
        lo, hit = q_open.copy(), np.full(P, np.nan)
        done = sep(q_open) <= 1e-9
        k = 0
        while not done.all() and k * step < span:
            k += 1
            b = q_open + direction * min(k * step, span)
            new = ~done & (sep(b) <= 0)
            hit[new] = b[new]
            done |= new
            lo = np.where(done, lo, b)
        found = ~np.isnan(hit)
        hi = np.where(found, hit, lo)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            apart = sep(mid) > 0
            lo, hi = np.where(found & apart, mid, lo), np.where(found & ~apart, mid, hi)
        bad = (found != ok) | (found & (np.abs(lo - q) > 1e-9))
        check(not bad.any() and ok.sum() > P // 2,
              f"finger {f}: the closed-form first touch differs from the sweep at {int(bad.sum())} of {P} poses "
              f"({int(ok.sum())} touch)")


def check_symmetry():
    texts = dict(fz.regular_scenes())
    strip = lambda d: {k: v for k, v in d.items() if k not in ("scene", "start_edge", "goal_edge")}  # noqa: E731
    la = fz.label_scene_dict(yaml.safe_load(texts["regular-05-e0-e1"]))
    for i in range(1, 5):
        lb = fz.label_scene_dict(yaml.safe_load(texts[f"regular-05-e{i}-e{(i + 1) % 5}"]))
        check(strip(la) == strip(lb), f"regular pentagon 0->1 and {i}->{(i + 1) % 5} differ: {la} / {lb}")
    check(la["start_stable"] and la["goal_stable"] and la["samples"] > 1000 and la["modes"] > 1,
          f"regular pentagon 0->1: {la}")


def sample(info, i):
    return {k: info[k][i] for k in ("theta", "X", "q", "codes", "mcodes", "drop")}


def close_pair(info, mi, mj, ok_i=None):
    """The closest pair (i, j) in the bounds' norm of a sample of modes mi (passing ok_i) and one
    of modes mj (lists of mode ids), and its distance in bounds (<= 1: within every bound); None
    if a mode is empty."""
    model = info["model"]
    bounds = np.array([model.bound_angle, model.bound_x] + [model.bound_angle] * len(model.fingers))
    coords = np.column_stack([info["theta"], info["X"], info["q"]]) / bounds
    ii = np.nonzero(np.isin(info["mode"], mi))[0]
    if ok_i is not None:
        ii = ii[[ok_i(i) for i in ii]]
    jj = np.nonzero(np.isin(info["mode"], mj))[0]
    if not len(ii) or not len(jj):
        return None
    d = np.abs(coords[ii][:, None, :] - coords[jj][None, :, :]).max(axis=2)
    a, b = np.unravel_index(np.argmin(d), d.shape)
    return int(ii[a]), int(jj[b]), float(d[a, b])


def check_modes():
    """The neighbour rule respects contact modes (hexagon-roll: the irregular hexagon pivoting on
    its vertex 2, the left finger on vertex 0, the right finger on vertex 3 or vertex 4)."""
    lab, info = fz.label_scene_dict(load("hexagon-roll.yaml"), detail=True)
    model = info["model"]
    code = lambda f, t, a, b: int(fz.feature_code(f, np.array([[t, a, b]]))[0])  # noqa: E731
    right_face = model.fingers[0].face[1]
    left = code(1, 0, 0, model.fingers[1].face[-1])
    at3 = tuple(sorted((2, code(0, 0, 3, right_face), left)))
    at4 = tuple(sorted((2, code(0, 0, 4, right_face), left)))
    flat = tuple(sorted((2, code(0, 2, right_face, 3), left)))       # flat on edge 3 = v3-v4
    ids = {}  # a signature without its sheet -> its mode ids (a two-dimensional mode has two sheets)
    for k, sig in enumerate(info["sigs"]):
        ids.setdefault(fz.strip_sheet(sig), []).append(k)
    if not check(all(s in ids for s in (at3, at4, flat)),
                 f"hexagon-roll: modes {at3} {at4} {flat} not all sampled"):
        return
    # Finger at v3 and at v4, within every bound of each other: not neighbours.
    i, j, d = close_pair(info, ids[at3], ids[at4])
    check(d <= 1.0 and not fz.neighbour_rule(model, sample(info, i), sample(info, j)),
          f"hexagon-roll: right finger at v3 (sample {i}) and at v4 ({j}), {d} bounds apart: "
          f"neighbours {fz.neighbour_rule(model, sample(info, i), sample(info, j))}")
    # Point contact at v3 and flat on edge 3 where the v4 end can let go: neighbours; where it
    # cannot (v4's column not droppable), not.
    v4col = lambda i: info["drop"][i][list(info["codes"][i]).index(code(0, 0, 4, right_face))]  # noqa: E731
    got = close_pair(info, ids[flat], ids[at3], ok_i=lambda i: bool(v4col(i)))
    check(got is not None and got[2] <= 1.0 and
          fz.neighbour_rule(model, sample(info, got[0]), sample(info, got[1])),
          f"hexagon-roll: flat on edge 3 next to the point contact at v3: {got}")
    got = close_pair(info, ids[flat], ids[at3], ok_i=lambda i: not v4col(i))
    if got is not None and got[2] <= 1.0:
        check(not fz.neighbour_rule(model, sample(info, got[0]), sample(info, got[1])),
              f"hexagon-roll: flat sample {got[0]} whose v4 end cannot let go joins the v3 sample {got[1]}")
    # Both shipped plannable scenes are reachable, and every step of the path obeys the rule.
    slide = fz.label_scene_dict(load("heptagon-slide.yaml"))
    check(lab["reachable"] and slide["reachable"], f"hexagon-roll {lab['reachable']}, heptagon-slide "
          f"{slide['reachable']}: the engine plans both")
    path = info["path"] or []
    bad = [(a, b) for a, b in zip(path, path[1:])
           if not fz.neighbour_rule(model, sample(info, a), sample(info, b))]
    sigs = {fz.strip_sheet(info["sigs"][info["mode"][i]]) for i in path}
    check(len(path) > 2 and not bad and at3 in sigs and at4 in sigs and flat in sigs,
          f"hexagon-roll path {path}: steps breaking the rule {bad}; modes {len(sigs)}")


def check_sheets():
    """The octagon of the thesis hand (R 22) rolling from edge 0 to edge 1 pivots on vertex 1;
    its balance angle, with the centre straight above vertex 1, is -135 deg. With the object on
    one palm vertex and each finger at one point, a stable equilibrium at the balance angle needs
    the two finger forces' resultant to pass through the pivot and be vertical: the three normals
    meet in one point, so W is singular there (a fold of the pose-to-joints map). Hence every
    such sample before the balance angle (theta > -135 deg) lies on one sheet and every one after
    it on the other, whatever the fingers touch; two of them across the balance are never
    neighbours, however close their joint angles (the engine's quasi-static step does not carry
    the object across either: quasi_static_test.cc)."""
    texts = dict(fz.regular_scenes())
    lab, info = fz.label_scene_dict(yaml.safe_load(texts["regular-08-e0-e1"]), detail=True)
    on_v1 = np.array([info["kind"][i] == fz.VERTEX and int(info["codes"][i][0]) == 1 for i in range(len(info["kind"]))])
    sheet = np.array([fz.SHEET_CODE in info["mcodes"][i] for i in range(len(info["kind"]))])
    th = np.degrees(info["theta"])
    before, after = on_v1 & (th > -135.0), on_v1 & (th < -135.0)
    check(before.sum() > 100 and after.sum() > 100, f"octagon: {before.sum()} / {after.sum()} samples on vertex 1")
    check(len(set(sheet[before])) == 1 and len(set(sheet[after])) == 1 and sheet[before][0] != sheet[after][0],
          f"octagon: sheets before the balance {set(sheet[before])}, after {set(sheet[after])}")
    # A pair in one contact mode but on opposite sides: within every bound, not neighbours.
    model = info["model"]
    bounds = np.array([model.bound_angle, model.bound_x] + [model.bound_angle] * len(model.fingers))
    coords = np.column_stack([info["theta"], info["X"], info["q"]]) / bounds
    ia, ib = np.nonzero(before)[0], np.nonzero(after)[0]
    d = np.abs(coords[ia][:, None, :] - coords[ib][None, :, :]).max(axis=2)
    strip = lambda i: fz.strip_sheet(fz.signature(info["mcodes"][i]))  # noqa: E731
    same = np.array([[strip(a) == strip(b) for b in ib] for a in ia])
    d[~same] = np.inf
    a, b = np.unravel_index(np.argmin(d), d.shape)
    i, j = int(ia[a]), int(ib[b])
    check(d[a, b] <= 1.0 and not fz.neighbour_rule(model, sample(info, i), sample(info, j)),
          f"octagon: samples {i} and {j} across the balance ({th[i]:.2f} / {th[j]:.2f} deg, {d[a, b]:.3f} bounds "
          f"apart) are neighbours")
    # At the balance angle: forces (1, 0, 0) |g| off the mirror line, a singular W on it.
    sc = yaml.safe_load(texts["regular-08-e0-e1"])
    model = fz.Model(sc)
    theta = np.full(3, math.radians(-135.0))
    Y, pidx = fz.rest_pose(model, theta)
    check(bool(np.all(pidx[:, 0] == 1)), f"octagon at -135 deg rests on {pidx[:, 0]}, not vertex 1")
    X = np.array([0.0, 0.5, -0.5])
    Wv = fz.rotate(theta, np.broadcast_to(model.V, (3,) + model.V.shape)) + np.stack([X, Y], -1)[:, None, :]
    C = np.stack([X, Y], -1)
    pts, nrms = [Wv[:, 1]], [np.tile([0.0, 1.0], (3, 1))]
    for finger in model.fingers:
        ok, _, _, p, n = fz.close_finger(model, finger, theta, Wv, C)
        check(bool(ok.all()), "octagon at -135 deg: a finger does not close")
        pts.append(p)
        nrms.append(n)
    W = fz.wrenches(np.stack(pts, 1), np.stack(nrms, 1), C, model.R)
    check(abs(np.linalg.det(W[0])) < 1e-9, f"octagon at the balance, X = 0: det W = {np.linalg.det(W[0]):.3g}, not 0")
    for k in (1, 2):
        c = fz.contact_forces(np.stack(pts, 1)[k], np.stack(nrms, 1)[k], C[k], model.g, model.R)
        check(c is not None and near(c, [model.g, 0.0, 0.0], 1e-9),
              f"octagon at the balance, X = {X[k]}: forces {c}, not (|g|, 0, 0)")


def check_cli():
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        scenes = [ROOT / "scenes" / "hexagon-roll.yaml", ROOT / "scenes" / "square.yaml"]
        outs = []
        for k in range(2):
            out = tmp / f"labels-{k}.json"
            res = subprocess.run([PYTHON, SCRIPT, "label", *map(str, scenes), "--json", str(out)],
                                 capture_output=True, text=True, timeout=300)
            check(res.returncode == 0, f"label run {k}: exit {res.returncode}: {res.stderr.strip()}")
            outs.append(out.read_bytes() if out.exists() else b"")
        check(outs[0] == outs[1] and outs[0], "label: two runs give different JSON bytes")
        doc = json.loads(outs[0])
        labels = {lab["scene"]: lab for lab in doc["labels"]}
        check(doc["format"] == "regrasp.feasibility/1" and sorted(labels) == ["hexagon-roll-1-to-2", "square-0-to-1"],
              f"label JSON: {doc.get('format')} {sorted(labels)}")
        reachable = sorted(s for s, lab in labels.items() if lab["reachable"])
        for lab in labels.values():
            check(lab["reachable"] == (lab["path_samples"] is not None),
                  f"{lab['scene']}: reachable {lab['reachable']} with path_samples {lab['path_samples']}")
        # Three kinds of results: plan files, a batch summary, a `regrasp compare` table.
        plans = tmp / "runs" / "plans"
        for s in labels:
            (plans / s).mkdir(parents=True)
            status = "found" if s == "hexagon-roll-1-to-2" else "exhausted"
            (plans / s / "plan.json").write_text(json.dumps({"format": "regrasp.plan/1", "scene": s, "status": status}))
        batch = tmp / "runs" / "batch"
        batch.mkdir()
        (batch / "summary.csv").write_text("index,scene,status\n0,hexagon-roll-1-to-2,exhausted\n1,square-0-to-1,found\n")
        both = tmp / "runs" / "both"
        both.mkdir()
        (both / "compare.csv").write_text("scene,file,thesis_status,default_status\n"
                                          "hexagon-roll-1-to-2,a.yaml,found,found\nsquare-0-to-1,b.yaml,exhausted,found\n")
        report = tmp / "report.md"
        res = subprocess.run([PYTHON, SCRIPT, "compare", str(tmp / "labels-0.json"), str(plans), str(batch), str(both),
                              "--out", str(report)], capture_output=True, text=True, timeout=60)
        check(res.returncode == 0, f"compare: exit {res.returncode}: {res.stderr.strip()}")
        text = report.read_text() if report.exists() else ""
        check("| found by plans | found by batch | found by both:thesis | found by both:default |" in text,
              f"compare: the methods are not labelled by their directories:\n{text}")
        hex_r, sq_r = int("hexagon-roll-1-to-2" in reachable), int("square-0-to-1" in reachable)
        found_row = [line for line in text.splitlines() if line.startswith("| **all**")]
        check(found_row == [f"| **all** | 2 | {len(reachable)} | 1 | 1 | 1 | 2 | {hex_r} | {sq_r} | {hex_r} | {hex_r + sq_r} |"],
              f"compare: total row {found_row}")
        if sq_r:
            check("### plans: reference-reachable, not found (1)" in text and "- square-0-to-1 (exhausted)" in text,
                  f"compare: the missed pair is not listed:\n{text}")


def main():
    check_equilibrium()
    check_closing()
    check_flat()
    check_sweep()
    check_against_inspect()
    check_one_finger()
    check_symmetry()
    check_modes()
    check_sheets()
    check_cli()
    return finish("feasibility")


if __name__ == "__main__":
    sys.exit(main())
