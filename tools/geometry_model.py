"""Pure scene geometry from docs/formats.md §1, re-implemented independently of the engine
(numpy only): object outlines, planar transforms, the hand's forward kinematics, point-segment
distance, outward edge normals and the separating-axis separation of two convex polygons.

Shared by the Python checks in tests/tools (cli_test.py, plan_check.py) and tools/plot_plan.py. Conventions: points are
rows of an (n, 2) array, angles are radians, polygons are convex and counter-clockwise.
"""
import math

import numpy as np


def object_vertices(obj):
    """O-frame vertices of a scene `object` (its `polygon`, or the vertices of `regular`)."""
    if "polygon" in obj:
        return np.array(obj["polygon"], dtype=float)
    reg = obj["regular"]
    n, r, rot = reg["sides"], reg["circumradius"], math.radians(reg.get("rotation_deg", 0.0))
    return np.array([[r * math.cos(rot + 2 * math.pi * k / n), r * math.sin(rot + 2 * math.pi * k / n)]
                     for k in range(n)])


def transform(x, y, theta, pts):
    """The points pts (rows) rotated by theta and then translated by (x, y)."""
    c, s = math.cos(theta), math.sin(theta)
    return pts @ np.array([[c, s], [-s, c]]) + np.array([x, y])


def hand_polygons_world(hand, joints):
    """World vertices of every hand polygon (palm first), planar DH as docs/formats.md §1 states
    it."""
    pose = hand["palm"].get("pose", {})
    px, py, pt = pose.get("x", 0.0), pose.get("y", 0.0), math.radians(pose.get("theta_deg", 0.0))
    out = [transform(px, py, pt, np.array(hand["palm"]["polygon"], dtype=float))]
    k = 0
    for finger in hand["fingers"]:
        bx, by = transform(px, py, pt, np.array([finger["base"]], dtype=float))[0]
        angle = pt
        for j, link in enumerate(finger["links"]):
            angle += joints[k]
            k += 1
            out.append(transform(bx, by, angle, np.array(link["polygon"], dtype=float)))
            bx += link["length"] * math.cos(angle)
            by += link["length"] * math.sin(angle)
    return out


def seg_dist(p, a, b):
    """Distance from point p to the segment from a to b."""
    d = b - a
    t = min(1.0, max(0.0, float(np.dot(p - a, d) / np.dot(d, d))))
    return float(np.linalg.norm(p - (a + t * d)))


def outward(poly, i):
    """Unit outward normal of edge i (vertex i to i+1) of a CCW polygon."""
    d = poly[(i + 1) % len(poly)] - poly[i]
    n = np.array([d[1], -d[0]])
    return n / np.linalg.norm(n)


def separation(a, b):
    """Separating-axis value of convex polygons a and b: the largest, over every edge normal of
    either polygon, of the gap between them along it. > 0: apart; <= 0: minus the penetration
    depth."""
    best = -math.inf
    for p, q in ((a, b), (b, a)):
        for i in range(len(p)):
            n = outward(p, i)
            best = max(best, min(float(np.dot(v - p[i], n)) for v in q))
    return best
