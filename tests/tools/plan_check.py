#!/usr/bin/env python3
"""An independent check of a `regrasp.plan/1` document against docs/formats.md §3's trajectory
rules.

Everything is recomputed from the scene file with tests/tools/geometry_model.py and numpy; the
engine's numbers are only the data under test:

* header: format, scene name, status (found / exhausted / budget), the stats keys; stats.method
  thesis or contact; stats.joint_path_rad the trajectory's joint-space length (the sum of the
  Euclidean norms of the joint changes, to a relative 1e-9), 0 unless found;
* `found` has a non-empty path from a "start" node to a "goal" node with cf_transitions =
  len(path) - 2 (the shared CF is listed once per tree, as the start tree's node and as the
  goal tree's) and a non-empty trajectory, and exactly one start->goal switch in the path whose
  two nodes have the same CF; other statuses have an empty path and trajectory;
  every path entry has tree, node, cf and grasp;
* the first sample is the inspect start grasp, the last the inspect goal grasp (joints and object
  pose to 1e-9);
* between consecutive samples no joint moves more than step_deg (+1e-9 rad), and t starts at 0
  and advances by max_k |dq_k| / joint_speed (to 1e-9);
* every sample: theta_rad in (-pi, pi], joint limits hold, no hand polygon penetrates the object
  deeper than contact_epsilon (separating axes), at least three contacts, each a real contact
  (its two features closer than contact_epsilon) whose point is the contacting vertex (1e-9) and
  whose normal is the unit inward normal (1e-9), no contact listed twice, forces >= 0 that
  balance g_ext in force (1e-9 |g|) and in moment about the centre of gravity (1e-9 |g| times the
  object's radius), grasp form_closure or force_closure;
* a found plan replays (plan_replay.py): an independent frictionless quasi-static forward
  simulation that drives the joints linearly between consecutive samples in 10 sub-increments,
  each time solving the object pose as the local minimum of its potential energy under
  non-penetration (warm-started from the previous replayed pose, starting from the first
  sample's), checks every solved pose (no penetration, a stable equilibrium whose contact forces
  are non-negative) and compares it at every sample with the plan's object pose: position within
  1e-4 times the object's radius, angle within 1e-4 rad (failures start with "replay: "; an
  object with no stable resting pose ends the replay).

Usage:
  plan_check.py SCENE.yaml PLAN.json INSPECT.json   exit 1 listing failures, 0 "plan ok: N samples",
                                                     2 on a usage error
  plan_check.py --self-test                          checks the checker on valid and broken plans
As a module: check_plan(scene, plan, inspect) -> list of failure strings (empty: the plan is ok),
with scene the parsed YAML, plan the parsed plan.json and inspect the parsed
`regrasp inspect --json` output.
"""
import copy
import json
import math
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "tools"))
from geometry_model import hand_polygons_world, object_vertices, outward, separation, seg_dist, transform  # noqa: E402
from plan_replay import replay_plan  # noqa: E402

POSE_TOL = 1e-9  # joints (rad) and object pose against inspect
STEP_TOL = 1e-9  # rad over step_deg
TIME_TOL = 1e-9  # s
POINT_TOL = 1e-9  # scene length unit
NORMAL_TOL = 1e-9
BALANCE_TOL = 1e-9  # relative to |g| (force) and |g| * object radius (moment)
LIMIT_TOL = 1e-12  # rad

STATUSES = ("found", "exhausted", "budget")
STATS_KEYS = ("nodes_start_tree", "nodes_goal_tree", "cf_transitions", "steps", "wall_time_s", "joint_path_rad")
METHODS = ("thesis", "contact")
LENGTH_TOL = 1e-9  # relative, joint_path_rad against the trajectory's own length
PATH_KEYS = ("tree", "node", "cf", "grasp")
CONTACT_KEYS = ("hand_polygon", "kind", "object_feature", "hand_feature", "point", "normal", "force")


def wrap(angle):
    """angle wrapped to (-pi, pi]."""
    a = math.remainder(angle, 2 * math.pi)
    return a + 2 * math.pi if a <= -math.pi else a


def options(scene):
    """(contact_epsilon, step_rad, joint_speed_rad_s) with docs/formats.md §1's defaults."""
    p = scene.get("planner") or {}
    return (float(p.get("contact_epsilon", 0.05)), math.radians(p.get("step_deg", 1.5)),
            math.radians(p.get("joint_speed_deg_s", 10.0)))


def joint_limits(scene):
    """[(lo_rad, hi_rad)] per joint: the finger's limits_deg for joint 0, the link's (default
    +-180) for later joints."""
    out = []
    for finger in scene["hand"]["fingers"]:
        for j, link in enumerate(finger["links"]):
            lo, hi = finger["limits_deg"] if j == 0 else link.get("limits_deg", [-180, 180])
            out.append((math.radians(lo), math.radians(hi)))
    return out


def same_grasp(sample, grasp):
    """The largest difference between a sample's joints/pose and an inspect grasp, or inf."""
    q, g = sample["joints_rad"], grasp["joints_rad"]
    if len(q) != len(g):
        return math.inf
    d = [abs(a - b) for a, b in zip(q, g)]
    so, go = sample["object"], grasp["object"]
    d += [abs(so["x"] - go["x"]), abs(so["y"] - go["y"]), abs(wrap(so["theta_rad"] - go["theta_rad"]))]
    return max(d)


def check_sample(scene, tag, s, failures):
    """docs/formats.md §3's rules for one sample (everything but its neighbours)."""
    eps, _, _ = options(scene)
    limits = joint_limits(scene)
    joints = s["joints_rad"]
    if len(joints) != len(limits):
        failures.append(f"{tag}: {len(joints)} joints, the hand has {len(limits)}")
        return
    for k, ((lo, hi), q) in enumerate(zip(limits, joints)):
        if not lo - LIMIT_TOL <= q <= hi + LIMIT_TOL:
            failures.append(f"{tag}: joint {k} = {q} rad outside its limits [{lo}, {hi}]")
    o = s["object"]
    if not -math.pi < o["theta_rad"] <= math.pi:
        failures.append(f"{tag}: object theta_rad {o['theta_rad']} is not wrapped to (-pi, pi]")
    local = object_vertices(scene["object"])
    obj = transform(o["x"], o["y"], o["theta_rad"], local)
    hand = hand_polygons_world(scene["hand"], joints)
    for i, h in enumerate(hand):
        pen = -separation(obj, h)
        if pen > eps:
            failures.append(f"{tag}: hand polygon {i} penetrates the object by {pen} (epsilon {eps})")
    if s["grasp"] not in ("form_closure", "force_closure"):
        failures.append(f"{tag}: grasp {s['grasp']!r} is not form_closure or force_closure")

    contacts = s["contacts"]
    if len(contacts) < 3:
        failures.append(f"{tag}: {len(contacts)} contacts, fewer than 3")
    gx, gy = (float(v) for v in scene.get("gravity", [0.0, -1.0]))
    g_norm = math.hypot(gx, gy)
    radius = max(float(np.linalg.norm(v)) for v in local)
    fx, fy, m = gx, gy, 0.0
    cg = np.array([o["x"], o["y"]])
    seen = set()
    for n, c in enumerate(contacts):
        ctag = f"{tag} contact {n}"
        missing = [k for k in CONTACT_KEYS if k not in c]
        if missing:
            failures.append(f"{ctag}: missing {', '.join(missing)}")
            continue
        key = (c["hand_polygon"], c["kind"], c["object_feature"], c["hand_feature"])
        if key in seen:
            failures.append(f"{ctag}: {key} listed twice")
        seen.add(key)
        if not 0 <= c["hand_polygon"] < len(hand):
            failures.append(f"{ctag}: hand_polygon {c['hand_polygon']} out of range")
            continue
        h = hand[c["hand_polygon"]]
        if c["kind"] == "vertex_edge":
            vs, es, vname, ename = obj, h, "object vertex", "hand edge"
            v_i, e_i = c["object_feature"], c["hand_feature"]
        elif c["kind"] == "edge_vertex":
            vs, es, vname, ename = h, obj, "hand vertex", "object edge"
            v_i, e_i = c["hand_feature"], c["object_feature"]
        else:
            failures.append(f"{ctag}: kind {c['kind']!r}")
            continue
        if not (0 <= v_i < len(vs) and 0 <= e_i < len(es)):
            failures.append(f"{ctag}: {vname} {v_i} or {ename} {e_i} out of range")
            continue
        v = vs[v_i]
        # The force the hand applies points into the object: the hand edge's outward normal, or
        # the object edge's inward normal.
        want_normal = outward(h, e_i) if c["kind"] == "vertex_edge" else -outward(obj, e_i)
        d = seg_dist(v, es[e_i], es[(e_i + 1) % len(es)])
        if not d < eps:
            failures.append(f"{ctag}: {vname} {v_i} and {ename} {e_i} are {d} apart (epsilon {eps}): not a contact")
        point, normal = np.array(c["point"], dtype=float), np.array(c["normal"], dtype=float)
        if np.linalg.norm(point - v) > POINT_TOL:
            failures.append(f"{ctag}: point {point.tolist()} is not the contacting {vname} {v.tolist()}")
        if abs(np.linalg.norm(normal) - 1) > NORMAL_TOL or np.linalg.norm(normal - want_normal) > NORMAL_TOL:
            failures.append(f"{ctag}: normal {normal.tolist()} is not the unit inward normal {want_normal.tolist()}")
        if not c["force"] >= 0:
            failures.append(f"{ctag}: negative force {c['force']}")
        f = c["force"] * normal
        r = point - cg
        fx, fy, m = fx + f[0], fy + f[1], m + r[0] * f[1] - r[1] * f[0]
    if max(abs(fx), abs(fy)) > BALANCE_TOL * g_norm or abs(m) > BALANCE_TOL * g_norm * radius:
        failures.append(f"{tag}: forces do not balance g_ext: residual force ({fx}, {fy}), moment {m}")


def check_plan(scene, plan, inspect, replay=True):
    """Failures of `plan` (parsed plan.json) against docs/formats.md §3 for `scene` (parsed YAML)
    whose start and goal grasps are `inspect` (parsed `regrasp inspect --json`), and, for a found
    plan when `replay` is true, of its independent replay (plan_replay.replay_plan). Empty: ok."""
    failures = []
    add = failures.append
    if plan.get("format") != "regrasp.plan/1":
        add(f"format {plan.get('format')!r}, expected 'regrasp.plan/1'")
    if plan.get("scene") != scene.get("name"):
        add(f"scene {plan.get('scene')!r}, expected {scene.get('name')!r}")
    status = plan.get("status")
    if status not in STATUSES:
        add(f"status {status!r} is not one of {', '.join(STATUSES)}")
    if not isinstance(plan.get("message"), str):
        add("message missing or not a string")
    stats = plan.get("stats") or {}
    for key in STATS_KEYS:
        if not isinstance(stats.get(key), (int, float)):
            add(f"stats.{key} missing or not a number")
    if stats.get("method") not in METHODS:
        add(f"stats.method {stats.get('method')!r} is not one of {', '.join(METHODS)}")
    path, traj = plan.get("path"), plan.get("trajectory")
    if not isinstance(path, list) or not isinstance(traj, list):
        add("path and trajectory must be arrays")
        return failures
    if isinstance(stats.get("joint_path_rad"), (int, float)):
        try:
            length = sum(math.dist(a["joints_rad"], b["joints_rad"]) for a, b in zip(traj, traj[1:]))
        except (KeyError, TypeError, ValueError):
            length = None  # the samples' own checks below say what is wrong
        if length is not None and abs(stats["joint_path_rad"] - length) > LENGTH_TOL * max(1.0, length):
            add(f"stats.joint_path_rad {stats['joint_path_rad']} is not the trajectory's joint-space length {length}")
    for i, node in enumerate(path):
        missing = [k for k in PATH_KEYS if k not in node]
        if missing:
            add(f"path[{i}]: missing {', '.join(missing)}")
        elif node["tree"] not in ("start", "goal"):
            add(f"path[{i}]: tree {node['tree']!r} is not start or goal")
    if status == "found":
        if not path:
            add("status found with an empty path")
        if not traj:
            add("status found with an empty trajectory")
        if path and path[0].get("tree") != "start":
            add(f"path[0] is in tree {path[0].get('tree')!r}, expected 'start'")
        if path and path[-1].get("tree") != "goal":
            add(f"path[{len(path) - 1}] (the last) is in tree {path[-1].get('tree')!r}, expected 'goal'")
        if path and stats.get("cf_transitions") != len(path) - 2:
            add(f"stats.cf_transitions {stats.get('cf_transitions')} != len(path) - 2 = {len(path) - 2}")
        trees = [p.get("tree") for p in path]
        switches = [i for i in range(1, len(trees)) if trees[i - 1] != trees[i]]
        if len(switches) != 1 or trees[switches[0] - 1] != "start":
            add(f"path trees {trees}: expected start nodes, then goal nodes")
        elif path[switches[0] - 1].get("cf") != path[switches[0]].get("cf"):
            add(f"path: the trees meet in different CFs {path[switches[0] - 1].get('cf')!r} and "
                f"{path[switches[0]].get('cf')!r}")
    elif path or traj:
        add(f"status {status!r}: path and trajectory must be empty (have {len(path)} and {len(traj)})")
    if not traj:
        return failures

    try:
        grasps = inspect["grasps"]
        for which, index in (("start", 0), ("goal", len(traj) - 1)):
            d = same_grasp(traj[index], grasps[which])
            if not d <= POSE_TOL:
                add(f"{'first' if index == 0 else 'last'} sample is not the {which} grasp: differs by {d}")
    except (KeyError, TypeError, IndexError) as e:
        add(f"cannot compare with the inspect grasps: {type(e).__name__} {e}")

    _, step_rad, speed = options(scene)
    for i, s in enumerate(traj):
        tag = f"sample {i}"
        try:
            check_sample(scene, tag, s, failures)
            if i == 0:
                if abs(s["t"]) > TIME_TOL:
                    add(f"{tag}: t = {s['t']}, expected 0")
                continue
            prev = traj[i - 1]
            dq = max((abs(a - b) for a, b in zip(s["joints_rad"], prev["joints_rad"])), default=0.0)
            if dq > step_rad + STEP_TOL:
                add(f"{tag}: a joint moves {dq} rad from sample {i - 1}, more than step_deg ({step_rad} rad)")
            dt = s["t"] - prev["t"]
            if abs(dt - dq / speed) > TIME_TOL:
                add(f"{tag}: t advances by {dt} s, expected max |dq| / joint_speed = {dq / speed} s")
        except (KeyError, TypeError, IndexError, ValueError) as e:
            add(f"{tag}: malformed: {type(e).__name__} {e}")
    if replay and status == "found":
        failures += replay_plan(scene, plan)
    return failures


# --- self-test -------------------------------------------------------------------------------

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _plan(scene, samples, path_cfs=("shared-cf", "shared-cf")):
    path = [{"tree": "start" if i == 0 else "goal", "node": 0, "cf": cf, "grasp": "form_closure"}
            for i, cf in enumerate(path_cfs)]
    length = sum(math.dist(a["joints_rad"], b["joints_rad"]) for a, b in zip(samples, samples[1:]))
    return {"format": "regrasp.plan/1", "scene": scene["name"], "status": "found", "message": "found",
            "stats": {"nodes_start_tree": 1, "nodes_goal_tree": 1, "cf_transitions": len(path) - 2,
                      "steps": 0, "wall_time_s": 0.0, "joint_path_rad": length, "method": "thesis"},
            "path": path, "trajectory": samples}


def _sample(grasp, t):
    return {"t": t, "joints_rad": list(grasp["joints_rad"]), "object": dict(grasp["object"]),
            "grasp": grasp["grasp"], "contacts": copy.deepcopy(grasp["contacts"])}


def _heptagon():
    """scenes/heptagon.yaml with its goal set to its start, the stored inspect output likewise, and
    a found plan that holds the start grasp for three samples (corruptions go to the middle one)."""
    import yaml
    scene = yaml.safe_load((ROOT / "scenes" / "heptagon.yaml").read_text())
    real_inspect = json.loads((ROOT / "tests" / "testdata" / "heptagon_inspect.json").read_text())
    start = real_inspect["grasps"]["start"]
    scene["goal"] = dict(scene["start"])
    inspect = copy.deepcopy(real_inspect)
    inspect["grasps"]["goal"] = copy.deepcopy(start)
    plan = _plan(scene, [_sample(start, 0.0) for _ in range(3)], (start["cf"], start["cf"]))
    return scene, plan, inspect, real_inspect


def _square():
    """A square resting on the palm, one finger lying horizontally with its tip edge flat against
    the square's right side (two edge_vertex contacts). The plan rotates the finger by delta and
    back: the tip stays within epsilon of the side, the palm carries the weight. (Turning, the
    tip's upper corner goes 3 delta into the square and pushes it 3 delta to the left, where it
    stays: 2e-5 times its radius, well inside the replay's tolerance.)"""
    scene = {
        "format": "regrasp.scene/1", "name": "square-tip", "gravity": [0.0, -1.0],
        "hand": {"palm": {"polygon": [[-50, -10], [50, -10], [50, 0], [-50, 0]]},
                 "fingers": [{"name": "tip", "base": [70, 15], "limits_deg": [90, 190],
                              "links": [{"length": 60, "polygon": [[0, -3], [60, -3], [60, 3], [0, 3]]}]}]},
        "object": {"polygon": [[-10, -10], [10, -10], [10, 10], [-10, 10]]},
        "start": {"palm_edge": 0, "x": 0}, "goal": {"palm_edge": 0, "x": 0},
        "planner": {"contact_epsilon": 0.05, "step_deg": 1.5, "joint_speed_deg_s": 10},
    }
    _, _, speed = options(scene)

    def grasp(q):
        hand = hand_polygons_world(scene["hand"], [q])
        cs = [{"hand_polygon": 0, "kind": "vertex_edge", "object_feature": k, "hand_feature": 2,
               "point": [[-10.0, 0.0], [10.0, 0.0]][k], "normal": [0.0, 1.0], "force": 0.5} for k in (0, 1)]
        cs += [{"hand_polygon": 1, "kind": "edge_vertex", "object_feature": 1, "hand_feature": k,
                "point": hand[1][k].tolist(), "normal": [-1.0, 0.0], "force": 0.0} for k in (1, 2)]
        return {"joints_rad": [q], "object": {"x": 0.0, "y": 10.0, "theta_rad": 0.0}, "contacts": cs,
                "grasp": "force_closure"}

    delta = 1e-4
    g0, g1 = grasp(math.pi), grasp(math.pi + delta)
    inspect = {"format": "regrasp.inspect/1", "scene": scene["name"], "grasps": {"start": g0, "goal": g0}}
    plan = _plan(scene, [_sample(g0, 0.0), _sample(g1, delta / speed), _sample(g0, 2 * delta / speed)])
    return scene, plan, inspect


def _replay_scene(gravity=(0.0, -1.0)):
    """A 20 x 20 square resting on the palm (pose (0, 10, 0)), the right finger hanging straight
    down (joint -90 deg) with its left face flat against the square's right side, the left finger
    standing upright (90 deg) well clear of the square. Joints: [right, left]."""
    return {
        "format": "regrasp.scene/1", "name": "square-replay", "gravity": list(gravity),
        "hand": {"palm": {"polygon": [[-50, -10], [50, -10], [50, 0], [-50, 0]]},
                 "fingers": [{"name": "right", "base": [13, 40], "limits_deg": [-180, 0],
                              "links": [{"length": 35, "polygon": [[0, -3], [35, -3], [35, 3], [0, 3]]}]},
                             {"name": "left", "base": [-35, 0], "limits_deg": [10, 170],
                              "links": [{"length": 60, "polygon": [[0, -3], [60, -3], [60, 3], [0, 3]]}]}]},
        "object": {"polygon": [[-10, -10], [10, -10], [10, 10], [-10, 10]]},
        "start": {"palm_edge": 0, "x": 0}, "goal": {"palm_edge": 0, "x": 0},
        "planner": {"contact_epsilon": 0.05, "step_deg": 1.5, "joint_speed_deg_s": 10},
    }


def _replay_plan_of(scene, joints_deg, poses):
    """A found plan with these joint angles (deg) and object poses (x, y, theta_rad); the contacts
    are left empty (replay_plan reads only joints and poses)."""
    return _fixture_plan(scene, [([math.radians(a) for a in q], pose) for q, pose in zip(joints_deg, poses)])


def _follow_x(delta):
    """Where the square's x is when its top-right vertex (x + 10, 20) lies on the right finger's
    left face with the finger turned by delta (rad) from hanging straight down: the face's line
    is n . (p - base) = 3 with n = (sin phi, -cos phi), phi = delta - 90 deg."""
    return 3.0 - (3.0 - 20.0 * math.sin(delta)) / math.cos(delta)


def _fixture_plan(scene, samples):
    """A found plan of (joints_rad, (x, y, theta_rad)) samples, exactly as a planner wrote them
    (the contacts left empty: replay_plan reads only joints and poses)."""
    _, _, speed = options(scene)
    out, t = [], 0.0
    for i, (q, (x, y, th)) in enumerate(samples):
        if i:
            t += max(abs(a - b) for a, b in zip(q, samples[i - 1][0])) / speed
        out.append({"t": t, "joints_rad": list(q), "object": {"x": x, "y": y, "theta_rad": th},
                    "grasp": "force_closure", "contacts": []})
    return _plan(scene, out)


def _thesis_hand_scene(name, obj):
    """scenes/heptagon.yaml (the thesis hand) holding another object."""
    import yaml
    scene = yaml.safe_load((ROOT / "scenes" / "heptagon.yaml").read_text())
    scene["name"], scene["object"] = name, obj
    return scene


def _recorded_cases():
    """Segments of plans the planner found, where earlier versions of the replay went wrong
    (each replays only if the replay follows the physics described; the numbers are the plans'
    samples, bit for bit)."""
    # The regular 10-gon rolling on its vertex 6, the right finger flat on its edge 8-9 (both
    # vertices touching, vertex 8 at zero force) and the left finger on vertex 3: form closure on
    # a one-dimensional curve of four contacts whose lines of action are almost concurrent. The
    # object follows the curve; a solve started from the last pose alone landed, at the last
    # sub-increment, on the three-contact equilibrium with vertex 9 open by 0.0106 instead.
    decagon = _thesis_hand_scene("decagon-roll", {"regular": {"sides": 10, "circumradius": 22, "rotation_deg": 0}})
    roll = _fixture_plan(decagon, [
        ([1.5174165527189525, 0.9166673305445923], (12.21643008868058, 21.968664038700553, 0.889098022000994)),
        ([1.510879119934111, 0.9148832105473896], (12.351139197991504, 21.960521024691705, 0.8825605892161527))])
    # An irregular hexagon tipping onto its edge 1-2 under the left finger, which then goes on
    # turning away: the object lands in the first sub-increment and stays where it landed (on a
    # level palm nothing pushes it sideways); extrapolating its landing motion would slide it
    # 0.02 along the palm.
    hexagon = _thesis_hand_scene("hexagon-landing", {"polygon": [
        [-17.637217632138416, -20.237255325564377], [16.584572246192977, -15.701806850962729],
        [26.402037797094334, 5.807967826973817], [14.814486474156713, 21.291707630424792],
        [-16.70544939737326, 15.349734276109944], [-26.128674715625746, -8.601088664353947]]})
    landing = _fixture_plan(hexagon, [
        ([1.328523894493105, 1.0594054178729264], (10.585717993351933, 21.613009960188883, -1.1418035643330413)),
        ([1.3023439557131902, 1.0594054178729264], (10.58788639358322, 21.606996522668286, -1.1426173625238492))])
    # scenes/hexagon-roll.yaml's object pushed by its left finger into a grasp with exactly one
    # pose (form closure with no room): reaching it takes an elastic step, whose penalty weights
    # once went on as forces and stalled the next solve with 0.0015 of penetration left.
    import yaml
    roll_scene = yaml.safe_load((ROOT / "scenes" / "hexagon-roll.yaml").read_text())
    wedged = _fixture_plan(roll_scene, [
        ([2.364147209277365, 1.7385818980180763], (-17.265162587652515, 25.56768873923114, -2.5398664350846927)),
        ([2.3903271480572803, 1.7385818980180763], (-18.734077083519242, 25.754035320629093, -2.634378510448015))])
    # An irregular pentagon (an ellipse's five points) whose vertex 3 slides to the left finger's
    # tip, where the finger's corner goes on along the object's edge 3 (the two lines 4.6 deg
    # apart). The hand's motion puts vertex 3 just inside the finger's corner; it leaves through
    # the face that pushed it (edge 0, whose pair carried the force), not through the tip face it
    # is least deep behind, which would push the object along the finger into a squeeze.
    pentagon = _thesis_hand_scene("pentagon-corner", {"polygon": [
        [11.290379179961993, 23.408165489259858], [-4.100964409197825, 27.12720615844877],
        [-15.360156803816281, -4.401499186962368], [-4.523589291385206, -27.679083307176718],
        [11.229266786214156, -19.755897547310234]]})
    corner = _fixture_plan(pentagon, [
        ([1.7055191417394389, 1.0379673110373646], (11.327643123557852, 25.442241167125303, -2.486744473773273)),
        ([1.7055191417394389, 1.0371491879504924], (11.35906375791936, 25.450146910977278, -2.4882410407698865))])
    # A nonagon (a seeded random object) wedged on its vertex 6 between both fingers, the three
    # contact normals almost through one point (forces 1,000 to 2,000 |g|). The hand's next
    # motion moves the wedged object by 0.05; from the last pose, or the pose the last motion
    # predicts, the solve's first step lands instead in the basin of the object dropped onto its
    # edge 5-6 (2.9 away). Followed over eighths of the sub-increment the wedge goes on.
    nonagon = _thesis_hand_scene("nonagon-wedge", {"polygon": [
        [8.467393602072391, -11.77009879335189], [19.397926448153704, 1.8637974263605839],
        [17.56655679123605, 15.141463933294212], [4.481618166817859, 17.888177058928417],
        [-0.2395938115328145, 16.546564383229807], [-15.193016591830709, 5.619071689481777],
        [-20.152707129182158, -10.205125673680921], [-12.966440010057624, -17.375675335068994],
        [-1.3428198953793817, -16.799389610385052]]})
    wedge = _fixture_plan(nonagon, [
        ([2.56664452132553, 2.1290289035202665], (-24.60182670438521, 18.115161927614746, 1.7423178500467063)),
        ([2.5660600262637963, 2.125754171148294], (-24.599477772713335, 18.16658643920902, 1.738497431854198))])
    # The same nonagon on its vertex 5, the right finger's corner (vertex 2) on the object's
    # edge 8 running off at the object's corner (vertex 0), which goes on along the finger's
    # face (edge 2). A full step from the corner overshoots into the finger and the next one
    # back out, forever (the pairs change at the corner); halving the step bound on an
    # overshoot converges.
    round_corner = _fixture_plan(nonagon, [
        ([2.6003738096334277, 2.3858858727676338], (-25.892915442195182, 16.196953615288933, 1.9402145049581598)),
        ([2.6007828711768637, 2.3851773573909796], (-25.938100808762666, 16.198062086134616, 1.9347042672038102))])
    return [
        ("replay: a four-contact roll on nearly concurrent contacts follows its curve", decagon, roll, None),
        ("replay: an object that lands on a level palm stays where it landed", hexagon, landing, None),
        ("replay: pushed into a form closure with exactly one pose", roll_scene, wedged, None),
        ("replay: an object vertex passes a finger's corner, the corner slides on", pentagon, corner, None),
        ("replay: an object wedged on nearly concurrent contacts stays wedged", nonagon, wedge, None),
        ("replay: a finger's corner runs off an object edge onto its corner", nonagon, round_corner, None),
    ]


def _recorded_facts(replay_cases):
    """What makes each recorded case's second pose the physical one, checked by geometry alone:
    (description, failure or None). replay_cases: _replay_cases()' list, which holds them."""
    out = []
    cases = {name: (scene, plan) for name, scene, plan, _ in replay_cases}

    def at(name, i):
        """(object vertices in W, hand polygons in W, tolerance 1e-9 R) at sample i."""
        scene, plan = cases[name]
        o = plan["trajectory"][i]["object"]
        local = np.array(object_vertices(scene["object"]), dtype=float)
        obj = transform(o["x"], o["y"], o["theta_rad"], local)
        tol = 1e-9 * float(np.linalg.norm(local, axis=1).max())
        return obj, hand_polygons_world(scene["hand"], plan["trajectory"][i]["joints_rad"]), tol

    # Decagon: vertices 8 and 9 both on the right finger's face (its edge 2); nothing penetrates.
    obj, hand, tol = at("replay: a four-contact roll on nearly concurrent contacts follows its curve", 1)
    face = hand[1]
    d = [float(np.dot(obj[v] - face[2], outward(face, 2))) for v in (8, 9)]
    pen = min(separation(obj, h) for h in hand)
    bad = max(abs(x) for x in d) > tol or pen < -tol
    out.append(("decagon: vertices 8 and 9 flat on the right finger, no penetration",
                f"distances {d}, separation {pen}" if bad else None))
    # Landing hexagon: edge 1-2 lies on the palm's top face (y = 0), nothing penetrates.
    obj, hand, tol = at("replay: an object that lands on a level palm stays where it landed", 1)
    pen = min(separation(obj, h) for h in hand)
    bad = max(abs(obj[1][1]), abs(obj[2][1])) > tol or pen < -tol
    out.append(("landing hexagon: edge 1-2 flat on the palm, no penetration",
                f"heights {obj[1][1]}, {obj[2][1]}, separation {pen}" if bad else None))
    # Wedged hexagon: touching the palm and both fingers, penetrating none (a witness that a pose
    # without penetration exists where the old replay reported a squeeze).
    obj, hand, tol = at("replay: pushed into a form closure with exactly one pose", 1)
    seps = [separation(obj, h) for h in hand]
    bad = max(abs(x) for x in seps) > tol
    out.append(("wedged hexagon: touches the palm and both fingers without penetration",
                f"separations {seps}" if bad else None))
    # Pentagon at the corner: the left finger's corner (its vertex 1) lies on the object's edge
    # 3-4, the object's vertex 3 is past the end of the finger's face (edge 0-1), and nothing
    # penetrates.
    obj, hand, tol = at("replay: an object vertex passes a finger's corner, the corner slides on", 1)
    finger = hand[2]
    on_edge = float(np.dot(finger[1] - obj[3], outward(obj, 3)))
    face = finger[1] - finger[0]
    past = float(np.dot(obj[3] - finger[0], face) / np.dot(face, face))
    pen = min(separation(obj, h) for h in hand)
    bad = abs(on_edge) > tol or past <= 1.0 or pen < -tol
    out.append(("pentagon: the finger's corner on edge 3-4, vertex 3 past the finger's face, no penetration",
                f"distance {on_edge}, face parameter {past}, separation {pen}" if bad else None))
    # Nonagon wedge: vertex 6 on the palm, vertex 0 on the right finger's face (edge 2), vertex 4
    # on the left finger's (edge 0), nothing penetrating: the wedged pose exists at the new joints.
    obj, hand, tol = at("replay: an object wedged on nearly concurrent contacts stays wedged", 1)
    d = [float(obj[6][1]), float(np.dot(obj[0] - hand[1][2], outward(hand[1], 2))),
         float(np.dot(obj[4] - hand[2][0], outward(hand[2], 0)))]
    pen = min(separation(obj, h) for h in hand)
    bad = max(abs(x) for x in d) > tol or pen < -tol
    out.append(("nonagon wedge: vertices 6, 0 and 4 on the palm and both fingers, no penetration",
                f"distances {d}, separation {pen}" if bad else None))
    # Nonagon corner: vertex 0 on the right finger's face (edge 2), nothing penetrating.
    obj, hand, tol = at("replay: a finger's corner runs off an object edge onto its corner", 1)
    on_face = float(np.dot(obj[0] - hand[1][2], outward(hand[1], 2)))
    pen = min(separation(obj, h) for h in hand)
    bad = abs(on_face) > tol or pen < -tol
    out.append(("nonagon corner: vertex 0 on the right finger's face, no penetration",
                f"distance {on_face}, separation {pen}" if bad else None))
    return out


def _replay_cases():
    """(name, scene, plan, None for a plan that must replay or a substring one of its replay
    failures must contain)."""
    rest = (0.0, 10.0, 0.0)
    steps = [1.5 * k for k in range(5)]
    # The left finger, which does not touch, tilts away: the object stays.
    scene = _replay_scene()
    left_away = _replay_plan_of(scene, [(-90, 90 + a) for a in steps], [rest] * 5)
    shifted = copy.deepcopy(left_away)
    shifted["trajectory"][2]["object"]["x"] -= 0.5
    # The right finger turns away from the square (its face swings to the right).
    retreat = [(-90 + a, 90) for a in steps]
    followed = [(_follow_x(math.radians(a)), 10.0, 0.0) for a in steps]
    # Gravity leaning to the right presses the square against the right finger, so it follows.
    tilted = _replay_scene((0.2, -1.0))
    # The right finger swings far up: the square slides after it until the finger leaves it, then
    # slides off along the frictionless palm.
    # (The finger's lower corner rises above the vertex at about 61 deg.)
    swing = [10.0 * k for k in range(9)]
    fall = _replay_plan_of(tilted, [(-90 + a, 90) for a in swing],
                           [(_follow_x(math.radians(min(a, 60))), 10.0, 0.0) for a in swing])
    # The square balanced on a corner (the right finger raised out of the way): an unstable
    # equilibrium; the replay tips it over at once.
    corner = _replay_plan_of(scene, [(-10, 90)] * 2, [(0.0, 10.0 * math.sqrt(2.0), math.pi / 4)] * 2)
    # The heptagon's start grasp is form closure: closing the right finger squeezes it.
    h_scene, h_plan, _, _ = _heptagon()
    squeeze = copy.deepcopy(h_plan)
    squeeze["trajectory"] = squeeze["trajectory"][:2]
    squeeze["trajectory"][1]["joints_rad"][0] += math.radians(1.5)
    return [
        ("replay: a finger that does not touch moves away, the object stays", scene, left_away, None),
        ("replay: gravity presses the square against a retreating finger, it follows",
         tilted, _replay_plan_of(tilted, retreat, followed), None),
        ("replay: the object shifted by 0.5 with nothing pushing it", scene, shifted, "replay: sample 2: object at"),
        ("replay: the object follows a retreating finger", scene, _replay_plan_of(scene, retreat, followed),
         "replay: sample 1: object at"),
        ("replay: the object stays while gravity pulls it after a retreating finger", tilted,
         _replay_plan_of(tilted, retreat, [rest] * 5), "replay: sample 1: object at"),
        ("replay: the finger lets go and the object slides away", tilted, fall, "no stable resting pose"),
        ("replay: the square balanced on a corner", scene, corner, "replay: sample 0: object at"),
        ("replay: closing a finger on the form-closure grasp", h_scene, squeeze, "squeezes"),
    ] + _recorded_cases()


def self_test():
    failures = []
    h_scene, h_plan, h_inspect, h_real = _heptagon()
    s_scene, s_plan, s_inspect = _square()
    for name, (scene, plan, inspect) in (("heptagon start held", (h_scene, h_plan, h_inspect)),
                                         ("square finger rocks", (s_scene, s_plan, s_inspect))):
        got = check_plan(scene, plan, inspect)
        print(f"{'ok  ' if not got else 'FAIL'} valid plan accepted: {name}")
        failures += [f"valid plan ({name}) rejected: {f}" for f in got]

    h_step = options(h_scene)[1]

    def s1(p):
        return p["trajectory"][1]

    def fake_contact(p):
        # Object vertex 0 against the right finger's edge 0: the point is the true vertex, but the
        # features are far apart.
        o = s1(p)["object"]
        v = transform(o["x"], o["y"], o["theta_rad"], object_vertices(h_scene["object"]))[0]
        s1(p)["contacts"].append({"hand_polygon": 1, "kind": "vertex_edge", "object_feature": 0,
                                  "hand_feature": 0, "point": v.tolist(), "normal": [0.0, 1.0], "force": 0.0})

    # (name, mutation of the heptagon plan, a substring one of the failures must contain)
    cases = [
        ("joint jump over step_deg", lambda p: s1(p)["joints_rad"].__setitem__(0, s1(p)["joints_rad"][0] - h_step - 1e-6),
         "more than step_deg"),
        ("penetrating pose", lambda p: s1(p)["object"].__setitem__("y", s1(p)["object"]["y"] - 1.0), "penetrates"),
        ("unbalanced force", lambda p: s1(p)["contacts"][0].__setitem__("force", 0.75), "do not balance"),
        ("unbalanced moment", lambda p: (s1(p)["contacts"][0].__setitem__("force", 0.6),
                                         s1(p)["contacts"][1].__setitem__("force", 0.4)), "moment"),
        ("fake contact", fake_contact, "not a contact"),
        ("contacts fewer than 3", lambda p: s1(p).__setitem__("contacts", s1(p)["contacts"][:2]), "fewer than 3"),
        ("t wrong", lambda p: s1(p).__setitem__("t", 0.5), "t advances"),
        ("t not starting at 0", lambda p: p["trajectory"][0].__setitem__("t", 0.1), "expected 0"),
        ("negative force", lambda p: s1(p)["contacts"][2].__setitem__("force", -0.1), "negative force"),
        ("wrong normal", lambda p: s1(p)["contacts"][3].__setitem__("normal", [0.0, 1.0]), "normal"),
        ("wrong point", lambda p: s1(p)["contacts"][2]["point"].__setitem__(0, s1(p)["contacts"][2]["point"][0] + 1e-6),
         "not the contacting"),
        ("duplicate contact", lambda p: s1(p)["contacts"].append(copy.deepcopy(s1(p)["contacts"][3])), "listed twice"),
        ("joint limit", lambda p: s1(p)["joints_rad"].__setitem__(1, math.radians(5)), "outside its limits"),
        ("unstable grasp", lambda p: s1(p).__setitem__("grasp", "unstable"), "grasp 'unstable'"),
        ("angle not wrapped", lambda p: s1(p)["object"].__setitem__("theta_rad", s1(p)["object"]["theta_rad"] + 2 * math.pi),
         "not wrapped"),
        ("first sample not start", lambda p: p["trajectory"][0]["object"].__setitem__("x", 1e-6),
         "first sample is not the start"),
        ("empty path", lambda p: p.__setitem__("path", []), "empty path"),
        ("empty trajectory", lambda p: p.__setitem__("trajectory", []), "empty trajectory"),
        ("path starts in the goal tree", lambda p: p["path"][0].__setitem__("tree", "goal"), "path[0]"),
        ("path ends in the start tree", lambda p: p["path"][1].__setitem__("tree", "start"), "the last"),
        ("cf_transitions", lambda p: p["stats"].__setitem__("cf_transitions", 4), "cf_transitions"),
        ("path key missing", lambda p: p["path"][1].pop("cf"), "path[1]: missing cf"),
        ("budget with a trajectory", lambda p: p.__setitem__("status", "budget"), "must be empty"),
        ("wrong format", lambda p: p.__setitem__("format", "regrasp.plan/0"), "format 'regrasp.plan/0'"),
        ("unknown status", lambda p: p.__setitem__("status", "done"), "status 'done'"),
        ("stats key missing", lambda p: p["stats"].pop("steps"), "stats.steps"),
        ("joint path length", lambda p: p["stats"].__setitem__("joint_path_rad", 0.25), "stats.joint_path_rad 0.25"),
        ("unknown method", lambda p: p["stats"].__setitem__("method", "rrt"), "stats.method 'rrt'"),
        ("method missing", lambda p: p["stats"].pop("method"), "stats.method None"),
        ("wrong scene name", lambda p: p.__setitem__("scene", "other"), "scene 'other'"),
        ("contact key missing", lambda p: s1(p)["contacts"][0].pop("force"), "missing force"),
        ("malformed sample", lambda p: s1(p).pop("joints_rad"), "malformed"),
    ]
    for name, mutate, needle in cases:
        plan = copy.deepcopy(h_plan)
        mutate(plan)
        got = check_plan(h_scene, plan, h_inspect)
        hit = next((f for f in got if needle in f), None)
        print(f"{'ok  ' if hit else 'FAIL'} {name}: {hit or got or 'accepted'}")
        if not hit:
            failures.append(f"{name}: no failure containing {needle!r}; got {got}")

    # The real inspect output's goal differs from the start: a plan holding the start is not a plan.
    got = check_plan(h_scene, h_plan, h_real)
    hit = next((f for f in got if "last sample is not the goal" in f), None)
    print(f"{'ok  ' if hit else 'FAIL'} last sample not goal: {hit or got or 'accepted'}")
    if not hit:
        failures.append(f"last sample not goal: got {got}")

    # edge_vertex contacts: a hand vertex on the wrong object edge, and a wrong inward normal.
    for name, mutate, needle in (
            ("edge_vertex on the wrong edge", lambda p: s1(p)["contacts"][2].__setitem__("object_feature", 3),
             "not a contact"),
            ("edge_vertex outward normal", lambda p: s1(p)["contacts"][3].__setitem__("normal", [1.0, 0.0]), "normal"),
            ("finger jumps", lambda p: (s1(p)["joints_rad"].__setitem__(0, math.pi + 0.03),
                                        s1(p).__setitem__("t", 0.03 / options(s_scene)[2])), "more than step_deg")):
        plan = copy.deepcopy(s_plan)
        mutate(plan)
        got = check_plan(s_scene, plan, s_inspect)
        hit = next((f for f in got if needle in f), None)
        print(f"{'ok  ' if hit else 'FAIL'} {name}: {hit or got or 'accepted'}")
        if not hit:
            failures.append(f"{name}: no failure containing {needle!r}; got {got}")

    # The replay (plan_replay.py): hand-built plans that replay and ones that must not.
    replay_cases = _replay_cases()
    for name, scene, plan, needle in replay_cases:
        got = replay_plan(scene, plan)
        if needle is None:
            print(f"{'ok  ' if not got else 'FAIL'} {name}")
            failures += [f"{name}: {f}" for f in got]
            continue
        hit = next((f for f in got if needle in f), None)
        print(f"{'ok  ' if hit else 'FAIL'} {name}: {hit or got or 'accepted'}")
        if not hit:
            failures.append(f"{name}: no failure containing {needle!r}; got {got}")
    facts = _recorded_facts(replay_cases)
    for name, bad in facts:
        print(f"{'ok  ' if bad is None else 'FAIL'} {name}{': ' + bad if bad else ''}")
        if bad:
            failures.append(f"{name}: {bad}")
    # ... and check_plan replays: the heptagon plan with the held object moved 0.5 along x in the
    # middle sample (0.023 R; the contact-point checks fail there too, the replay must as well).
    plan = copy.deepcopy(h_plan)
    plan["trajectory"][1]["object"]["x"] += 0.5
    got = check_plan(h_scene, plan, h_inspect)
    hit = next((f for f in got if f.startswith("replay: sample 1: object at")), None)
    print(f"{'ok  ' if hit else 'FAIL'} check_plan replays: {hit or got or 'accepted'}")
    if not hit:
        failures.append(f"check_plan replays: no replay failure at sample 1; got {got}")

    n = 2 + len(cases) + 1 + 3 + len(replay_cases) + len(facts) + 1
    for f in failures:
        print("FAIL:", f)
    print(f"self-test: {n} cases, {len(failures)} failures")
    return 1 if failures else 0


def main(argv):
    if argv[1:] == ["--self-test"]:
        return self_test()
    if len(argv) != 4:
        print("usage: plan_check.py SCENE.yaml PLAN.json INSPECT.json | --self-test", file=sys.stderr)
        return 2
    import yaml
    scene = yaml.safe_load(pathlib.Path(argv[1]).read_text())
    plan = json.loads(pathlib.Path(argv[2]).read_text())
    inspect = json.loads(pathlib.Path(argv[3]).read_text())
    failures = check_plan(scene, plan, inspect)
    for f in failures:
        print("FAIL:", f)
    if failures:
        print(f"{len(failures)} failures")
        return 1
    print(f"plan ok: {len(plan['trajectory'])} samples")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
