//! Stable planes: the supporting planes of the convex hull an object can rest on, with their
//! quasi-static resting probabilities.
//!
//! In: a [`ConvexHull`] and the centre of mass. Out: [`StablePlane`]s sorted by probability.
//! Model (`docs/conventions.md`): a drop in direction d first rests on the hull facet the ray
//! from the centre of mass along d hits, so each facet starts with the solid angle it subtends
//! from the centre of mass (exact, per triangle). A facet on which the centre of mass does not
//! project inside topples across the border edge nearest to that projection (the steepest
//! descent of the centre's height), onto the facet beyond; its solid angle flows on until a
//! stable facet is reached. Stable facets whose normals lie within the family angle (10°) of a
//! neighbouring stable facet's form a family: one whose normals lie on a circle is a rolling
//! family (a cylinder's or cone's side) with the circle's axis; one spread in all directions
//! (a sphere) is a rolling family with no axis.

use super::hull::{ConvexHull, Facets};
use super::polygon::{convex_hull_2d, plane_basis, signed_border_distance};
use super::stable_plane::FacetGeom;
pub use super::stable_plane::{PlaneKind, StableOptions, StablePlane};
use nalgebra::{Point2, Point3, Vector3};

/// Solid angle of triangle (a, b, c) seen from the origin (Van Oosterom & Strackee 1983).
pub fn solid_angle(a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>) -> f64 {
    let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
    let num = a.dot(&b.cross(&c));
    let den = la * lb * lc + a.dot(&b) * lc + a.dot(&c) * lb + b.dot(&c) * la;
    2.0 * num.atan2(den)
}

/// Stable planes of an object whose hull is `hull` and centre of mass `com`.
pub fn stable_planes(hull: &ConvexHull, com: Point3<f64>, opts: &StableOptions) -> Vec<StablePlane> {
    stable_planes_of(hull, &hull.facets(opts.merge_angle), com, opts)
}

/// [`stable_planes`] for facets already merged with `opts.merge_angle`.
pub fn stable_planes_of(
    hull: &ConvexHull,
    fs: &Facets,
    com: Point3<f64>,
    opts: &StableOptions,
) -> Vec<StablePlane> {
    // Vertex adjacency over hull edges, in compressed rows: `vadj[start[v]..start[v + 1]]`.
    let nv = hull.vertices.len();
    let mut start = vec![0u32; nv + 1];
    for &v in hull.triangles.iter().flatten() {
        start[v as usize + 1] += 1;
    }
    for v in 0..nv {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut vadj = vec![0u32; start[nv] as usize];
    for t in &hull.triangles {
        for k in 0..3 {
            let slot = &mut fill[t[k] as usize];
            vadj[*slot as usize] = t[(k + 1) % 3];
            *slot += 1;
        }
    }
    let neighbours = |v: u32| &vadj[start[v as usize] as usize..start[v as usize + 1] as usize];
    let scale = hull.vertices.iter().map(|v| (v - com).norm()).fold(0.0, f64::max);
    let tol = 1e-9 * scale;
    let mut geom: Vec<FacetGeom> = Vec::with_capacity(fs.facets.len());
    let mut verts: Vec<u32> = Vec::new();
    for (fi, f) in fs.facets.iter().enumerate() {
        let n = f.normal;
        verts.clear();
        verts.extend(f.triangles.iter().flat_map(|&t| hull.triangles[t as usize]));
        verts.sort_unstable();
        verts.dedup();
        // Support point: best facet vertex, then hill-climb over hull edges.
        let h_of = |v: u32| (hull.vertices[v as usize] - com).dot(&n);
        let mut best = verts[0];
        for &v in &verts {
            if h_of(v) > h_of(best) {
                best = v;
            }
        }
        loop {
            let better = neighbours(best).iter().copied().find(|&w| h_of(w) > h_of(best) + 1e-15 * scale);
            match better {
                Some(w) => best = w,
                None => break,
            }
        }
        let point = com + n * h_of(best);
        let (u, w) = plane_basis(&n);
        let to2 = |p: &Point3<f64>| Point2::new((p - point).dot(&u), (p - point).dot(&w));
        let pts: Vec<Point2<f64>> = verts.iter().map(|&v| to2(&hull.vertices[v as usize])).collect();
        let poly: Vec<Point2<f64>> = convex_hull_2d(&pts).into_iter().map(|i| pts[i]).collect();
        let (margin, _) = signed_border_distance(&poly, Point2::origin());
        let mut next = None;
        if margin <= tol {
            // Topple across the border hull edge nearest to the projected centre of mass.
            let mut best_edge = (f64::INFINITY, f64::NEG_INFINITY, usize::MAX);
            for &t in &f.triangles {
                let tri = hull.triangles[t as usize];
                for k in 0..3 {
                    let g = fs.facet_of[hull.neighbors[t as usize][k] as usize] as usize;
                    if g == fi {
                        continue;
                    }
                    let (a, b) = (
                        to2(&hull.vertices[tri[k] as usize]),
                        to2(&hull.vertices[tri[(k + 1) % 3] as usize]),
                    );
                    let (d, _) = signed_border_distance(&[a, b], Point2::origin());
                    let ab = b - a;
                    let beyond = -(ab.x * (-a.y) - ab.y * (-a.x)) / ab.norm().max(1e-300);
                    let d = d.abs();
                    if d < best_edge.0 - tol || ((d - best_edge.0).abs() <= tol && beyond > best_edge.1) {
                        best_edge = (d, beyond, g);
                    }
                }
            }
            if best_edge.2 != usize::MAX {
                next = Some(best_edge.2);
            }
        }
        let solid = f
            .triangles
            .iter()
            .map(|&t| {
                let [a, b, c] = hull.corners(t as usize).map(|p| p - com);
                solid_angle(a, b, c)
            })
            .sum();
        geom.push(FacetGeom { normal: n, point, margin, next, solid });
    }
    let sink = resolve_sinks(&mut geom);
    let total: f64 = geom.iter().map(|g| g.solid).sum();
    let mut prob = vec![0.0; geom.len()];
    for (f, g) in geom.iter().enumerate() {
        prob[sink[f]] += g.solid / total;
    }
    let stable: Vec<usize> = (0..geom.len()).filter(|&f| sink[f] == f).collect();
    super::families::families(hull, fs, &geom, &sink, &prob, &stable, opts)
}

/// Follows toppling links to their stable facet. A cycle (possible only through rounding)
/// ends at its member with the largest margin, which is then treated as stable.
fn resolve_sinks(geom: &mut [FacetGeom]) -> Vec<usize> {
    let n = geom.len();
    let mut sink = vec![usize::MAX; n];
    let mut on_path = vec![false; n];
    let mut path: Vec<usize> = Vec::new();
    for start in 0..n {
        path.clear();
        let mut f = start;
        let end = loop {
            if sink[f] != usize::MAX {
                break sink[f];
            }
            if on_path[f] {
                let pos = path.iter().position(|&x| x == f).unwrap_or(0);
                let mut s: usize = f;
                for &c in &path[pos..] {
                    if geom[c].margin > geom[s].margin {
                        s = c;
                    }
                }
                geom[s].next = None;
                sink[s] = s;
                break s;
            }
            match geom[f].next {
                None => {
                    sink[f] = f;
                    break f;
                }
                Some(g) => {
                    on_path[f] = true;
                    path.push(f);
                    f = g;
                }
            }
        };
        for &p in &path {
            sink[p] = end;
            on_path[p] = false;
        }
    }
    sink
}
