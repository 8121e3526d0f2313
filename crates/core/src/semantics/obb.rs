//! A tight oriented bounding box and the three middle planes.
//!
//! In: hull vertices and candidate directions (principal axes, the largest hull facets'
//! normals). Out: an [`Obb`]. For each candidate "up" direction the footprint's minimum-area
//! rectangle comes from rotating calipers over the projected 2D hull; the smallest box is then
//! refined by small rotations about its own axes while the volume drops. Axes are ordered by
//! decreasing extent and form a right-handed frame: axis 0 and 1 point so that their largest
//! component is positive, axis 2 = axis 0 × axis 1. Middle plane i passes through the centre
//! with normal `axes[i]` (`docs/conventions.md`).

use super::mesh::bounds_of;
use super::polygon::{convex_hull_2d, plane_basis};
use nalgebra::{Matrix3, Point2, Point3, Rotation3, Unit, Vector3};
use std::borrow::Cow;

/// An oriented bounding box.
#[derive(Debug, Clone, PartialEq)]
pub struct Obb {
    /// Centre.
    pub center: Point3<f64>,
    /// Unit axes, longest first, right-handed.
    pub axes: [Vector3<f64>; 3],
    /// Half extents along `axes`.
    pub half_extents: [f64; 3],
}

/// A plane through `point` with unit `normal`.
#[derive(Debug, Clone, PartialEq)]
pub struct Plane {
    /// A point on the plane.
    pub point: Point3<f64>,
    /// Unit normal.
    pub normal: Vector3<f64>,
}

impl Obb {
    /// Volume of the box.
    pub fn volume(&self) -> f64 {
        8.0 * self.half_extents.iter().product::<f64>()
    }
    /// The three middle planes.
    pub fn middle_planes(&self) -> [Plane; 3] {
        self.axes.map(|a| Plane { point: self.center, normal: a })
    }
}

fn extents(points: &[Point3<f64>], r: &Matrix3<f64>) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for i in 0..3 {
            let d = r.column(i).dot(&p.coords);
            lo[i] = lo[i].min(d);
            hi[i] = hi[i].max(d);
        }
    }
    (lo, hi)
}

fn volume(points: &[Point3<f64>], r: &Matrix3<f64>) -> f64 {
    let (lo, hi) = extents(points, r);
    (0..3).map(|i| hi[i] - lo[i]).product()
}

/// The best box with one axis along `n`: minimum-area rectangle of the footprint.
fn box_for_normal(points: &[Point3<f64>], n: &Vector3<f64>) -> Matrix3<f64> {
    let (u, v) = plane_basis(n);
    let p2: Vec<Point2<f64>> =
        points.iter().map(|p| Point2::new(p.coords.dot(&u), p.coords.dot(&v))).collect();
    let hull: Vec<Point2<f64>> = convex_hull_2d(&p2).into_iter().map(|i| p2[i]).collect();
    let mut best = (f64::INFINITY, u);
    // Rotating calipers: for each edge the extreme vertices along it, against it and away
    // from it, each found by walking on from the previous edge's (O(h) in all).
    let m = hull.len();
    let walk = |start: usize, dir: &nalgebra::Vector2<f64>| {
        let mut j = start;
        for _ in 0..m {
            let next = (j + 1) % m;
            if hull[next].coords.dot(dir) > hull[j].coords.dot(dir) {
                j = next;
            } else {
                break;
            }
        }
        j
    };
    let (mut far_e, mut far_f, mut near_e) = (0usize, 0usize, 0usize);
    let mut first = true;
    for i in 0..m {
        let e = hull[(i + 1) % m] - hull[i];
        if e.norm() == 0.0 {
            continue;
        }
        let e = e.normalize();
        let f = nalgebra::Vector2::new(-e.y, e.x);
        if first {
            // The starting extremes by a full scan.
            let arg = |d: &nalgebra::Vector2<f64>| {
                (0..m).max_by(|&a, &b| hull[a].coords.dot(d).total_cmp(&hull[b].coords.dot(d))).unwrap_or(0)
            };
            (far_e, far_f, near_e) = (arg(&e), arg(&f), arg(&-e));
            first = false;
        }
        far_e = walk(far_e, &e);
        far_f = walk(far_f, &f);
        near_e = walk(near_e, &-e);
        let (a0, a1) = (hull[near_e].coords.dot(&e), hull[far_e].coords.dot(&e));
        let b0 = hull[i].coords.dot(&f).min(hull[(i + 1) % m].coords.dot(&f));
        let b1 = hull[far_f].coords.dot(&f);
        let area = (a1 - a0) * (b1 - b0);
        if area < best.0 {
            best = (area, u * e.x + v * e.y);
        }
    }
    let x = best.1.normalize();
    Matrix3::from_columns(&[x, n.cross(&x), *n])
}

/// Above this many points the box's orientation is searched on a coreset of them (one point
/// per cell of a grid over the bounding box, the grid as fine as keeps at most this many);
/// the box's extents are then taken over all the points, so it still encloses every one.
pub const SEARCH_POINTS: usize = 20_000;

/// One point per occupied grid cell, the grid halved until at most [`SEARCH_POINTS`] remain.
fn coreset(points: &[Point3<f64>]) -> Cow<'_, [Point3<f64>]> {
    let Some((lo, hi)) = bounds_of(points).filter(|_| points.len() > SEARCH_POINTS) else {
        return Cow::Borrowed(points);
    };
    let diag = (hi - lo).norm().max(f64::MIN_POSITIVE);
    let mut cells = 512.0;
    loop {
        let size = diag / cells;
        let mut seen: rustc_hash::FxHashSet<[i64; 3]> = rustc_hash::FxHashSet::default();
        let kept: Vec<Point3<f64>> = points
            .iter()
            .filter(|p| seen.insert([0, 1, 2].map(|i| ((p[i] - lo[i]) / size) as i64)))
            .copied()
            .collect();
        if kept.len() <= SEARCH_POINTS || cells <= 8.0 {
            return Cow::Owned(kept);
        }
        cells *= 0.5;
    }
}

/// The oriented bounding box of `points` (hull vertices suffice), trying `candidates` as axes.
pub fn oriented_bounding_box(points: &[Point3<f64>], candidates: &[Vector3<f64>]) -> Obb {
    let all = points;
    let search = coreset(points);
    let points = &search[..];
    let n = points.len().max(1) as f64;
    let mean = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = p.coords - mean;
        cov += d * d.transpose();
    }
    let eig = nalgebra::SymmetricEigen::new(cov);
    let mut dirs: Vec<Vector3<f64>> = (0..3).map(|i| eig.eigenvectors.column(i).into_owned()).collect();
    dirs.extend(candidates.iter().copied());
    let mut best = (f64::INFINITY, Matrix3::identity());
    for d in dirs.iter().filter(|d| d.norm() > 0.5) {
        let r = box_for_normal(points, &d.normalize());
        let vol = volume(points, &r);
        if vol < best.0 {
            best = (vol, r);
        }
    }
    let (mut vol, mut r) = best;
    let mut step = 2f64.to_radians();
    while step > 1e-4f64.to_radians() {
        let mut improved = false;
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                let a = Unit::new_normalize(r.column(axis).into_owned());
                let cand = Rotation3::from_axis_angle(&a, sign * step).matrix() * r;
                let v = volume(points, &cand);
                if v < vol * (1.0 - 1e-12) {
                    (vol, r) = (v, cand);
                    improved = true;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    let (lo, hi) = extents(all, &r);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| (hi[b] - lo[b]).total_cmp(&(hi[a] - lo[a])).then(a.cmp(&b)));
    let center =
        Point3::from((0..3).fold(Vector3::zeros(), |c, i| c + r.column(i) * (0.5 * (lo[i] + hi[i]))));
    let mut axes = order.map(|i| r.column(i).normalize());
    for a in axes.iter_mut().take(2) {
        let (k, _) = a.iamax_full();
        if a[k] < 0.0 {
            *a = -*a;
        }
    }
    axes[2] = axes[0].cross(&axes[1]).normalize();
    let half_extents = order.map(|i| 0.5 * (hi[i] - lo[i]));
    Obb { center, axes, half_extents }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn rotated_box_is_recovered() {
        let rot = Rotation3::from_euler_angles(0.3, -0.7, 1.1);
        let h = Vector3::new(0.1, 0.05, 0.02);
        let mut pts = Vec::new();
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    pts.push(Point3::from(
                        rot * Vector3::new(sx * h.x, sy * h.y, sz * h.z) + Vector3::new(1.0, 2.0, 3.0),
                    ));
                }
            }
        }
        let obb = oriented_bounding_box(&pts, &[]);
        assert!((obb.half_extents[0] - 0.1).abs() < 1e-9, "{:?}", obb.half_extents);
        assert!((obb.half_extents[1] - 0.05).abs() < 1e-9);
        assert!((obb.half_extents[2] - 0.02).abs() < 1e-9);
        assert!((obb.center - Point3::new(1.0, 2.0, 3.0)).norm() < 1e-9);
        assert!(obb.axes[0].dot(&(rot * Vector3::x())).abs() > 1.0 - 1e-9);
        assert!((obb.axes[0].cross(&obb.axes[1]) - obb.axes[2]).norm() < 1e-12);
    }

    /// Rotating calipers find the same minimum-area footprint rectangle as trying every hull
    /// edge against every vertex (the O(h²) loop they replaced), on round and elongated
    /// footprints with thousands of hull vertices.
    #[test]
    fn calipers_match_brute_force_rectangles() {
        let brute = |pts: &[Point3<f64>], n: &Vector3<f64>| -> f64 {
            let (u, v) = plane_basis(n);
            let p2: Vec<Point2<f64>> =
                pts.iter().map(|p| Point2::new(p.coords.dot(&u), p.coords.dot(&v))).collect();
            let hull: Vec<Point2<f64>> = convex_hull_2d(&p2).into_iter().map(|i| p2[i]).collect();
            let mut best = f64::INFINITY;
            for i in 0..hull.len() {
                let e = (hull[(i + 1) % hull.len()] - hull[i]).normalize();
                let f = nalgebra::Vector2::new(-e.y, e.x);
                let xs = hull.iter().map(|q| q.coords.dot(&e));
                let ys = hull.iter().map(|q| q.coords.dot(&f));
                let (a0, a1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(x), h.max(x)));
                let (b0, b1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), y| (l.min(y), h.max(y)));
                best = best.min((a1 - a0) * (b1 - b0));
            }
            best
        };
        let mut seed = 7u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for (count, stretch) in [(12, 1.0), (500, 3.0), (3000, 1.0), (3000, 7.0)] {
            let pts: Vec<Point3<f64>> = (0..count)
                .map(|_| {
                    let (a, r) = (std::f64::consts::TAU * rnd(), 0.9 + 0.1 * rnd());
                    Point3::new(stretch * r * a.cos(), r * a.sin(), rnd())
                })
                .collect();
            let n = Vector3::z();
            let r = box_for_normal(&pts, &n);
            let (lo, hi) = extents(&pts, &r);
            let area = (hi[0] - lo[0]) * (hi[1] - lo[1]);
            let want = brute(&pts, &n);
            assert!((area - want).abs() <= 1e-9 * want, "{count} points: {area} vs {want}");
        }
    }

    /// A 200,000-point ellipsoid (semi-axes 5, 3 and 2 cm, rotated): its box is searched on a
    /// coreset, yet it encloses every point and is the analytic 10 × 6 × 4 cm box within 1 %.
    #[test]
    fn coreset_box_of_a_dense_ellipsoid() {
        let rot = Rotation3::from_euler_angles(0.4, 0.2, -0.9);
        let (mut seed, n) = (5u64, 200_000);
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let pts: Vec<Point3<f64>> = (0..n)
            .map(|_| {
                let (z, a) = (2.0 * rnd() - 1.0, std::f64::consts::TAU * rnd());
                let r = (1.0 - z * z).sqrt();
                Point3::from(rot * Vector3::new(0.05 * r * a.cos(), 0.03 * r * a.sin(), 0.02 * z))
            })
            .collect();
        assert!(coreset(&pts).len() <= SEARCH_POINTS);
        let obb = oriented_bounding_box(&pts, &[]);
        let want = [0.05, 0.03, 0.02];
        for (got, want) in obb.half_extents.iter().zip(want) {
            assert!((got / want - 1.0).abs() < 0.01, "{:?}", obb.half_extents);
        }
        for p in &pts {
            let d = p - obb.center;
            for i in 0..3 {
                assert!(
                    d.dot(&obb.axes[i]).abs() <= obb.half_extents[i] * (1.0 + 1e-12),
                    "a point is outside"
                );
            }
        }
    }
}
