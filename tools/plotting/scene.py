"""The scene as the plots need it, and the geometry of one drawn motion frame.

Scene reads a regrasp.scene/1 file for the parts a figure draws or labels (hand, object outline,
gravity, joint names and limits); frame_polygons() and frames_extent() place the hand and the
object of a sample in the W frame and find axis limits that hold a set of frames, their force
arrows included. The geometry itself is tools/geometry_model.py (independent of the engine).
"""
import pathlib

import numpy as np
import yaml

from geometry_model import hand_polygons_world, object_vertices, transform

from .errors import PlotError, one_line

# Length of a force arrow per unit of force (|g_ext| = 1), in scene length units.
FORCE_ARROW_SCALE = 12.0


class Scene:
    """The parts of a scene file the plots need: hand (as in the YAML), object outline (O frame),
    gravity g_ext (W frame), joint names and limits (degrees, None where the scene has none)."""

    def __init__(self, path, text=None):
        """The scene file at path, or (text given) the scene text itself, path then naming where it
        came from in messages and the summary ("LOG (request ID)")."""
        self.path = str(path)
        if text is None:
            try:
                text = pathlib.Path(path).read_text()
            except (OSError, UnicodeDecodeError) as e:
                raise PlotError(f"cannot read scene {path}: {one_line(getattr(e, 'strerror', None) or e)}") from None
        try:
            doc = yaml.safe_load(text)
        except yaml.YAMLError as e:
            raise PlotError(f"{path}: not YAML: {one_line(e)}") from None
        if not isinstance(doc, dict) or doc.get("format") != "regrasp.scene/1":
            raise PlotError(f"{path}: not a regrasp scene (no 'format: regrasp.scene/1')")
        try:
            self.name = str(doc.get("name", ""))
            self.hand = doc["hand"]
            self.outline = object_vertices(doc["object"])
            if self.outline.ndim != 2 or self.outline.shape[0] < 3 or self.outline.shape[1] != 2:
                raise ValueError("object: needs at least 3 [x, y] vertices")
            self.gravity = np.array(doc.get("gravity", [0.0, -1.0]), dtype=float).reshape(2)
            self.joint_names, self.joint_limits_deg, self.polygon_names = [], [], ["palm"]
            for f, finger in enumerate(self.hand["fingers"]):
                name = finger.get("name", f"finger {f}")
                for j, link in enumerate(finger["links"]):
                    self.joint_names.append(f"{name} joint {j}")
                    self.polygon_names.append(f"{name} link {j}")
                    limits = finger.get("limits_deg") if j == 0 else link.get("limits_deg")
                    self.joint_limits_deg.append(tuple(float(v) for v in limits) if limits else None)
            hand_polygons_world(self.hand, [0.0] * len(self.joint_names))  # the hand must be drawable
        except (KeyError, IndexError, TypeError, ValueError, AttributeError) as e:
            what = f"missing key {e}" if isinstance(e, KeyError) else one_line(e)
            raise PlotError(f"{path}: not a usable regrasp scene: {what}") from None
        self.num_joints = len(self.joint_names)
        # The object's size: its largest vertex distance from the centre of gravity (O origin).
        self.radius = float(np.max(np.linalg.norm(self.outline, axis=1)))
        self.g_norm = float(np.linalg.norm(self.gravity))


def frame_polygons(hand, outline, joints, pose):
    """World vertices of the hand polygons (palm first) and of the object for one sample;
    pose is the object's (x, y, theta_rad) X_WO."""
    x, y, theta = pose
    return hand_polygons_world(hand, joints), transform(x, y, theta, outline)


def frames_extent(hand, outline, frames, arrow_scale=FORCE_ARROW_SCALE, margin=0.05):
    """Axis limits ((xmin, xmax), (ymin, ymax)) that hold every hand polygon, the object and every
    force arrow of frames, an iterable of (joints, pose, contacts) as draw_frame takes them, plus
    a margin (fraction of the larger side)."""
    pts = []
    for joints, pose, contacts in frames:
        hand_w, obj = frame_polygons(hand, outline, joints, pose)
        pts.extend(hand_w)
        pts.append(obj)
        for point, normal, force in contacts:
            p = np.asarray(point, dtype=float)
            pts.append(np.array([p, p + arrow_scale * force * np.asarray(normal, dtype=float)]))
    pts = np.vstack(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = margin * float(max(hi - lo))
    return (lo[0] - pad, hi[0] + pad), (lo[1] - pad, hi[1] + pad)
