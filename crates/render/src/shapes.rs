//! Tessellated shapes for the draw list: box, sphere, cylinder, cone, capsule, a two-sided quad,
//! and outline polylines.
//!
//! In: dimensions in metres (axes along local z, centred at the origin, a cone's apex at +z, as
//! the primitive conventions say). Out: [`MeshData`] with outward normals and counter-clockwise
//! front faces, and line loops. Round shapes are surfaces of revolution from one profile.

use super::scene::MeshData;
use std::f32::consts::{FRAC_PI_2, PI, TAU};

/// One profile point of a surface of revolution: radius, height, and the normal's (radial, z).
type ProfilePoint = (f32, f32, f32, f32);

/// A surface of revolution about z from profile segments, each `[from, to]` with its own
/// normals (so a sharp rim is two segments that do not share normals). Profiles run from the
/// bottom to the top so that the faces come out counter-clockwise seen from outside.
fn lathe(segments: &[[ProfilePoint; 2]], n: usize) -> MeshData {
    let mut m = MeshData::default();
    for seg in segments {
        let base = m.positions.len() as u32;
        for &(r, z, nr, nz) in seg {
            for j in 0..=n {
                let a = TAU * j as f32 / n as f32;
                let (s, c) = a.sin_cos();
                m.positions.push([r * c, r * s, z]);
                let len = (nr * nr + nz * nz).sqrt().max(1e-12);
                m.normals.push([nr * c / len, nr * s / len, nz / len]);
                m.uvs.push([j as f32 / n as f32, 0.0]);
            }
        }
        let row = (n + 1) as u32;
        for j in 0..n as u32 {
            let (a, b, c, d) = (base + j, base + j + 1, base + row + j + 1, base + row + j);
            m.indices.extend([a, b, c, a, c, d]);
        }
    }
    m
}

/// A box with half extents, flat faces.
pub fn cuboid(h: [f32; 3]) -> MeshData {
    let mut m = MeshData::default();
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let base = m.positions.len() as u32;
            let mut normal = [0.0; 3];
            normal[axis] = sign;
            for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let mut p = [0.0; 3];
                p[axis] = sign * h[axis];
                // u × v = +axis, so flip one tangent on the negative face to keep it outward.
                p[u] = su * h[u] * sign;
                p[v] = sv * h[v];
                m.positions.push(p);
                m.normals.push(normal);
                m.uvs.push([(su + 1.0) * 0.5, (sv + 1.0) * 0.5]);
            }
            m.indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    m
}

/// A sphere of radius `r`.
pub fn sphere(r: f32, n: usize) -> MeshData {
    let rings = (n / 2).max(2);
    let pts: Vec<ProfilePoint> = (0..=rings)
        .map(|i| {
            let phi = -FRAC_PI_2 + PI * i as f32 / rings as f32;
            (r * phi.cos(), r * phi.sin(), phi.cos(), phi.sin())
        })
        .collect();
    lathe(&pts.windows(2).map(|w| [w[0], w[1]]).collect::<Vec<_>>(), n)
}

/// A cylinder along z: radius, half height.
pub fn cylinder(r: f32, hh: f32, n: usize) -> MeshData {
    lathe(
        &[
            [(0.0, -hh, 0.0, -1.0), (r, -hh, 0.0, -1.0)],
            [(r, -hh, 1.0, 0.0), (r, hh, 1.0, 0.0)],
            [(r, hh, 0.0, 1.0), (0.0, hh, 0.0, 1.0)],
        ],
        n,
    )
}

/// A cone along z: base radius at −hh, apex at +hh.
pub fn cone(r: f32, hh: f32, n: usize) -> MeshData {
    let (nr, nz) = (2.0 * hh, r);
    lathe(&[[(0.0, -hh, 0.0, -1.0), (r, -hh, 0.0, -1.0)], [(r, -hh, nr, nz), (0.0, hh, nr, nz)]], n)
}

/// A capsule along z: radius and half the inner segment's length.
pub fn capsule(r: f32, hh: f32, n: usize) -> MeshData {
    let rings = (n / 4).max(2);
    let cap = |bottom: bool| -> Vec<ProfilePoint> {
        (0..=rings)
            .map(|i| {
                let t = i as f32 / rings as f32 * FRAC_PI_2;
                let phi = if bottom { -FRAC_PI_2 + t } else { t };
                let z0 = if bottom { -hh } else { hh };
                (r * phi.cos(), z0 + r * phi.sin(), phi.cos(), phi.sin())
            })
            .collect()
    };
    let mut segs: Vec<[ProfilePoint; 2]> = cap(true).windows(2).map(|w| [w[0], w[1]]).collect();
    segs.push([(r, -hh, 1.0, 0.0), (r, hh, 1.0, 0.0)]);
    segs.extend(cap(false).windows(2).map(|w| [w[0], w[1]]));
    lathe(&segs, n)
}

/// A square in the xy plane with half sizes, visible from both sides (two faces).
pub fn quad(hx: f32, hy: f32) -> MeshData {
    let c = [[-hx, -hy, 0.0], [hx, -hy, 0.0], [hx, hy, 0.0], [-hx, hy, 0.0]];
    let uv = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let mut m = MeshData::default();
    for (sign, idx) in [(1.0f32, [0u32, 1, 2, 0, 2, 3]), (-1.0, [4, 6, 5, 4, 7, 6])] {
        for k in 0..4 {
            m.positions.push(c[k]);
            m.normals.push([0.0, 0.0, sign]);
            m.uvs.push(uv[k]);
        }
        m.indices.extend(idx);
    }
    m
}

/// A circle of radius `r` in the plane z = `z`, as `n` points.
pub fn circle(r: f32, z: f32, n: usize) -> Vec<[f32; 3]> {
    (0..n)
        .map(|j| {
            let a = TAU * j as f32 / n as f32;
            [r * a.cos(), r * a.sin(), z]
        })
        .collect()
}

/// The 12 edges of a box with half extents, as point pairs.
pub fn box_edges(h: [f32; 3]) -> Vec<[[f32; 3]; 2]> {
    let corner = |k: usize| {
        [
            if k & 1 == 0 { -h[0] } else { h[0] },
            if k & 2 == 0 { -h[1] } else { h[1] },
            if k & 4 == 0 { -h[2] } else { h[2] },
        ]
    };
    let mut out = Vec::with_capacity(12);
    for a in 0..8 {
        for bit in [1, 2, 4] {
            if a & bit == 0 {
                out.push([corner(a), corner(a | bit)]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// Signed volume from the divergence theorem: positive iff every face winds outward, and
    /// equal to the analytic volume up to the tessellation error.
    fn volume(m: &MeshData) -> f32 {
        m.indices
            .chunks(3)
            .map(|t| {
                let p = |i: u32| Vector3::from(m.positions[i as usize]);
                p(t[0]).dot(&p(t[1]).cross(&p(t[2]))) / 6.0
            })
            .sum()
    }

    #[test]
    fn closed_shapes_wind_outward_with_their_analytic_volume() {
        let (r, hh) = (0.02f32, 0.03f32);
        let cases = [
            ("box", cuboid([0.01, 0.02, 0.03]), 8.0 * 0.01 * 0.02 * 0.03),
            ("sphere", sphere(r, 64), 4.0 / 3.0 * PI * r.powi(3)),
            ("cylinder", cylinder(r, hh, 64), PI * r * r * 2.0 * hh),
            ("cone", cone(r, hh, 64), PI * r * r * 2.0 * hh / 3.0),
            ("capsule", capsule(r, hh, 64), PI * r * r * 2.0 * hh + 4.0 / 3.0 * PI * r.powi(3)),
        ];
        for (name, m, v) in cases {
            m.validate().unwrap();
            let got = volume(&m);
            assert!((got - v).abs() < 0.01 * v, "{name}: {got} vs {v}");
            // Normals point away from the axis side they sit on (outward).
            for (p, n) in m.positions.iter().zip(&m.normals) {
                assert!(Vector3::from(*n).dot(&Vector3::from(*p)) >= -1e-6, "{name}");
            }
        }
        assert_eq!(box_edges([1.0, 1.0, 1.0]).len(), 12);
    }
}
