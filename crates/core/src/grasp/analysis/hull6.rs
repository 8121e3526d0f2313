//! A partial convex hull in 6D, grown only where it is needed: the kernel of the fast epsilon.
//!
//! In: wrench points. Out: an inner polytope P ⊆ conv(points) of simplicial facets oriented
//! outward (`n · x ≤ offset` inside), grown point by point (beneath–beyond): the facets a new
//! point sees are found by walking facet adjacency from one of them, and replaced by cones from
//! their horizon ridges to the point. A new facet's normal lies in the 2D span of the two old
//! facet normals at its horizon ridge, so it costs a few dot products; Gram–Schmidt on the edge
//! vectors takes over when those two normals are nearly parallel.

use nalgebra::Vector6;

type V6 = Vector6<f64>;

/// A simplicial facet.
#[derive(Debug, Clone)]
pub struct Facet {
    /// Vertex indices.
    pub verts: [u32; 6],
    /// Unit outward normal.
    pub normal: V6,
    /// `normal · x` on the facet (the signed distance of its plane from the origin).
    pub offset: f64,
    /// `neighbors[k]`: the facet across the ridge that omits `verts[k]`.
    neighbors: [u32; 6],
    alive: bool,
}

/// Why the partial hull cannot go on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HullFailure {
    /// The points span fewer than 6 dimensions.
    Flat,
    /// A new facet came out degenerate (numerically coplanar points).
    Degenerate,
}

/// The partial hull.
pub struct PartialHull<'a> {
    pts: &'a [V6],
    facets: Vec<Facet>,
    interior: V6,
    tol: f64,
    mark: Vec<u32>,
    stamp: u32,
    // Scratch buffers reused by every `add`.
    visible: Vec<usize>,
    horizon: Vec<(usize, usize)>,
    keys: Vec<(u128, u32)>,
    table: Vec<u32>,
    // Facets by offset (a min-heap with lazy deletion of replaced facets).
    heap: std::collections::BinaryHeap<std::cmp::Reverse<(OrdF64, u32)>>,
}

/// An f64 ordered by `total_cmp`, for the heap.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OrdF64(f64);
impl Eq for OrdF64 {}
impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for OrdF64 {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

/// Unit normal of the hyperplane spanned by five edge vectors: modified Gram–Schmidt (twice,
/// for orthogonality to rounding), then the standard basis vector with the largest residual,
/// orthogonalised against them. `None` when the edges are (numerically) dependent.
fn normal_of(d: &[V6; 5]) -> Option<V6> {
    let mut q: [V6; 5] = [V6::zeros(); 5];
    for k in 0..5 {
        let mut v = d[k];
        let len0 = v.norm();
        for _ in 0..2 {
            for qi in q.iter().take(k) {
                v -= qi * qi.dot(&v);
            }
        }
        let len = v.norm();
        if len.is_nan() || len <= 1e-10 * len0 || len0 == 0.0 {
            return None;
        }
        q[k] = v / len;
    }
    let mut best = (0.0, V6::zeros());
    for j in 0..6 {
        let mut r = V6::zeros();
        r[j] = 1.0;
        for qi in &q {
            r -= qi * qi[j];
        }
        let n2 = r.norm_squared();
        if n2 > best.0 {
            best = (n2, r);
        }
    }
    let mut n = best.1;
    for qi in &q {
        n -= qi * qi.dot(&n);
    }
    let len = n.norm();
    (len > 0.0).then(|| n / len)
}

/// Seven affinely independent points, each the farthest from the affine span of those before,
/// starting from the `skip`-th farthest point from the mean.
fn greedy_simplex(pts: &[V6], tol: f64, skip: usize) -> Result<Vec<usize>, HullFailure> {
    let mean = pts.iter().sum::<V6>() / pts.len() as f64;
    let mut order: Vec<usize> = (0..pts.len()).collect();
    order.sort_by(|&a, &b| (pts[b] - mean).norm().total_cmp(&(pts[a] - mean).norm()));
    let first = order[skip.min(order.len() - 1)];
    let mut chosen = vec![first];
    let mut basis: Vec<V6> = Vec::new();
    for _ in 0..6 {
        let resid = |p: &V6| {
            let mut r = p - pts[first];
            for b in &basis {
                r -= b * b.dot(&r);
            }
            r
        };
        let (best, r) = pts
            .iter()
            .enumerate()
            .map(|(i, p)| (i, resid(p)))
            .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
            .ok_or(HullFailure::Flat)?;
        if r.norm() <= tol {
            return Err(HullFailure::Flat);
        }
        basis.push(r.normalize());
        chosen.push(best);
    }
    Ok(chosen)
}

fn without(v: &[u32; 6], k: usize) -> [u32; 5] {
    let mut r = [0u32; 5];
    let mut i = 0;
    for (j, &x) in v.iter().enumerate() {
        if j != k {
            r[i] = x;
            i += 1;
        }
    }
    r
}

impl<'a> PartialHull<'a> {
    fn oriented(&self, verts: [u32; 6], n: V6) -> Facet {
        let v0 = self.pts[verts[0] as usize];
        let (mut n, mut offset) = (n, n.dot(&v0));
        if n.dot(&self.interior) > offset {
            n = -n;
            offset = -offset;
        }
        Facet { verts, normal: n, offset, neighbors: [u32::MAX; 6], alive: true }
    }

    fn plane(&self, verts: [u32; 6]) -> Option<Facet> {
        let v0 = self.pts[verts[0] as usize];
        let d: [V6; 5] = std::array::from_fn(|k| self.pts[verts[k + 1] as usize] - v0);
        Some(self.oriented(verts, normal_of(&d)?))
    }

    /// Starts from the largest simplex found greedily (7 points, each the farthest from the
    /// affine span of those before), beginning at the `start`-th farthest point from the mean
    /// (`start` > 0: another start after a degenerate facet).
    pub fn new(pts: &'a [V6], tol: f64, start: usize) -> Result<PartialHull<'a>, HullFailure> {
        if pts.len() < 7 {
            return Err(HullFailure::Flat);
        }
        let chosen = greedy_simplex(pts, tol, start)?;
        let interior = chosen.iter().map(|&i| pts[i]).sum::<V6>() / 7.0;
        let mut hull = PartialHull {
            pts,
            facets: Vec::with_capacity(128 * pts.len()),
            interior,
            tol,
            mark: Vec::with_capacity(128 * pts.len()),
            stamp: 0,
            visible: Vec::new(),
            horizon: Vec::new(),
            keys: Vec::new(),
            table: Vec::new(),
            heap: std::collections::BinaryHeap::with_capacity(128 * pts.len()),
        };
        // Facet i omits chosen[i]; its ridge omitting chosen[j] is shared with facet j.
        for skip in 0..7 {
            let verts: Vec<u32> =
                chosen.iter().enumerate().filter(|(j, _)| *j != skip).map(|(_, &c)| c as u32).collect();
            let verts: [u32; 6] = std::array::from_fn(|k| verts[k]);
            let mut f = hull.plane(verts).ok_or(HullFailure::Degenerate)?;
            for (k, v) in verts.iter().enumerate() {
                f.neighbors[k] = chosen.iter().position(|&c| c as u32 == *v).unwrap_or(0) as u32;
            }
            hull.heap.push(std::cmp::Reverse((OrdF64(f.offset), hull.facets.len() as u32)));
            hull.facets.push(f);
        }
        Ok(hull)
    }

    /// A point strictly inside (the initial simplex's centroid).
    pub fn interior(&self) -> V6 {
        self.interior
    }

    /// Facets built so far (current and replaced).
    pub fn built(&self) -> usize {
        self.facets.len()
    }

    /// The current facets.
    pub fn live(&self) -> impl Iterator<Item = &Facet> {
        self.facets.iter().filter(|f| f.alive)
    }

    /// The live facet whose plane is nearest the origin (smallest offset; negative when the
    /// origin lies beyond it).
    pub fn closest(&mut self) -> Option<usize> {
        while let Some(&std::cmp::Reverse((_, f))) = self.heap.peek() {
            if self.facets[f as usize].alive {
                return Some(f as usize);
            }
            self.heap.pop();
        }
        None
    }

    /// Facet `f`.
    pub fn facet(&self, f: usize) -> &Facet {
        &self.facets[f]
    }

    fn beyond(&self, f: usize, p: &V6) -> bool {
        self.facets[f].normal.dot(p) - self.facets[f].offset > self.tol
    }

    /// Adds point `idx`; `seen` must be a live facet it lies beyond, else the facets are
    /// searched for one. Does nothing for a point inside.
    /// After an error the hull is left half-updated: start a new one.
    pub fn add(&mut self, idx: usize, seen: Option<usize>) -> Result<(), HullFailure> {
        let p = self.pts[idx];
        let start = match seen.filter(|&f| self.facets[f].alive && self.beyond(f, &p)) {
            Some(f) => f,
            None => match (0..self.facets.len()).find(|&f| self.facets[f].alive && self.beyond(f, &p)) {
                Some(f) => f,
                None => return Ok(()),
            },
        };
        self.stamp += 1;
        let stamp = self.stamp;
        self.mark.resize(self.facets.len(), 0);
        // Walk the visible region.
        let mut visible = std::mem::take(&mut self.visible);
        visible.clear();
        visible.push(start);
        self.mark[start] = stamp;
        let mut i = 0;
        let mut horizon = std::mem::take(&mut self.horizon); // (visible facet, slot k)
        horizon.clear();
        while i < visible.len() {
            let f = visible[i];
            i += 1;
            for k in 0..6 {
                let g = self.facets[f].neighbors[k] as usize;
                if self.mark[g] == stamp {
                    continue;
                }
                if self.beyond(g, &p) {
                    self.mark[g] = stamp;
                    visible.push(g);
                } else {
                    horizon.push((f, k));
                }
            }
        }
        // Horizon ridges that two visible facets see from the same side are interior; a ridge
        // is on the horizon when its other facet is not visible, which the walk ensures.
        // The new facets go straight after the old ones (cut off again if the horizon turns
        // out degenerate).
        let base = self.facets.len();
        // Side ridges of the new facets, keyed by their four old vertices (all share the new
        // point) packed into a u128, with (new facet, slot) packed into the low bits' partner.
        let mut keys = std::mem::take(&mut self.keys);
        keys.clear();
        for (h, &(f, k)) in horizon.iter().enumerate() {
            let mut ridge = without(&self.facets[f].verts, k);
            // Sorted, so that every side ridge (the ridge less one vertex) is a sorted key.
            ridge.sort_unstable();
            let g = self.facets[f].neighbors[k] as usize;
            let verts = [ridge[0], ridge[1], ridge[2], ridge[3], ridge[4], idx as u32];
            let (nv, nh) = (self.facets[f].normal, self.facets[g].normal);
            let d = p - self.pts[ridge[0] as usize];
            let mut facet = None;
            if nv.dot(&nh).abs() < 0.999 {
                let n = nv * nh.dot(&d) - nh * nv.dot(&d);
                let len = n.norm();
                if len > 1e-9 * d.norm() {
                    facet = Some(self.oriented(verts, n / len));
                }
            }
            let mut facet = match facet.or_else(|| self.plane(verts)) {
                Some(x) => x,
                None => {
                    self.facets.truncate(base);
                    return Err(HullFailure::Degenerate);
                }
            };
            facet.neighbors[5] = g as u32;
            // g's slot that pointed at f now points at the new facet.
            if let Some(slot) = self.facets[g].neighbors.iter().position(|&x| x as usize == f) {
                self.facets[g].neighbors[slot] = (base + h) as u32;
            }
            for j in 0..5 {
                let mut key = [0u32; 4];
                let mut m = 0;
                for (t, &x) in ridge.iter().enumerate() {
                    if t != j {
                        key[m] = x;
                        m += 1;
                    }
                }
                let packed =
                    (key[0] as u128) << 96 | (key[1] as u128) << 64 | (key[2] as u128) << 32 | key[3] as u128;
                keys.push((packed, (h as u32) << 3 | j as u32));
            }
            self.facets.push(facet);
        }
        // Pair equal keys with a small open-addressing table (each key occurs exactly twice
        // on a closed horizon).
        let cap = (2 * keys.len()).next_power_of_two().max(8);
        let mut table = std::mem::take(&mut self.table);
        table.clear();
        table.resize(cap, u32::MAX);
        for (i, &(key, _)) in keys.iter().enumerate() {
            let mut slot = (((key as u64) ^ ((key >> 64) as u64)).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 32)
                as usize
                & (cap - 1);
            loop {
                let e = table[slot];
                if e == u32::MAX {
                    table[slot] = i as u32;
                    break;
                }
                if e != u32::MAX - 1 && keys[e as usize].0 == key {
                    let (a, ja) = ((keys[e as usize].1 >> 3) as usize, (keys[e as usize].1 & 7) as usize);
                    let (b, jb) = ((keys[i].1 >> 3) as usize, (keys[i].1 & 7) as usize);
                    let (fa, fb) = (base + a, base + b);
                    if self.facets[fa].neighbors[ja] != u32::MAX || self.facets[fb].neighbors[jb] != u32::MAX
                    {
                        self.facets.truncate(base);
                        return Err(HullFailure::Degenerate);
                    }
                    self.facets[fa].neighbors[ja] = fb as u32;
                    self.facets[fb].neighbors[jb] = fa as u32;
                    table[slot] = u32::MAX - 1; // matched: keep probing chains intact
                    break;
                }
                slot = (slot + 1) & (cap - 1);
            }
        }
        if self.facets[base..].iter().any(|f| f.neighbors.contains(&u32::MAX)) {
            self.facets.truncate(base);
            return Err(HullFailure::Degenerate);
        }
        for &f in &visible {
            self.facets[f].alive = false;
        }
        for (i, f) in self.facets.iter().enumerate().skip(base) {
            self.heap.push(std::cmp::Reverse((OrdF64(f.offset), i as u32)));
        }
        (self.visible, self.horizon, self.keys, self.table) = (visible, horizon, keys, table);
        Ok(())
    }
}
