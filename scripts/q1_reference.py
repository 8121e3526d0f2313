#!/usr/bin/env python3
"""Reference epsilon (Ferrari-Canny Q1) for near-degenerate grasps, from scipy's qhull.
Run once; the output is committed as tests/data/q1_reference.json and read by
tests/quality.rs.

Wrenches follow docs/conventions.md, implemented here independently of semgrasp: edge j of
the cone at unit normal n is n + mu (cos phi_j t1 + sin phi_j t2), phi_j = 2 pi j / m, with
a = (1,0,0) unless |n_x| > 0.9 then (0,1,0), t1 = normalize(n x a), t2 = n x t1; the wrench
of force f at p is (f, (p - c) x f / rho). Epsilon is the smallest distance from the origin to
a hull facet (-offset of scipy's equations) when the origin is strictly inside; 0 when qhull
reports the set degenerate (rank < 6) or the origin is not inside.
Usage: python3 scripts/q1_reference.py > tests/data/q1_reference.json (numpy, scipy).
"""
import json
import sys

import numpy as np
from scipy.spatial import ConvexHull


def basis(n):
    a = np.array([0.0, 1.0, 0.0]) if abs(n[0]) > 0.9 else np.array([1.0, 0.0, 0.0])
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def wrenches(contacts, mu, m, c, rho):
    out = []
    for p, n in contacts:
        p, n = np.asarray(p, float), np.asarray(n, float)
        n = n / np.linalg.norm(n)
        t1, t2 = basis(n)
        for j in range(m):
            phi = 2 * np.pi * j / m
            f = n + mu * (np.cos(phi) * t1 + np.sin(phi) * t2)
            out.append(np.concatenate([f, np.cross(p - c, f) / rho]))
    return np.array(out)


def epsilon(w):
    try:
        hull = ConvexHull(w)
    except Exception:
        return 0.0
    d = -hull.equations[:, -1]
    e = float(d.min())
    return e if e > 1e-10 else 0.0


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def cases():
    out = []
    c = np.array([0.0, 0.0, 0.0])
    rho = 0.05
    for d in (1e-2, 1e-4, 1e-6, 1e-8):
        # Four contacts whose normals lie nearly in the xy plane (tilted by d).
        pts = [(0.04, 0, 0.01), (-0.04, 0, -0.01), (0, 0.04, 0.012), (0, -0.04, -0.008)]
        ns = [(-1, 0, d), (1, 0, -d), (0, -1, d), (0, 1, d)]
        out.append(("coplanar_normals_%g" % d, 0.5, 8, [(p, unit(n)) for p, n in zip(pts, ns)]))
        # A nearly antipodal pair plus a third contact nearly on their line.
        pts = [(0.04, 0, 0), (-0.04, d, 0), (0.0, 0.0, 0.04 * d)]
        ns = [(-1, 0, 0), (1, 0, 0), (0.0, -d, -1.0)]
        out.append(("antipodal_pair_%g" % d, 0.6, 8, [(p, unit(n)) for p, n in zip(pts, ns)]))
        # Four contacts nearly on one line (the x axis), normals around it.
        pts = [(-0.03, 0, 0), (-0.01, d, 0), (0.01, 0, d), (0.03, -d, d)]
        ns = [(0.2, -1, 0), (0.2, 0, -1), (-0.2, 1, 0), (-0.2, 0, 1)]
        out.append(("collinear_contacts_%g" % d, 0.8, 8, [(p, unit(n)) for p, n in zip(pts, ns)]))
        # Three symmetric contacts on a sphere, perturbed by d, with few edges.
        pts, ns = [], []
        for k in range(3):
            a = 2 * np.pi * k / 3 + d
            p = 0.04 * np.array([np.cos(a), np.sin(a), d])
            pts.append(tuple(p))
            ns.append(tuple(-p / np.linalg.norm(p)))
        out.append(("tripod_sphere_%g" % d, 0.7, 4, list(zip(pts, ns))))
    rng = np.random.default_rng(11)
    for k in range(16):
        # Random grasps close to the force-closure boundary: friction scaled down until small.
        n_c = 3 + k % 4
        pts, ns = [], []
        for _ in range(n_c):
            v = rng.normal(size=3)
            v /= np.linalg.norm(v)
            pts.append(tuple(0.04 * v))
            ns.append(tuple(unit(-v + 0.5 * rng.normal(size=3))))
        mu = [0.05, 0.1, 0.3, 1.0][k % 4]
        out.append(("random_%d" % k, mu, 8 if k % 2 else 6, list(zip(pts, ns))))
    # Grasps at the edge of force closure: friction just above the critical value found by
    # bisection, so that the origin lies a hair inside the hull (tiny positive epsilon).
    rng = np.random.default_rng(29)
    made = 0
    while made < 6:
        pts, ns = [], []
        for _ in range(4):
            v = rng.normal(size=3)
            v /= np.linalg.norm(v)
            pts.append(tuple(0.04 * v))
            ns.append(tuple(unit(-v + 0.4 * rng.normal(size=3))))
        contacts = list(zip(pts, ns))
        if epsilon(wrenches(contacts, 1.0, 8, c, rho)) <= 0:
            continue
        lo, hi = 0.0, 1.0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if epsilon(wrenches(contacts, mid, 8, c, rho)) > 0:
                hi = mid
            else:
                lo = mid
        for rel in (1e-2, 1e-4):
            out.append(("closure_edge_%d_%g" % (made, rel), hi * (1 + rel), 8, contacts))
        made += 1
    return out, c, rho


def main():
    all_cases, c, rho = cases()
    doc = []
    for name, mu, m, contacts in all_cases:
        w = wrenches(contacts, mu, m, c, rho)
        doc.append({
            "name": name, "mu": mu, "edges": m, "torque_radius": rho, "center_of_mass": c.tolist(),
            "contacts": [[list(map(float, p)), list(map(float, n))] for p, n in contacts],
            "epsilon": epsilon(w),
        })
    json.dump(doc, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
