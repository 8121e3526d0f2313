//! Exact point–triangle distances (Ericson, Real-Time Collision Detection, 5.1.5), in f64.
//!
//! In: a point and a triangle (or a mesh). Out: the closest point and its distance; for a mesh,
//! the smallest over its triangles (brute force: meant for tests and small meshes).

use super::Mesh;
use nalgebra::Point3;

/// The point of triangle (a, b, c) closest to p.
pub fn closest_point_on_triangle(
    p: &Point3<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
) -> Point3<f64> {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Distance from p to the nearest triangle of `mesh`, and that closest point.
pub fn point_mesh_distance(p: &Point3<f64>, mesh: &Mesh) -> (f64, Point3<f64>) {
    let mut best = (f64::INFINITY, *p);
    for t in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.triangle_points(t);
        let q = closest_point_on_triangle(p, &a, &b, &c);
        let d = (p - q).norm();
        if d < best.0 {
            best = (d, q);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn regions_of_a_triangle() {
        let (a, b, c) = (Point3::new(0., 0., 0.), Point3::new(1., 0., 0.), Point3::new(0., 1., 0.));
        let near = |p: Point3<f64>, q: Point3<f64>| assert!((p - q).norm() < 1e-15, "{p} vs {q}");
        near(closest_point_on_triangle(&Point3::new(0.2, 0.2, 1.0), &a, &b, &c), Point3::new(0.2, 0.2, 0.0));
        near(closest_point_on_triangle(&Point3::new(-1.0, -1.0, 0.0), &a, &b, &c), a);
        near(closest_point_on_triangle(&Point3::new(0.5, -1.0, 0.0), &a, &b, &c), Point3::new(0.5, 0.0, 0.0));
        near(closest_point_on_triangle(&Point3::new(1.0, 1.0, 0.0), &a, &b, &c), Point3::new(0.5, 0.5, 0.0));
    }
}
