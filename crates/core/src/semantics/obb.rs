//! A tight oriented bounding box and the three middle planes.
//!
//! In: hull vertices and candidate directions (principal axes, the largest hull facets'
//! normals). Out: an [`Obb`]. For each candidate "up" direction the footprint's minimum-area
//! rectangle comes from rotating calipers over the projected 2D hull; the smallest box is then
//! refined by small rotations about its own axes while the volume drops. Axes are ordered by
//! decreasing extent and form a right-handed frame: axis 0 and 1 point so that their largest
//! component is positive, axis 2 = axis 0 × axis 1. Middle plane i passes through the centre
//! with normal `axes[i]` (`docs/conventions.md`).

use super::polygon::{convex_hull_2d, plane_basis};
use nalgebra::{Matrix3, Point2, Point3, Rotation3, Unit, Vector3};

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
    for i in 0..hull.len() {
        let e = hull[(i + 1) % hull.len()] - hull[i];
        if e.norm() == 0.0 {
            continue;
        }
        let e = e.normalize();
        let f = nalgebra::Vector2::new(-e.y, e.x);
        let (mut a0, mut a1, mut b0, mut b1) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for q in &hull {
            let (x, y) = (q.coords.dot(&e), q.coords.dot(&f));
            a0 = a0.min(x);
            a1 = a1.max(x);
            b0 = b0.min(y);
            b1 = b1.max(y);
        }
        let area = (a1 - a0) * (b1 - b0);
        if area < best.0 {
            best = (area, u * e.x + v * e.y);
        }
    }
    let x = best.1.normalize();
    Matrix3::from_columns(&[x, n.cross(&x), *n])
}

/// The oriented bounding box of `points` (hull vertices suffice), trying `candidates` as axes.
pub fn oriented_bounding_box(points: &[Point3<f64>], candidates: &[Vector3<f64>]) -> Obb {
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
    let (lo, hi) = extents(points, &r);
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
}
