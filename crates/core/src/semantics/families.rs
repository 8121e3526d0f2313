//! Families of stable facets: near-identical poses, rolling families on circles (cylinders,
//! cones), and families in all directions (spheres).
//!
//! In: the stable facets, their toppling basins and probabilities from [`super::stable`].
//! Out: the final [`StablePlane`] list, sorted by probability (ties: first hull triangle).
//! Rules and thresholds: `docs/conventions.md`.

use super::hull::{ConvexHull, Facets};
use super::polygon::plane_basis;
use super::stable_plane::{FacetGeom, PlaneKind, StableOptions, StablePlane};
use nalgebra::{Matrix3, Vector3};

fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

pub(crate) fn families(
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
