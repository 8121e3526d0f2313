//! Split-and-merge superquadric decomposition (after Goldfeder et al. 2007).
//!
//! In: a point cloud (e.g. [`super::sample::mesh_points`] of an object) and
//! [`DecomposeOptions`]. Out: a [`Decomposition`]: the split tree (every node's fit and error)
//! and the final parts (leaves, some merged).
//!
//! Errors are two-way ([`Fit::two_way`]: the points' radial distance and the surface's distance
//! to the points, so a surface running where there are no points counts).
//! A node whose fit's two-way error exceeds `split_error` may be cut in two by a plane
//! across one of its principal axes. Per axis one position is the candidate
//! ([`cut`](super::cut): the smallest total principal-axes box volume of the two halves, which
//! separates a handle from a body, where a mid cut would halve both); of the three candidates
//! the one whose two fits have the smallest point-weighted error wins, if it beats the node's
//! own error by 5 %. Recursion stops at `max_depth` or when a half would have fewer than
//! `min_points`. Then neighbouring leaves (boxes within `touch`) that are not each other's only
//! sibling, and each fitted within `merge_error`, are merged greedily, best joint fit first,
//! while the joint fit's error stays under `merge_error`.

use super::cut::cuts;
use super::fit::{Fit, FitError, FitOptions, fit};
use super::shape::Superquadric;
use nalgebra::Point3;
use rayon::prelude::*;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::time::Instant;

/// Decomposition settings.
#[derive(Debug, Clone, PartialEq)]
pub struct DecomposeOptions {
    /// Points sampled on a mesh (area-weighted).
    pub points: usize,
    /// Depth of the split tree at most (0: one superquadric).
    pub max_depth: usize,
    /// Points in a part at least.
    pub min_points: usize,
    /// A node whose two-way error (m) is above this is split.
    pub split_error: f64,
    /// Two parts merge when their joint fit's two-way error (m) is at most this.
    pub merge_error: f64,
    /// Two parts are neighbours when their boxes are this close (m).
    pub touch: f64,
    /// The fitting settings.
    pub fit: FitOptions,
    /// Seed of the mesh sampling.
    pub seed: u64,
}

impl Default for DecomposeOptions {
    fn default() -> Self {
        DecomposeOptions {
            points: 3000,
            max_depth: 3,
            min_points: 60,
            split_error: 1.8e-3,
            merge_error: 1.2e-3,
            touch: 3e-3,
            fit: FitOptions::default(),
            seed: 1,
        }
    }
}

/// A node of the split tree.
#[derive(Debug, Clone, PartialEq)]
pub struct SqNode {
    /// Its fit.
    pub fit: Fit,
    /// Depth (root 0).
    pub depth: usize,
    /// Parent node.
    pub parent: Option<usize>,
    /// Children (none or two).
    pub children: Vec<usize>,
    /// Points it covers.
    pub points: usize,
}

/// A part of the final decomposition.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Its superquadric.
    pub sq: Superquadric,
    /// Mean radial distance (m) of its points.
    pub error: f64,
    /// Its fit's two-way error (m), [`Fit::two_way`].
    pub two_way: f64,
    /// Points it covers.
    pub points: usize,
    /// The tree leaves it is made of (one, or several merged).
    pub nodes: Vec<usize>,
}

/// The split tree and the parts.
#[derive(Debug, Clone, PartialEq)]
pub struct Decomposition {
    /// Split tree, root first.
    pub nodes: Vec<SqNode>,
    /// Final parts.
    pub parts: Vec<Part>,
    /// For every input point, the index of its part.
    pub labels: Vec<usize>,
    /// Mean radial distance (m) of every point to its part.
    pub error: f64,
    /// Wall time (s).
    pub seconds: f64,
}

struct Built {
    nodes: Vec<SqNode>,
    leaf_points: Vec<(usize, Vec<Point3<f64>>)>,
}

type Half = (Vec<Point3<f64>>, Fit);

/// The cut whose two fits have the smallest point-weighted error, if it beats `parent` by 5 %.
/// Candidates are compared on quick fits (fewer points, iterations and starts); the winner's
/// halves are fitted again in full.
fn best_split(pts: &[Point3<f64>], parent: f64, opts: &DecomposeOptions) -> Option<(Half, Half)> {
    let quick = FitOptions {
        max_points: opts.fit.max_points.min(60),
        max_iterations: opts.fit.max_iterations.min(20),
        probe_iterations: opts.fit.probe_iterations.min(4),
        robust_rounds: opts.fit.robust_rounds.min(1),
        eval_points: opts.fit.eval_points.min(600),
        finals: 1,
    };
    let tried: Vec<Option<(f64, Half, Half)>> = cuts(pts, opts.min_points)
        .into_par_iter()
        .map(|(a, b)| {
            let (fa, fb) = rayon::join(|| fit(&a, &quick), || fit(&b, &quick));
            let (fa, fb) = (fa.ok()?, fb.ok()?);
            let e =
                (fa.two_way() * a.len() as f64 + fb.two_way() * b.len() as f64) / (a.len() + b.len()) as f64;
            Some((e, (a, fa), (b, fb)))
        })
        .collect();
    let (_, (a, _), (b, _)) = tried.into_iter().flatten().min_by(|x, y| x.0.total_cmp(&y.0))?;
    let (fa, fb) = rayon::join(|| fit(&a, &opts.fit), || fit(&b, &opts.fit));
    let (fa, fb) = (fa.ok()?, fb.ok()?);
    let e = (fa.two_way() * a.len() as f64 + fb.two_way() * b.len() as f64) / (a.len() + b.len()) as f64;
    (e < SPLIT_GAIN * parent).then_some(((a, fa), (b, fb)))
}

fn grow(
    pts: Vec<Point3<f64>>,
    f: Option<Fit>,
    depth: usize,
    opts: &DecomposeOptions,
) -> Result<Built, FitError> {
    let f = match f {
        Some(f) => f,
        None => fit(&pts, &opts.fit)?,
    };
    let mut node = SqNode { fit: f, depth, parent: None, children: Vec::new(), points: pts.len() };
    let halves = if node.fit.two_way() > opts.split_error && depth < opts.max_depth {
        best_split(&pts, node.fit.two_way(), opts)
    } else {
        None
    };
    let Some(((a, fa), (b, fb))) = halves else {
        return Ok(Built { nodes: vec![node], leaf_points: vec![(0, pts)] });
    };
    let (ra, rb) = rayon::join(|| grow(a, Some(fa), depth + 1, opts), || grow(b, Some(fb), depth + 1, opts));
    let mut nodes = Vec::new();
    let mut leaf_points = Vec::new();
    let mut kids = Vec::new();
    for sub in [ra?, rb?] {
        let base = 1 + nodes.len();
        kids.push(base);
        for mut n in sub.nodes {
            n.parent = Some(n.parent.map_or(0, |p| p + base));
            n.children.iter_mut().for_each(|c| *c += base);
            nodes.push(n);
        }
        leaf_points.extend(sub.leaf_points.into_iter().map(|(i, p)| (i + base, p)));
    }
    node.children = kids;
    nodes.insert(0, node);
    Ok(Built { nodes, leaf_points })
}

fn bounds(pts: &[Point3<f64>]) -> (Point3<f64>, Point3<f64>) {
    pts.iter()
        .fold((Point3::from([f64::INFINITY; 3]), Point3::from([f64::NEG_INFINITY; 3])), |(lo, hi), p| {
            (lo.inf(p), hi.sup(p))
        })
}

/// Decomposes a point cloud.
pub fn decompose(points: &[Point3<f64>], opts: &DecomposeOptions) -> Result<Decomposition, FitError> {
    let t0 = Instant::now();
    let built = grow(points.to_vec(), None, 0, opts)?;
    let nodes = built.nodes;
    struct Work {
        part: Part,
        pts: Vec<Point3<f64>>,
    }
    let mut parts: Vec<Work> = built
        .leaf_points
        .into_iter()
        .map(|(i, pts)| Work {
            part: Part {
                sq: nodes[i].fit.sq.clone(),
                error: nodes[i].fit.error,
                two_way: nodes[i].fit.two_way(),
                points: pts.len(),
                nodes: vec![i],
            },
            pts,
        })
        .collect();
    loop {
        let mut pairs = Vec::new();
        for i in 0..parts.len() {
            for j in i + 1..parts.len() {
                let (a, b) = (&parts[i], &parts[j]);
                let siblings = a.part.nodes.len() == 1
                    && b.part.nodes.len() == 1
                    && nodes[a.part.nodes[0]].parent == nodes[b.part.nodes[0]].parent;
                let ((alo, ahi), (blo, bhi)) = (bounds(&a.pts), bounds(&b.pts));
                let near = (0..3).all(|k| alo[k] <= bhi[k] + opts.touch && blo[k] <= ahi[k] + opts.touch);
                // A part fitted worse than the threshold cannot join a union fitted better.
                let good = a.part.two_way <= opts.merge_error && b.part.two_way <= opts.merge_error;
                if near && !siblings && good {
                    pairs.push((i, j));
                }
            }
        }
        let fits: Vec<Option<Fit>> =
            rayon::iter::ParallelIterator::collect(rayon::iter::ParallelIterator::map(
                rayon::iter::IntoParallelRefIterator::par_iter(&pairs),
                |&(i, j)| {
                    let joint: Vec<Point3<f64>> = parts[i].pts.iter().chain(&parts[j].pts).copied().collect();
                    fit(&joint, &opts.fit).ok().filter(|f| f.two_way() <= opts.merge_error)
                },
            ));
        let best = pairs
            .iter()
            .zip(fits)
            .filter_map(|(p, f)| f.map(|f| (*p, f)))
            .min_by(|a, b| a.1.two_way().total_cmp(&b.1.two_way()));
        let Some(((i, j), f)) = best else { break };
        let b = parts.remove(j);
        let a = &mut parts[i];
        a.pts.extend(b.pts);
        a.part.nodes.extend(b.part.nodes);
        a.part = Part {
            two_way: f.two_way(),
            sq: f.sq,
            error: f.error,
            points: a.pts.len(),
            nodes: a.part.nodes.clone(),
        };
    }
    let total: f64 = parts.iter().map(|w| w.part.error * w.pts.len() as f64).sum();
    let error = total / points.len().max(1) as f64;
    let bits = |p: &Point3<f64>| (p.x.to_bits(), p.y.to_bits(), p.z.to_bits());
    let mut owner =
        HashMap::with_capacity_and_hasher(points.len(), BuildHasherDefault::<BitsHasher>::default());
    for (k, w) in parts.iter().enumerate() {
        for p in &w.pts {
            owner.insert(bits(p), k);
        }
    }
    let labels = points.iter().map(|p| owner.get(&bits(p)).copied().unwrap_or(0)).collect();
    Ok(Decomposition {
        labels,
        nodes,
        parts: parts.into_iter().map(|w| w.part).collect(),
        error,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// A hasher for points' coordinate bits (the keys are exact, not adversarial): a multiply
/// and a rotation per word, where the standard hasher's SipHash costs several times that.
#[derive(Default)]
struct BitsHasher(u64);

impl Hasher for BitsHasher {
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.write_u64(u64::from(*b));
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(23) ^ v).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }

    fn finish(&self) -> u64 {
        self.0 ^ (self.0 >> 29)
    }
}

/// A split must bring the two-way error below this fraction of the node's.
const SPLIT_GAIN: f64 = 0.95;
