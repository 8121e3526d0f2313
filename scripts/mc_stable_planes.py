#!/usr/bin/env python3
"""Independent Monte-Carlo reference for the quasi-static resting probabilities of toppling
shapes (issue: object model). Run once; its output is committed as
tests/data/stable_planes_mc.json and read by tests/stable_planes.rs.

Model (docs/conventions.md), implemented here without any of semgrasp's code:
1. Drop direction d uniform on the sphere (400 000 samples, seed 20261213). The object first
   lies on the hull facet hit by the ray from the centre of mass along d (ray-plane
   intersection against every facet plane of scipy's Qhull hull).
2. From that facet, simulate quasi-static rolling in the world frame: the lowest vertices are
   the support set; if the centre of mass projects strictly inside their 2D hull the object
   rests; otherwise it rotates in 0.02 degree steps about the horizontal line through the
   support point nearest to the centre's projection (the direction gravity tips it), and is
   lowered back onto the table, until it rests.
3. The resting facet is the hull facet whose outward normal is nearest to world down.

Centre of mass: the uniform-density centroid of the hull, by tetrahedra from an interior point.
Usage: python3 scripts/mc_stable_planes.py > tests/data/stable_planes_mc.json
Needs numpy and scipy (pip install numpy scipy).
"""
import json
import sys

import numpy as np
from scipy.spatial import ConvexHull

SAMPLES = 400_000
SEED = 20261213
STEP = np.radians(0.02)


def facets(hull):
    """Merge coplanar Qhull triangles: unique (normal, offset) planes."""
    planes = []
    for eq in hull.equations:
        n, off = eq[:3], eq[3]
        for p in planes:
            if np.dot(p[0], n) > 1 - 1e-9 and abs(p[1] - off) < 1e-9:
                break
        else:
            planes.append((n / np.linalg.norm(n), off))
    return planes


def centroid(v, hull):
    o = v.mean(axis=0)
    vol, mom = 0.0, np.zeros(3)
    for s in hull.simplices:
        a, b, c = v[s]
        tv = abs(np.dot(a - o, np.cross(b - o, c - o))) / 6.0
        vol += tv
        mom += tv * (a + b + c + o) / 4.0
    return mom / vol


def hull2d_contains(pts, p, tol):
    """Is p strictly inside the 2D convex hull of pts (by more than tol)?"""
    if len(pts) < 3:
        return False
    try:
        h = ConvexHull(pts)
    except Exception:
        return False
    # equations: n.x + off <= 0 inside
    return bool(np.all(h.equations[:, :2] @ p + h.equations[:, 2] < -tol))


def nearest_support_point(pts, p):
    if len(pts) == 1:
        return pts[0]
    best, bd = None, np.inf
    if len(pts) >= 3:
        try:
            h = ConvexHull(pts)
            ring = pts[h.vertices]
        except Exception:
            ring = pts
    else:
        ring = pts
    m = len(ring)
    for i in range(m):
        a, b = ring[i], ring[(i + 1) % m]
        ab = b - a
        t = np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-300), 0, 1)
        q = a + t * ab
        d = np.linalg.norm(p - q)
        if d < bd:
            best, bd = q, d
    return best


def rotation_to_down(n):
    """Rotation taking unit n to (0,0,-1)."""
    down = np.array([0.0, 0.0, -1.0])
    v = np.cross(n, down)
    c = np.dot(n, down)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + k + k @ k * (1 / (1 + c))


def axis_rotation(a, th):
    a = a / np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(th) * k + (1 - np.cos(th)) * k @ k


def roll(v, c, n0, scale):
    """Quasi-static rolling from facet normal n0; returns the final down direction (object frame)."""
    r = rotation_to_down(n0)
    w = (v - c) @ r.T
    tol = 2.5 * STEP * scale
    for _ in range(200_000):
        z = w[:, 2]
        zmin = z.min()
        sup = w[z < zmin + tol][:, :2]
        p = np.zeros(2)
        if hull2d_contains(sup, p, 1e-9 * scale):
            return r.T @ np.array([0.0, 0.0, -1.0])
        q = nearest_support_point(sup, p)
        u = p - q
        u = np.array([u[0], u[1], 0.0]) / max(np.linalg.norm(u), 1e-300)
        a = np.cross([0.0, 0.0, 1.0], u)
        rot = axis_rotation(a, STEP)
        pivot = np.array([q[0], q[1], zmin])
        w = (w - pivot) @ rot.T + pivot
        r = rot @ r
    raise RuntimeError("no rest")


def case(name, v):
    v = np.asarray(v, dtype=float)
    hull = ConvexHull(v)
    c = centroid(v, hull)
    planes = facets(hull)
    scale = np.max(np.linalg.norm(v - c, axis=1))
    rng = np.random.default_rng(SEED)
    d = rng.normal(size=(SAMPLES, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    N = np.array([p[0] for p in planes])
    b = np.array([-p[1] for p in planes])
    nd = d @ N.T
    t = np.where(nd > 1e-15, (b - N @ c)[None, :] / np.where(nd > 1e-15, nd, 1.0), np.inf)
    first = np.argmin(t, axis=1)
    counts = np.bincount(first, minlength=len(planes))
    rest = {}
    for f, cnt in enumerate(counts):
        if cnt == 0:
            continue
        down = roll(v, c, N[f], scale)
        g = int(np.argmax(N @ down))
        rest[g] = rest.get(g, 0) + int(cnt)
    out = [
        {"normal": N[g].tolist(), "count": cnt, "probability": cnt / SAMPLES}
        for g, cnt in sorted(rest.items(), key=lambda kv: -kv[1])
    ]
    return {"name": name, "vertices": v.tolist(), "center_of_mass": c.tolist(), "samples": SAMPLES, "rest": out}


def main():
    # A triangular prism leaning over its base: the base (y = 0, x 0..0.04) cannot hold the
    # centroid (x = 0.0467), so drops onto it topple.
    tri = [(0.0, 0.0), (0.04, 0.0), (0.10, 0.03)]
    prism = [(x, y, z) for z in (-0.025, 0.025) for (x, y) in tri]
    # An irregular convex polytope: 12 seeded random points.
    rng = np.random.default_rng(7)
    pts = rng.uniform(-1, 1, size=(12, 3)) * np.array([0.06, 0.04, 0.03])
    hull = ConvexHull(pts)
    irregular = pts[hull.vertices]
    # A square-based pyramid with the apex far off to one side (leans over its base edge).
    pyramid = [(-0.03, -0.03, 0), (0.03, -0.03, 0), (0.03, 0.03, 0), (-0.03, 0.03, 0), (0.09, 0.0, 0.05)]
    doc = {
        "how": __doc__.strip(),
        "cases": [case("leaning_prism", prism), case("irregular_polytope", irregular), case("leaning_pyramid", pyramid)],
    }
    json.dump(doc, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
