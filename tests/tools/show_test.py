#!/usr/bin/env python3
"""End-to-end checks of `regrasp show SCENE --out DIR` (docs/formats.md §2, "regrasp show"), independently of the
engine's drawing code: the SVGs are parsed with xml.etree and compared with `regrasp inspect
--json` of the same scene and with the scene's own geometry (tools/geometry_model.py).

For every shipped planner scene (those whose plan ends `exhausted` included: show does not plan):
* DIR holds start.svg, goal.svg and show.json, and show.json is `regrasp inspect --json`'s output
  byte for byte; a second run gives the same bytes;
* each SVG states its map from W to pixels on its root (data-scale, data-x-min, data-y-max,
  data-left, data-top); with it:
  - one vertex label per object vertex, in order, reading v0, v1, ..., each at
    c + 0.8 (v_i - c) (c the centre of gravity, v_i the vertex from the scene's outline moved to
    inspect's object pose), within PIXEL_TOLERANCE;
  - one edge label per edge reading e0, e1, ..., at the edge's midpoint moved 0.2 R along its
    inward normal (R the object's bounding radius);
  - one hand polygon per palm and link, its vertices those of geometry_model.hand_polygons_world
    at inspect's joints;
  - one contact marker per inspect contact, at its point;
  - one force arrow per contact whose force exceeds 1e-9, from its point along its normal, its
    length data-force-scale x force (in length units; the pixels divided by data-scale), and the
    legend's text stating that same scale;
  - the header's cf and grasp lines are inspect's `cf` and `grasp`;
* `regrasp show scenes/square.yaml --out out/square` (run in a scratch directory) draws both
  grasps;
* bad input gives exactly inspect's one-line error and exit status (missing file, unknown key, a
  finger that cannot reach); an --out that is a file or a symbolic link, and a symlinked
  start.svg, are refused (exit 1, one line) and what the link points at is untouched.

Usage: show_test.py REGRASP_BINARY PROJECT_ROOT
Prints one line per failure and finally "show checks: K failures"; exits 1 on any failure.
"""
import json
import math
import pathlib
import re
import sys
import tempfile
import xml.etree.ElementTree as ET

import numpy as np
import yaml

from tool_test_support import check, finish, run_program

REGRASP, ROOT = pathlib.Path(sys.argv[1]).resolve(), pathlib.Path(sys.argv[2]).resolve()
sys.path.insert(0, str(ROOT / "tools"))
from geometry_model import hand_polygons_world, object_vertices, transform  # noqa: E402

SVG = "{http://www.w3.org/2000/svg}"
# The SVG's numbers have 3 decimals: a point is within 5e-4 px of its value; this allows round-off.
PIXEL_TOLERANCE = 2e-3
DRAWN_FORCE = 1e-9
ERROR_LINE = re.compile(r"^regrasp: error: \S.*\n$")


def planner_scenes():
    return [p for p in sorted((ROOT / "scenes").glob("*.yaml")) if not p.name.startswith("reach-")]


class Picture:
    """One parsed SVG: its root's map from W to pixels and its elements by class."""

    def __init__(self, path):
        self.root = ET.parse(path).getroot()
        a = self.root.attrib
        self.scale, self.x_min, self.y_max = float(a["data-scale"]), float(a["data-x-min"]), float(a["data-y-max"])
        self.left, self.top = float(a["data-left"]), float(a["data-top"])
        self.force_scale = float(a["data-force-scale"])

    def px(self, p):
        return np.array([self.left + (p[0] - self.x_min) * self.scale, self.top + (self.y_max - p[1]) * self.scale])

    def of_class(self, cls, tag=None):
        return [e for e in self.root.iter() if e.get("class") == cls and (tag is None or e.tag == SVG + tag)]


def near(a, b, tol=PIXEL_TOLERANCE):
    return float(np.max(np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float)))) <= tol


def check_picture(path, scene, grasp, which):
    tag = f"{scene['name']} {which}.svg"
    pic = Picture(path)
    check(pic.root.get("data-scene") == scene["name"] and pic.root.get("data-grasp") == which,
          f"{tag}: root names scene {pic.root.get('data-scene')!r}, grasp {pic.root.get('data-grasp')!r}")
    pose = grasp["object"]
    outline = object_vertices(scene["object"])
    obj = transform(pose["x"], pose["y"], pose["theta_rad"], outline)
    c = np.array([pose["x"], pose["y"]])
    radius = float(np.max(np.linalg.norm(outline, axis=1)))
    n = len(outline)

    labels = pic.of_class("vertex-label", "text")
    check(len(labels) == n, f"{tag}: {len(labels)} vertex labels, the object has {n} vertices")
    for i, e in enumerate(labels[:n]):
        want = pic.px(c + 0.8 * (obj[i] - c))
        check(e.text == f"v{i}" and e.get("data-vertex") == str(i), f"{tag}: vertex label {i} reads {e.text!r}")
        check(near([float(e.get("x")), float(e.get("y"))], want),
              f"{tag}: v{i} at ({e.get('x')}, {e.get('y')}), want {want.round(3).tolist()}")
    labels = pic.of_class("edge-label", "text")
    check(len(labels) == n, f"{tag}: {len(labels)} edge labels, the object has {n} edges")
    for i, e in enumerate(labels[:n]):
        a, b = obj[i], obj[(i + 1) % n]
        d = (b - a) / np.linalg.norm(b - a)
        inward = np.array([-d[1], d[0]])  # counter-clockwise: the interior is on the left
        want = pic.px((a + b) / 2 + 0.2 * radius * inward)
        check(e.text == f"e{i}" and e.get("data-edge") == str(i), f"{tag}: edge label {i} reads {e.text!r}")
        check(near([float(e.get("x")), float(e.get("y"))], want),
              f"{tag}: e{i} at ({e.get('x')}, {e.get('y')}), want {want.round(3).tolist()}")

    hand = hand_polygons_world(scene["hand"], grasp["joints_rad"])
    drawn = pic.of_class("palm", "polygon") + pic.of_class("link", "polygon")
    check(len(drawn) == len(hand), f"{tag}: {len(drawn)} hand polygons, the hand has {len(hand)}")
    for e in drawn:
        k = int(e.get("data-hand-polygon"))
        pts = [[float(v) for v in xy.split(",")] for xy in e.get("points").split()]
        check(k < len(hand) and near(pts, [pic.px(p) for p in hand[k]]), f"{tag}: hand polygon {k} misplaced")
    drawn = pic.of_class("object", "polygon")
    check(len(drawn) == 1 and near([[float(v) for v in xy.split(",")] for xy in drawn[0].get("points").split()],
                                   [pic.px(p) for p in obj]), f"{tag}: the object polygon is misplaced")

    contacts = grasp["contacts"]
    markers = pic.of_class("contact", "circle")
    check(len(markers) == len(contacts), f"{tag}: {len(markers)} contact markers, inspect has {len(contacts)}")
    for k, (e, ct) in enumerate(zip(markers, contacts)):
        check(near([float(e.get("cx")), float(e.get("cy"))], pic.px(ct["point"])), f"{tag}: contact {k} misplaced")
    arrows = pic.of_class("force", "g")
    with_force = [k for k, ct in enumerate(contacts) if ct["force"] > DRAWN_FORCE]
    check([int(a.get("data-contact")) for a in arrows] == with_force,
          f"{tag}: arrows for contacts {[a.get('data-contact') for a in arrows]}, forces on {with_force}")
    for a in arrows:
        k = int(a.get("data-contact"))
        if k >= len(contacts):
            continue
        line = a.find(SVG + "line")
        p0 = np.array([float(line.get("x1")), float(line.get("y1"))])
        p1 = np.array([float(line.get("x2")), float(line.get("y2"))])
        ct = contacts[k]
        length = np.linalg.norm(p1 - p0) / pic.scale
        check(near(p0, pic.px(ct["point"])), f"{tag}: arrow {k} does not start at its contact")
        check(abs(length - pic.force_scale * ct["force"]) <= 2 * PIXEL_TOLERANCE / pic.scale,
              f"{tag}: arrow {k} is {length:.6f} long, want {pic.force_scale} x {ct['force']:.6f}")
        direction = (p1 - p0) / max(np.linalg.norm(p1 - p0), 1e-12)
        normal = np.array([ct["normal"][0], -ct["normal"][1]])  # y down
        check(np.linalg.norm(direction - normal) < 1e-3, f"{tag}: arrow {k} not along its normal")
    legend = pic.of_class("legend-scale", "text")
    stated = re.match(r"force arrows: ([0-9.e+-]+) length units per \|g_ext\|$", legend[0].text or "") if legend else None
    check(stated is not None and math.isclose(float(stated.group(1)), pic.force_scale, rel_tol=1e-5),
          f"{tag}: legend {legend[0].text if legend else None!r} does not state the scale {pic.force_scale}")
    for cls, want in (("cf", f"cf: {grasp['cf']}"), ("grasp", f"grasp: {grasp['grasp']}")):
        texts = [e.text for e in pic.of_class(cls, "text")]
        check(texts == [want], f"{tag}: {cls} text {texts}, inspect says {want!r}")


def test_scenes(tmp):
    for path in planner_scenes():
        scene = yaml.safe_load(path.read_text())
        out = tmp / path.stem
        r = run_program(REGRASP, "show", path, "--out", out)
        if not check(r.returncode == 0 and r.stderr == "", f"{path.name}: show exit {r.returncode}: {r.stderr.strip()}"):
            continue
        inspect = run_program(REGRASP, "inspect", path, "--json")
        check((out / "show.json").read_text() == inspect.stdout, f"{path.name}: show.json differs from inspect --json")
        report = json.loads(inspect.stdout)
        for which in ("start", "goal"):
            check_picture(out / f"{which}.svg", scene, report["grasps"][which], which)
        again = tmp / f"{path.stem}-again"
        run_program(REGRASP, "show", path, "--out", again)
        for name in ("start.svg", "goal.svg", "show.json"):
            check((again / name).read_bytes() == (out / name).read_bytes(), f"{path.name}: {name} differs between runs")
        check(sorted(p.name for p in out.iterdir()) == ["goal.svg", "show.json", "start.svg"],
              f"{path.name}: DIR holds {sorted(p.name for p in out.iterdir())}")


def test_square(tmp):
    """The brief's own command, from a scratch directory holding scenes/square.yaml."""
    work = tmp / "work"
    (work / "scenes").mkdir(parents=True)
    (work / "scenes" / "square.yaml").write_bytes((ROOT / "scenes" / "square.yaml").read_bytes())
    import subprocess
    r = subprocess.run([str(REGRASP), "show", "scenes/square.yaml", "--out", "out/square"], cwd=work,
                       capture_output=True, text=True, timeout=120)
    check(r.returncode == 0, f"square: exit {r.returncode}: {r.stderr.strip()}")
    for which in ("start", "goal"):
        f = work / "out" / "square" / f"{which}.svg"
        check(f.is_file() and ET.parse(f).getroot().get("data-grasp") == which, f"square: {which}.svg not drawn")
    check("wrote out/square/start.svg, out/square/goal.svg and out/square/show.json" in r.stdout,
          f"square: stdout {r.stdout!r}")


def test_errors(tmp):
    bad_key = tmp / "bad.yaml"
    bad_key.write_text((ROOT / "scenes" / "square.yaml").read_text().replace("spokes:", "spokess:"))
    unreachable = tmp / "far.yaml"
    unreachable.write_text((ROOT / "scenes" / "square.yaml").read_text().replace("limits_deg: [20, 170]",
                                                                                  "limits_deg: [20, 30]"))
    for what, scene in (("missing file", tmp / "none.yaml"), ("unknown key", bad_key), ("unreachable", unreachable)):
        shown = run_program(REGRASP, "show", scene, "--out", tmp / "err")
        inspected = run_program(REGRASP, "inspect", scene)
        check(shown.returncode == 1 and inspected.returncode == 1, f"{what}: exit {shown.returncode} / {inspected.returncode}")
        check(ERROR_LINE.match(shown.stderr) is not None and shown.stderr == inspected.stderr,
              f"{what}: show says {shown.stderr!r}, inspect {inspected.stderr!r}")
        check(not (tmp / "err").exists(), f"{what}: --out created before the scene was checked")
    square = ROOT / "scenes" / "square.yaml"
    a_file = tmp / "a-file"
    a_file.write_text("mine")
    r = run_program(REGRASP, "show", square, "--out", a_file)
    check(r.returncode == 1 and ERROR_LINE.match(r.stderr) and "exists and is not a directory" in r.stderr,
          f"--out a file: {r.returncode} {r.stderr!r}")
    target = tmp / "target"
    target.mkdir()
    link = tmp / "link"
    link.symlink_to(target)
    r = run_program(REGRASP, "show", square, "--out", link)
    check(r.returncode == 1 and ERROR_LINE.match(r.stderr) and "symbolic link" in r.stderr and not any(target.iterdir()),
          f"--out a symlink: {r.returncode} {r.stderr!r}")
    out = tmp / "linked-file"
    out.mkdir()
    precious = tmp / "precious"
    precious.write_text("not a picture")
    (out / "start.svg").symlink_to(precious)
    r = run_program(REGRASP, "show", square, "--out", out)
    check(r.returncode == 1 and ERROR_LINE.match(r.stderr) and "start.svg: is a symbolic link" in r.stderr,
          f"start.svg a symlink: {r.returncode} {r.stderr!r}")
    check(precious.read_text() == "not a picture", "start.svg a symlink: its target was written")
    r = run_program(REGRASP, "show", square)
    check(r.returncode == 1 and "--out" in r.stderr, f"no --out: {r.returncode} {r.stderr!r}")


def main():
    with tempfile.TemporaryDirectory(prefix="regrasp-show-test-") as d:
        tmp = pathlib.Path(d)
        test_scenes(tmp)
        test_square(tmp)
        test_errors(tmp)
    return finish("show")


if __name__ == "__main__":
    sys.exit(main())
