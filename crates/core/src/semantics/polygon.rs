//! Small planar-polygon kernels: Newell normals, ear-clipping triangulation, 2D convex hulls,
//! point-in-convex-polygon distances.
//!
//! In: polygon corners (3D, or 2D in a plane basis). Out: triangles as corner indices, hulls
//! as counter-clockwise corner lists, signed distances to a convex polygon's border.

use nalgebra::{Point2, Point3, Vector3};

/// Newell's normal of a polygon (unnormalised; robust for non-planar and concave polygons).
pub fn newell_normal(points: &[Point3<f64>]) -> Vector3<f64> {
    let mut n = Vector3::zeros();
    for (i, a) in points.iter().enumerate() {
        let b = points[(i + 1) % points.len()];
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    n
}

/// An orthonormal basis `(u, v)` of the plane with normal `n` (unit).
pub fn plane_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let a = if n.x.abs() > 0.9 { Vector3::y() } else { Vector3::x() };
    let u = n.cross(&a).normalize();
    let v = n.cross(&u);
    (u, v)
}

fn cross2(o: Point2<f64>, a: Point2<f64>, b: Point2<f64>) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// Triangulates a simple polygon by ear clipping in its best-fit plane, keeping the corners'
/// winding. Falls back to a fan when the polygon is not simple. Returns corner-index triples.
pub fn triangulate(points: &[Point3<f64>]) -> Vec<[usize; 3]> {
    let n = points.len();
    if n < 3 {
        return Vec::new();
    }
    if n == 3 {
        return vec![[0, 1, 2]];
    }
    let normal = newell_normal(points);
    let len = normal.norm();
    if len.is_nan() || len <= 0.0 {
        return fan(n);
    }
    let (u, v) = plane_basis(&(normal / len));
    let p2: Vec<Point2<f64>> =
        points.iter().map(|p| Point2::new(p.coords.dot(&u), p.coords.dot(&v))).collect();
    if is_convex(&p2) {
        // A convex polygon (a cylinder's 20000-gon cap) needs no ear search: the fan is exact,
        // in O(n) rather than ear clipping's O(n²).
        return fan(n);
    }
    let mut idx: Vec<usize> = (0..n).collect();
    let mut out = Vec::with_capacity(n - 2);
    let mut guard = 0;
    while idx.len() > 3 && guard < n * n {
        guard += 1;
        let m = idx.len();
        let mut clipped = false;
        for i in 0..m {
            let (ia, ib, ic) = (idx[(i + m - 1) % m], idx[i], idx[(i + 1) % m]);
            let (a, b, c) = (p2[ia], p2[ib], p2[ic]);
            if cross2(a, b, c) <= 0.0 {
                continue; // reflex or flat corner
            }
            let contains_other = idx.iter().any(|&j| {
                j != ia
                    && j != ib
                    && j != ic
                    && cross2(a, b, p2[j]) >= 0.0
                    && cross2(b, c, p2[j]) >= 0.0
                    && cross2(c, a, p2[j]) >= 0.0
            });
            if !contains_other {
                out.push([ia, ib, ic]);
                idx.remove(i);
                clipped = true;
                break;
            }
        }
        if !clipped {
            return fan(n);
        }
    }
    if idx.len() == 3 {
        out.push([idx[0], idx[1], idx[2]]);
    }
    out
}

/// Convex and simple, counter-clockwise: no right turn, and the turns add up to one full
/// turn (a star that winds twice has only left turns too).
fn is_convex(p: &[Point2<f64>]) -> bool {
    let n = p.len();
    let mut total = 0.0;
    for i in 0..n {
        let (a, b, c) = (p[i], p[(i + 1) % n], p[(i + 2) % n]);
        let (e, f) = (b - a, c - b);
        let turn = e.x * f.y - e.y * f.x;
        if turn < 0.0 {
            return false;
        }
        total += turn.atan2(e.dot(&f));
    }
    (total - std::f64::consts::TAU).abs() < 1e-6
}

fn fan(n: usize) -> Vec<[usize; 3]> {
    (1..n - 1).map(|i| [0, i, i + 1]).collect()
}

/// Convex hull of 2D points (Andrew's monotone chain), counter-clockwise, without collinear
/// points. Returns indices into `points`.
pub fn convex_hull_2d(points: &[Point2<f64>]) -> Vec<usize> {
    let mut order: Vec<usize> = octagon_survivors(points);
    order.sort_by(|&a, &b| points[a].x.total_cmp(&points[b].x).then(points[a].y.total_cmp(&points[b].y)));
    order.dedup_by(|a, b| points[*a] == points[*b]);
    if order.len() < 3 {
        return order;
    }
    let mut hull: Vec<usize> = Vec::with_capacity(order.len() * 2);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &usize>> =
            if pass == 0 { Box::new(order.iter()) } else { Box::new(order.iter().rev()) };
        for &i in iter {
            while hull.len() >= start + 2
                && cross2(points[hull[hull.len() - 2]], points[hull[hull.len() - 1]], points[i]) <= 0.0
            {
                hull.pop();
            }
            hull.push(i);
        }
        hull.pop();
    }
    hull
}

/// The points not strictly inside the octagon of extremes along ±x, ±y and the diagonals
/// (Akl–Toussaint): those cannot be hull vertices, and for a round outline (a projected
/// scan) they are most of the points, so the sort that follows has far fewer to order.
fn octagon_survivors(points: &[Point2<f64>]) -> Vec<usize> {
    if points.len() < 64 {
        return (0..points.len()).collect();
    }
    let dirs = [
        (1.0, 0.0),
        (1.0, 1.0),
        (0.0, 1.0),
        (-1.0, 1.0),
        (-1.0, 0.0),
        (-1.0, -1.0),
        (0.0, -1.0),
        (1.0, -1.0),
    ];
    let mut ext = [0usize; 8];
    for (k, &(dx, dy)) in dirs.iter().enumerate() {
        let score = |i: usize| points[i].x * dx + points[i].y * dy;
        ext[k] = (0..points.len()).fold(0, |b, i| if score(i) > score(b) { i } else { b });
    }
    let mut poly: Vec<Point2<f64>> = ext.iter().map(|&i| points[i]).collect();
    poly.dedup();
    if poly.len() > 1 && poly.first() == poly.last() {
        poly.pop();
    }
    if poly.len() < 3 {
        return (0..points.len()).collect();
    }
    (0..points.len())
        .filter(|&i| (0..poly.len()).any(|k| cross2(poly[k], poly[(k + 1) % poly.len()], points[i]) <= 0.0))
        .collect()
}

/// Signed distance from `p` to the border of the convex counter-clockwise polygon `poly`:
/// positive inside, negative outside. Also returns the index `i` of the nearest edge
/// `poly[i] → poly[i+1]`.
pub fn signed_border_distance(poly: &[Point2<f64>], p: Point2<f64>) -> (f64, usize) {
    let m = poly.len();
    let mut inside = m >= 3;
    let mut best = (f64::INFINITY, 0usize, f64::NEG_INFINITY);
    for i in 0..m {
        let a = poly[i];
        let b = poly[(i + 1) % m];
        let ab = b - a;
        let len2 = ab.norm_squared();
        let t = if len2 > 0.0 { ((p - a).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
        let d = (p - (a + ab * t)).norm();
        let side = cross2(a, b, p);
        if side < 0.0 {
            inside = false;
        }
        // Ties (the nearest point is a shared corner): prefer the edge p lies further beyond.
        let beyond = if len2 > 0.0 { -side / len2.sqrt() } else { 0.0 };
        if d < best.0 - 1e-15 || ((d - best.0).abs() <= 1e-15 && beyond > best.2) {
            best = (d, i, beyond);
        }
    }
    (if inside { best.0 } else { -best.0 }, best.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn concave_l_shape_triangulates_inside() {
        let pts: Vec<Point3<f64>> = [(0., 0.), (2., 0.), (2., 1.), (1., 1.), (1., 2.), (0., 2.)]
            .iter()
            .map(|&(x, y)| Point3::new(x, y, 0.0))
            .collect();
        let tris = triangulate(&pts);
        assert_eq!(tris.len(), 4);
        let area: f64 =
            tris.iter().map(|t| 0.5 * (pts[t[1]] - pts[t[0]]).cross(&(pts[t[2]] - pts[t[0]])).z).sum();
        assert!((area - 3.0).abs() < 1e-12, "area {area}");
    }

    /// With the octagon filter in front, the hull of a few thousand points in a disc and in a
    /// square contains every point and has the vertices of the unfiltered monotone chain.
    #[test]
    fn hull_2d_with_octagon_filter_matches_brute_force() {
        let mut seed = 11u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for round in [true, false] {
            let pts: Vec<Point2<f64>> = (0..4000)
                .map(|_| {
                    let (a, r) = (std::f64::consts::TAU * rnd(), rnd().sqrt());
                    if round { Point2::new(r * a.cos(), r * a.sin()) } else { Point2::new(rnd(), rnd()) }
                })
                .collect();
            let hull = convex_hull_2d(&pts);
            let poly: Vec<Point2<f64>> = hull.iter().map(|&i| pts[i]).collect();
            for p in &pts {
                assert!((0..poly.len()).all(|k| cross2(poly[k], poly[(k + 1) % poly.len()], *p) >= -1e-15));
            }
            // The monotone chain over all the points, unfiltered.
            let mut all: Vec<usize> = (0..pts.len()).collect();
            all.sort_by(|&a, &b| pts[a].x.total_cmp(&pts[b].x).then(pts[a].y.total_cmp(&pts[b].y)));
            let mut chain: Vec<usize> = Vec::new();
            for pass in 0..2 {
                let start = chain.len();
                let seq: Vec<usize> =
                    if pass == 0 { all.clone() } else { all.iter().rev().copied().collect() };
                for i in seq {
                    while chain.len() >= start + 2
                        && cross2(pts[chain[chain.len() - 2]], pts[chain[chain.len() - 1]], pts[i]) <= 0.0
                    {
                        chain.pop();
                    }
                    chain.push(i);
                }
                chain.pop();
            }
            let (mut a, mut b) = (hull.clone(), chain);
            a.sort_unstable();
            b.sort_unstable();
            assert_eq!(a, b, "round {round}");
        }
    }

    #[test]
    fn square_border_distances() {
        let sq = [Point2::new(0., 0.), Point2::new(1., 0.), Point2::new(1., 1.), Point2::new(0., 1.)];
        let (d, _) = signed_border_distance(&sq, Point2::new(0.5, 0.25));
        assert!((d - 0.25).abs() < 1e-12);
        let (d, e) = signed_border_distance(&sq, Point2::new(0.5, -0.5));
        assert!((d + 0.5).abs() < 1e-12);
        assert_eq!(e, 0);
    }

    #[test]
    fn hull_2d_drops_interior_and_collinear() {
        let pts = [
            Point2::new(0., 0.),
            Point2::new(1., 0.),
            Point2::new(0.5, 0.),
            Point2::new(1., 1.),
            Point2::new(0.5, 0.5),
            Point2::new(0., 1.),
        ];
        let h = convex_hull_2d(&pts);
        assert_eq!(h.len(), 4);
    }
}
