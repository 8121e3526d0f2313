//! Quickhull's first tetrahedron: four input points that span a solid, from the extremes along
//! the axes (the farthest pair, the point farthest from their line, the point farthest from
//! their plane), each "not on the line / plane" decided by exact orientation tests.
//!
//! In: the points. Out: four indices, or [`QuickhullError::Degenerate`] when all points lie on
//! one plane.

use super::{QuickhullError, c};
use nalgebra::Point3;
use robust::orient3d;

/// Four points that span a tetrahedron, found from the extremes along the axes.
pub(super) fn initial_simplex(p: &[Point3<f64>]) -> Result<[u32; 4], QuickhullError> {
    let mut ext = [0u32; 6];
    for (i, q) in p.iter().enumerate() {
        for a in 0..3 {
            if q[a] < p[ext[2 * a] as usize][a] {
                ext[2 * a] = i as u32;
            }
            if q[a] > p[ext[2 * a + 1] as usize][a] {
                ext[2 * a + 1] = i as u32;
            }
        }
    }
    let mut best = (0u32, 0u32, -1.0);
    for &a in &ext {
        for &b in &ext {
            let d = (p[a as usize] - p[b as usize]).norm_squared();
            if d > best.2 {
                best = (a, b, d);
            }
        }
    }
    let (i0, i1, d01) = best;
    if d01 <= 0.0 {
        return Err(QuickhullError::Degenerate);
    }
    let (a, b) = (p[i0 as usize], p[i1 as usize]);
    let dir = b - a;
    let mut i2 = None;
    let mut far = -1.0;
    for (i, q) in p.iter().enumerate() {
        let d = dir.cross(&(q - a)).norm_squared();
        if d > far && !collinear(&a, &b, q) {
            far = d;
            i2 = Some(i as u32);
        }
    }
    let i2 = i2.ok_or(QuickhullError::Degenerate)?;
    let cc = p[i2 as usize];
    let normal = dir.cross(&(cc - a));
    let mut i3 = None;
    let mut far = -1.0;
    for (i, q) in p.iter().enumerate() {
        let exact = orient3d(c(&a), c(&b), c(&cc), c(q));
        if exact != 0.0 {
            let d = normal.dot(&(q - a)).abs();
            if d > far {
                far = d;
                i3 = Some(i as u32);
            }
        }
    }
    let i3 = i3.ok_or(QuickhullError::Degenerate)?;
    Ok([i0, i1, i2, i3])
}

/// Exactly on one line: collinear in every axis-plane projection.
fn collinear(a: &Point3<f64>, b: &Point3<f64>, q: &Point3<f64>) -> bool {
    let proj = |p: &Point3<f64>, i: usize, j: usize| robust::Coord { x: p[i], y: p[j] };
    [(0, 1), (1, 2), (2, 0)]
        .iter()
        .all(|&(i, j)| robust::orient2d(proj(a, i, j), proj(b, i, j), proj(q, i, j)) == 0.0)
}
