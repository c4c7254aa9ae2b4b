"""The animated plan (regrasp-plot LOG --animate): one self-contained HTML page, DIR/plan.html, that
plays the trajectory of a found plan, and DIR/plan-still.svg, its middle frame as a picture.

The page (docs/formats.md §3, "plan.html") holds one inline SVG whose group <g id="frames"> has one
<g class="frame" data-sample="K" data-t="T" data-grasp="G"> per drawn sample: every --stride-th
trajectory sample (default 1: all of them), the last sample always included. Each frame draws the
hand polygons, the object with its vertex numbers, a dot at every contact and, for every contact
whose force exceeds 1e-9, an arrow along its normal FORCE_ARROW_SCALE length units per |g_ext|
(as the frames figure). A range input <input id="slider" min="0" max="N-1"> picks the frame, a
button <button id="play"> plays them in order; plain JavaScript in the page, nothing loaded from
elsewhere, so it works offline. Without JavaScript the first frame shows.

Geometry comes from the scene and each sample's joints and object pose (scene.frame_polygons,
tools/geometry_model.py), contacts and forces from the log, as in every other figure.
"""
import html
import pathlib

import numpy as np

from .errors import PlotError
from .logs import STATE_NAMES
from .scene import FORCE_ARROW_SCALE, frame_polygons, frames_extent

WIDTH_PX = 720.0
MARGIN_PX = 12.0
DRAWN_FORCE = 1e-9
GRASP_NAMES = {0: "form_closure", 1: "force_closure", 2: "unstable"}
PALM, LINK, OBJECT, OBJECT_EDGE, CONTACT = "#8c8c8c", "#c4c4c4", "#a9cce3", "#1b4f72", "#c0392b"


class View:
    """W (y up, scene length unit) onto SVG pixels (y down): x' = MARGIN + (x - xmin) s,
    y' = MARGIN + (ymax - y) s."""

    def __init__(self, xlim, ylim):
        self.xmin, self.ymax = xlim[0], ylim[1]
        self.scale = (WIDTH_PX - 2 * MARGIN_PX) / (xlim[1] - xlim[0])
        self.height = 2 * MARGIN_PX + (ylim[1] - ylim[0]) * self.scale

    def point(self, p):
        return (MARGIN_PX + (p[0] - self.xmin) * self.scale, MARGIN_PX + (self.ymax - p[1]) * self.scale)

    def points(self, pts):
        return " ".join("%.2f,%.2f" % self.point(p) for p in pts)


def _frame(sample):
    return (list(sample.joints_rad), (sample.X_WO.x, sample.X_WO.y, sample.X_WO.theta_rad),
            [(tuple(c.p_WC), tuple(c.n_C_W), c.force) for c in sample.contacts])


def picked_samples(count, stride):
    """The sample indices drawn: 0, stride, 2 stride, ... and the last one."""
    picks = list(range(0, count, stride))
    if picks and picks[-1] != count - 1:
        picks.append(count - 1)
    return picks


def frame_svg(scene, sample, view):
    """The SVG elements of one sample (a list of strings, no enclosing group)."""
    joints, pose, contacts = _frame(sample)
    hand_w, obj = frame_polygons(scene.hand, scene.outline, joints, pose)
    out = []
    for j, poly in enumerate(hand_w):
        out.append(f'<polygon class="{"palm" if j == 0 else "link"}" points="{view.points(poly)}" '
                   f'fill="{PALM if j == 0 else LINK}"/>')
    out.append(f'<polygon class="object" points="{view.points(obj)}" fill="{OBJECT}" stroke="{OBJECT_EDGE}" '
               f'stroke-width="1.5"/>')
    centre = np.array(pose[:2], dtype=float)
    for k, v in enumerate(obj):
        x, y = view.point(centre + 0.78 * (v - centre))
        out.append(f'<text class="vertex-label" x="{x:.2f}" y="{y:.2f}">v{k}</text>')
    for point, normal, force in contacts:
        p = np.asarray(point, dtype=float)
        x, y = view.point(p)
        if force > DRAWN_FORCE:
            tx, ty = view.point(p + FORCE_ARROW_SCALE * force * np.asarray(normal, dtype=float))
            out.append(f'<line class="force" x1="{x:.2f}" y1="{y:.2f}" x2="{tx:.2f}" y2="{ty:.2f}" '
                       f'marker-end="url(#head)"/>')
        out.append(f'<circle class="contact" cx="{x:.2f}" cy="{y:.2f}" r="3"/>')
    return out


def _defs():
    return ('<defs><marker id="head" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="5" markerHeight="5" '
            f'orient="auto-start-reverse"><path d="M 0 0 L 10 5 L 0 10 z" fill="{CONTACT}"/></marker></defs>'
            f'<style>.palm,.link{{stroke:#333;stroke-width:1}} .force{{stroke:{CONTACT};stroke-width:2}} '
            f'.contact{{fill:{CONTACT};stroke:white;stroke-width:0.8}} '
            f'.vertex-label{{font:11px sans-serif;fill:{OBJECT_EDGE};text-anchor:middle;dominant-baseline:central}}'
            '</style>')


SCRIPT = """
(function () {
  var frames = document.querySelectorAll("#frames > g.frame");
  var slider = document.getElementById("slider");
  var play = document.getElementById("play");
  var label = document.getElementById("label");
  var shown = 0, timer = null;
  var delay = Math.max(20, Math.round(12000 / frames.length));
  function show(i) {
    frames[shown].style.display = "none";
    shown = i;
    var f = frames[i];
    f.style.display = "";
    slider.value = String(i);
    label.textContent = "frame " + i + " of " + (frames.length - 1) + ": sample " + f.getAttribute("data-sample") +
        ", t = " + Number(f.getAttribute("data-t")).toFixed(2) + " s, " + f.getAttribute("data-grasp");
  }
  function stop() {
    if (timer !== null) { clearInterval(timer); timer = null; }
    play.textContent = "Play";
  }
  slider.addEventListener("input", function () { stop(); show(parseInt(slider.value, 10)); });
  play.addEventListener("click", function () {
    if (timer !== null) { stop(); return; }
    if (shown === frames.length - 1) show(0);
    play.textContent = "Pause";
    timer = setInterval(function () {
      if (shown + 1 >= frames.length) stop(); else show(shown + 1);
    }, delay);
  });
  show(0);
})();
"""


def _extent(scene, samples, picks):
    return frames_extent(scene.hand, scene.outline, [_frame(samples[i]) for i in picks])


def animation_html(req, scene, stride=1):
    """The page's text for the request's trajectory (PlotError when it has none)."""
    traj = req.trajectory
    if traj is None or len(traj.samples) == 0:
        state = STATE_NAMES.get(req.status.state, req.status.state) if req.status is not None else "no status"
        raise PlotError(f"request {req.request_id!r} has no trajectory ({state}): nothing to animate")
    if stride < 1:
        raise PlotError(f"--stride {stride}: at least 1")
    samples = traj.samples
    picks = picked_samples(len(samples), stride)
    view = View(*_extent(scene, samples, picks))
    frames = []
    for n, i in enumerate(picks):
        s = samples[i]
        body = "\n".join(frame_svg(scene, s, view))
        hidden = "" if n == 0 else ' style="display:none"'
        frames.append(f'<g class="frame" data-sample="{i}" data-t="{s.t_s!r}" '
                      f'data-grasp="{GRASP_NAMES.get(s.grasp, "?")}"{hidden}>\n{body}\n</g>')
    state = STATE_NAMES.get(req.status.state, str(req.status.state)) if req.status is not None else "no status"
    title = html.escape(f"{traj.scene or req.request_id}: {state}, {len(samples)} samples")
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>regrasp plan {title}</title>
<style>
body {{ font-family: sans-serif; margin: 1em; }}
#controls {{ display: flex; gap: 1em; align-items: center; margin: 0.5em 0; }}
#slider {{ width: {WIDTH_PX * 0.6:.0f}px; }}
</style>
</head>
<body>
<h1 style="font-size:1.2em">{title}</h1>
<div id="controls">
<button id="play" type="button">Play</button>
<input id="slider" type="range" min="0" max="{len(picks) - 1}" step="1" value="0" aria-label="frame">
<span id="label">frame 0</span>
</div>
<svg id="stage" xmlns="http://www.w3.org/2000/svg" width="{WIDTH_PX:.0f}" height="{view.height:.0f}" \
viewBox="0 0 {WIDTH_PX:.0f} {view.height:.2f}">
{_defs()}
<rect width="100%" height="100%" fill="white"/>
<g id="frames">
{chr(10).join(frames)}
</g>
</svg>
<p>{len(picks)} frames (stride {stride} over {len(samples)} trajectory samples, the last included). Grey: palm and finger links; blue: the object (vN its vertices); red: contacts and contact forces \
({FORCE_ARROW_SCALE:g} length units per |g_ext|).</p>
<script>{SCRIPT}</script>
</body>
</html>
"""


def still_svg(req, scene, index=None):
    """A standalone SVG of one trajectory sample (default the middle one), drawn as in the page."""
    samples = req.trajectory.samples
    i = len(samples) // 2 if index is None else index
    s = samples[i]
    view = View(*_extent(scene, samples, [i]))
    body = "\n".join(frame_svg(scene, s, view))
    caption = html.escape(f"{req.trajectory.scene or req.request_id}: sample {i} of {len(samples)}, "
                          f"t = {s.t_s:.2f} s, {GRASP_NAMES.get(s.grasp, '?')}")
    height = view.height + 22
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<svg xmlns="http://www.w3.org/2000/svg" '
            f'width="{WIDTH_PX:.0f}" height="{height:.0f}" viewBox="0 0 {WIDTH_PX:.0f} {height:.2f}">\n'
            f'{_defs()}\n<rect width="100%" height="100%" fill="white"/>\n{body}\n'
            f'<text class="caption" x="{MARGIN_PX:.0f}" y="{view.height + 12:.2f}" '
            f'style="font:13px sans-serif">{caption}</text>\n</svg>\n')


def write_animation(req, scene, out_dir, stride=1):
    """Writes out_dir/plan.html and out_dir/plan-still.svg; returns their paths."""
    page = animation_html(req, scene, stride)
    paths = [pathlib.Path(out_dir) / "plan.html", pathlib.Path(out_dir) / "plan-still.svg"]
    paths[0].write_text(page)
    paths[1].write_text(still_svg(req, scene))
    return paths

