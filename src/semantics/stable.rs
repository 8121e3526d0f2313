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
use nalgebra::{Matrix3, Point2, Point3, Vector3};
use serde::Serialize;

/// A facet plane or a rolling family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PlaneKind {
    /// One planar facet.
    Facet,
    /// A family of facets on a curved surface.
    Rolling,
}

/// A stable plane (or rolling family) of an object.
#[derive(Debug, Clone, PartialEq)]
pub struct StablePlane {
    /// Facet or rolling family.
    pub kind: PlaneKind,
    /// Unit outward normal (object → table); for a family, its most probable member's.
    pub normal: Vector3<f64>,
    /// The centre of mass projected onto the plane.
    pub point: Point3<f64>,
    /// Quasi-static resting probability (for a family, the members' total).
    pub probability: f64,
    /// Distance from `point` to the facet's border (inside: positive).
    pub margin: f64,
    /// Rolling axis of a family whose normals lie on a circle.
    pub axis: Option<Vector3<f64>>,
    /// Member facets (1 for a facet).
    pub members: usize,
    /// The first hull triangle of the (representative) facet, the sort's tie-breaker.
    pub first_triangle: u32,
}

/// Thresholds of the stable-plane model.
#[derive(Debug, Clone, Copy)]
pub struct StableOptions {
    /// Hull triangles within this angle of a facet's seed merge into it (rad).
    pub merge_angle: f64,
    /// Neighbouring stable facets within this angle form a family (rad).
    pub family_angle: f64,
    /// A family whose normals' RMS distance from a plane is below this is a circle (rolling
    /// about the plane's normal).
    pub circle_tolerance: f64,
}

impl Default for StableOptions {
    fn default() -> Self {
        StableOptions {
            merge_angle: 2f64.to_radians(),
            family_angle: 10f64.to_radians(),
            circle_tolerance: 0.05,
        }
    }
}

/// Solid angle of triangle (a, b, c) seen from the origin (Van Oosterom & Strackee 1983).
pub fn solid_angle(a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>) -> f64 {
    let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
    let num = a.dot(&b.cross(&c));
    let den = la * lb * lc + a.dot(&b) * lc + a.dot(&c) * lb + b.dot(&c) * la;
    2.0 * num.atan2(den)
}

struct FacetGeom {
    normal: Vector3<f64>,
    point: Point3<f64>,
    margin: f64,
    next: Option<usize>,
    solid: f64,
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
    let nv = hull.vertices.len();
    let mut vadj: Vec<Vec<u32>> = vec![Vec::new(); nv];
    for t in &hull.triangles {
        for k in 0..3 {
            vadj[t[k] as usize].push(t[(k + 1) % 3]);
        }
    }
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
            let better = vadj[best as usize].iter().copied().find(|&w| h_of(w) > h_of(best) + 1e-15 * scale);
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
    families(hull, fs, &geom, &sink, &prob, &stable, opts)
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

fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

#[allow(clippy::too_many_arguments)]
fn families(
    hull: &ConvexHull,
    fs: &Facets,
    geom: &[FacetGeom],
    sink: &[usize],
    prob: &[f64],
    stable: &[usize],
    opts: &StableOptions,
) -> Vec<StablePlane> {
    let n = geom.len();
    let mut parent: Vec<usize> = (0..n).collect();
    let cos_family = opts.family_angle.cos();
    for (t, nb) in hull.neighbors.iter().enumerate() {
        let s1 = sink[fs.facet_of[t] as usize];
        for &o in nb {
            let s2 = sink[fs.facet_of[o as usize] as usize];
            if s1 != s2 && geom[s1].normal.dot(&geom[s2].normal) > cos_family {
                let (a, b) = (find(&mut parent, s1), find(&mut parent, s2));
                if a != b {
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
    }
    let mut groups: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for &s in stable {
        groups.entry(find(&mut parent, s)).or_default().push(s);
    }
    // Each group becomes one plane, a rolling family, or stays separate facets.
    let mut fams: Vec<Family> = Vec::new();
    for members in groups.values() {
        match classify(members, geom, prob, opts) {
            Some(kind) => fams.push(Family { members: members.clone(), kind }),
            None => fams.extend(members.iter().map(|&m| Family { members: vec![m], kind: Grouping::Single })),
        }
    }
    let mut basins: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (f, &s) in sink.iter().enumerate() {
        basins[s].push(f);
    }
    extend_along_circles(&mut fams, geom, &basins, opts);
    let mut out: Vec<StablePlane> = fams
        .iter()
        .filter(|f| !f.members.is_empty())
        .map(|f| {
            let rep = *f
                .members
                .iter()
                .max_by(|&&a, &&b| {
                    prob[a]
                        .total_cmp(&prob[b])
                        .then(fs.facets[b].first_triangle.cmp(&fs.facets[a].first_triangle))
                })
                .unwrap_or(&f.members[0]);
            let total: f64 = f.members.iter().map(|&m| prob[m]).sum();
            let (kind, axis) = match f.kind {
                Grouping::Single | Grouping::Cluster => (PlaneKind::Facet, None),
                Grouping::Circle(a, _) => (PlaneKind::Rolling, Some(a)),
                Grouping::Spread => (PlaneKind::Rolling, None),
            };
            plane(kind, rep, total, axis, f.members.len(), geom, fs)
        })
        .collect();
    out.sort_by(|a, b| b.probability.total_cmp(&a.probability).then(a.first_triangle.cmp(&b.first_triangle)));
    out
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Grouping {
    /// One facet.
    Single,
    /// Near-identical poses (spread under half the family angle): one plane.
    Cluster,
    /// Normals on a circle `n·axis = k`: rolling about the axis.
    Circle(Vector3<f64>, f64),
    /// Normals spread in two directions (a sphere): rolling with no axis.
    Spread,
}

struct Family {
    members: Vec<usize>,
    kind: Grouping,
}

/// Angle of `n` about `axis`, in a basis of the plane normal to it.
fn angle_about(n: &Vector3<f64>, axis: &Vector3<f64>) -> f64 {
    let (u, v) = plane_basis(axis);
    n.dot(&v).atan2(n.dot(&u))
}

/// Grows each rolling family along its circle: a plane joins when its normal lies on the
/// family's circle and some facet of its basin (the facets that topple onto it) lies within
/// the family angle, about the axis, of a basin facet of a member. Scanned cylinders break
/// into arcs where rim facets interrupt the neighbourhood; this rejoins them, while a
/// 12-sided prism's sides (single facets 30° apart) stay apart.
fn extend_along_circles(
    fams: &mut [Family],
    geom: &[FacetGeom],
    basins: &[Vec<usize>],
    opts: &StableOptions,
) {
    let two_pi = 2.0 * std::f64::consts::PI;
    let circle_angles = |members: &[usize], axis: &Vector3<f64>, k: f64| -> Vec<f64> {
        members
            .iter()
            .flat_map(|&m| basins[m].iter())
            .filter(|&&f| (geom[f].normal.dot(axis) - k).abs() < 2.0 * opts.circle_tolerance)
            .map(|&f| angle_about(&geom[f].normal, axis))
            .collect()
    };
    let mut changed = true;
    while changed {
        changed = false;
        for i in 0..fams.len() {
            let Grouping::Circle(axis, k) = fams[i].kind else { continue };
            let mut angles = circle_angles(&fams[i].members, &axis, k);
            for j in 0..fams.len() {
                if i == j || fams[j].members.is_empty() {
                    continue;
                }
                let on_circle = fams[j]
                    .members
                    .iter()
                    .all(|&m| (geom[m].normal.dot(&axis) - k).abs() < 2.0 * opts.circle_tolerance);
                if !on_circle {
                    continue;
                }
                let theirs = circle_angles(&fams[j].members, &axis, k);
                let near = theirs.iter().any(|&a| {
                    angles.iter().any(|&b| {
                        let d = (a - b).rem_euclid(two_pi);
                        d.min(two_pi - d) < opts.family_angle
                    })
                });
                if near {
                    let moved = std::mem::take(&mut fams[j].members);
                    angles.extend(theirs);
                    fams[i].members.extend(moved);
                    changed = true;
                }
            }
        }
    }
}

fn plane(
    kind: PlaneKind,
    f: usize,
    probability: f64,
    axis: Option<Vector3<f64>>,
    members: usize,
    geom: &[FacetGeom],
    fs: &Facets,
) -> StablePlane {
    StablePlane {
        kind,
        normal: geom[f].normal,
        point: geom[f].point,
        probability,
        margin: geom[f].margin,
        axis,
        members,
        first_triangle: fs.facets[f].first_triangle,
    }
}

/// What a group of neighbouring stable facets is; `None`: separate facets.
fn classify(members: &[usize], geom: &[FacetGeom], prob: &[f64], opts: &StableOptions) -> Option<Grouping> {
    if members.len() < 2 {
        return None;
    }
    let wsum: f64 = members.iter().map(|&m| prob[m]).sum::<f64>().max(1e-300);
    let mean: Vector3<f64> = members.iter().map(|&m| geom[m].normal * prob[m]).sum::<Vector3<f64>>() / wsum;
    let dir = mean.normalize();
    let cos_half = (opts.family_angle / 2.0).cos();
    if members.iter().all(|&m| geom[m].normal.dot(&dir) > cos_half) {
        return Some(Grouping::Cluster);
    }
    if members.len() < 3 {
        return None;
    }
    let mut cov = Matrix3::zeros();
    for &m in members {
        let d = geom[m].normal - mean;
        cov += d * d.transpose() * (prob[m] / wsum);
    }
    let eig = nalgebra::SymmetricEigen::new(cov);
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let l0 = eig.eigenvalues[idx[0]].max(0.0);
    if l0.sqrt() < opts.circle_tolerance {
        let mut a: Vector3<f64> = eig.eigenvectors.column(idx[0]).into_owned();
        let (k, _) = a.iamax_full();
        if a[k] < 0.0 {
            a = -a;
        }
        let a = a.normalize();
        return Some(Grouping::Circle(a, mean.dot(&a)));
    }
    Some(Grouping::Spread)
}
